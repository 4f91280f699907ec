"""Coriolis and centripetal matrices derived from a mass matrix (Kirchhoff's equations).

For a body with kinetic energy ``T = 1/2 nu^T M nu`` (``nu = (nu1, nu2)``, linear and angular velocity in
body axes, ``M`` symmetric), Kirchhoff's equations give the velocity-dependent forces

    C(nu) nu = [ nu2 x dT/dnu1 ;  nu2 x dT/dnu2 + nu1 x dT/dnu1 ],

which one parametrization writes as the skew-symmetric matrix

    C(nu) = [[0, -S(M11 nu1 + M12 nu2)], [-S(M11 nu1 + M12 nu2), -S(M21 nu1 + M22 nu2)]].

:func:`kirchhoff_coriolis` derives this matrix with sympy from ``M`` alone (the gradient of ``T``);
:func:`coriolis_matrix` is its numeric form.  The reference torpedo drops eight entries of the added-mass
matrix ``C_A`` (the Munk moment in yaw and the terms due to pitching), which can destabilize a model
without quadratic rotational damping; dropping entries in symmetric pairs keeps ``C_A`` skew-symmetric
(:data:`DROPPED_ADDED_MASS_ENTRIES`, :func:`without_munk_terms`).
"""

from __future__ import annotations

import numpy as np
import sympy as sp

__all__ = [
    "DROPPED_ADDED_MASS_ENTRIES",
    "coriolis_matrix",
    "kirchhoff_coriolis",
    "velocity_symbols",
    "without_munk_terms",
]

#: Entries (row, column) of C_A the reference simulator sets to zero (both of each skew pair).
DROPPED_ADDED_MASS_ENTRIES = ((4, 0), (0, 4), (4, 2), (2, 4), (5, 0), (0, 5), (5, 1), (1, 5))


def velocity_symbols() -> sp.Matrix:
    """The column ``(u, v, w, p, q, r)`` of real sympy symbols.

    Examples
    --------
    >>> velocity_symbols().T
    Matrix([[u, v, w, p, q, r]])
    """
    return sp.Matrix(sp.symbols("u v w p q r", real=True))


def _skew(a: sp.Matrix) -> sp.Matrix:
    return sp.Matrix([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])


def kirchhoff_coriolis(M: sp.Matrix, nu: sp.Matrix | None = None) -> sp.Matrix:
    """The skew-symmetric ``C(nu)`` of the mass matrix ``M``, from the gradient of ``T = nu^T M nu / 2``.

    Parameters
    ----------
    M : sympy.Matrix (6, 6)
        Symmetric mass matrix (numbers or symbols).
    nu : sympy.Matrix (6, 1), optional
        The velocity symbols (default :func:`velocity_symbols`).

    Examples
    --------
    >>> m, zg = sp.symbols("m z_g", positive=True)
    >>> M = sp.diag(m, m, m, 1, 1, 1)
    >>> M[0, 4] = M[4, 0] = m * zg; M[1, 3] = M[3, 1] = -m * zg
    >>> C = kirchhoff_coriolis(M)
    >>> sp.simplify(C + C.T) == sp.zeros(6, 6)
    True
    """
    M = sp.Matrix(M)
    if M.shape != (6, 6):
        from ..core.errors import ArgumentError

        raise ArgumentError("kirchhoff_coriolis", "M", "a 6 x 6 matrix", received_text=f"shape {M.shape}")
    nu = velocity_symbols() if nu is None else sp.Matrix(nu)
    T = sp.Rational(1, 2) * (nu.T * M * nu)[0, 0]
    grad = sp.Matrix([sp.diff(T, s) for s in nu])  # = M_sym nu
    d1, d2 = grad[:3, :], grad[3:, :]
    C = sp.zeros(6, 6)
    C[:3, 3:] = -_skew(d1)
    C[3:, :3] = -_skew(d1)
    C[3:, 3:] = -_skew(d2)
    return C


def coriolis_matrix(M: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """Numeric ``C(nu)`` of :func:`kirchhoff_coriolis` (``M`` is symmetrized first).

    Parameters
    ----------
    M : array_like
        A 6 x 6 mass matrix (rigid-body or added).
    nu : array_like
        The velocity ``(u, v, w, p, q, r)`` in body axes.

    Returns
    -------
    numpy.ndarray
        The skew-symmetric 6 x 6 matrix ``C(nu)``: ``C(nu) nu`` does no work.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> A = rng.normal(size=(6, 6)); M = A @ A.T + 6 * np.eye(6); nu = rng.normal(size=6)
    >>> C = coriolis_matrix(M, nu)
    >>> bool(np.allclose(C, -C.T)), abs(float(nu @ C @ nu)) < 1e-12
    (True, True)
    """
    M = 0.5 * (np.asarray(M, dtype=float) + np.asarray(M, dtype=float).T)
    grad = M @ np.asarray(nu, dtype=float)
    d1, d2 = grad[:3], grad[3:]

    def skew(a):
        return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])

    C = np.zeros((6, 6))
    C[:3, 3:] = -skew(d1)
    C[3:, :3] = -skew(d1)
    C[3:, 3:] = -skew(d2)
    return C


def without_munk_terms(C_A):
    """``C_A`` with the entries of :data:`DROPPED_ADDED_MASS_ENTRIES` set to zero (numpy or sympy).

    Parameters
    ----------
    C_A : numpy.ndarray or sympy.Matrix
        A 6 x 6 added-mass Coriolis matrix; it is copied, not changed.

    Returns
    -------
    numpy.ndarray or sympy.Matrix
        The copy without the eight entries (still skew-symmetric if ``C_A`` is).

    Examples
    --------
    >>> C = coriolis_matrix(np.diag([1.0, 30.0, 30.0, 0.1, 2.0, 2.0]), np.ones(6))
    >>> D = without_munk_terms(C)
    >>> bool(np.allclose(D, -D.T)), float(D[5, 1])
    (True, 0.0)
    >>> C = kirchhoff_coriolis(sp.diag(*sp.symbols("m1:7")))
    >>> C[5, 1], without_munk_terms(C)[5, 1]
    (-m1*u, 0)
    """
    out = C_A.copy()
    for i, j in DROPPED_ADDED_MASS_ENTRIES:
        out[i, j] = 0
    return out
