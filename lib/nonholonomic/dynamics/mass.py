"""Rigid-body and added mass of the torpedo: the spheroid, the parallel-axis shift, Lamb's k-factors.

The hull is a prolate spheroid of semi-axes ``a = L/2`` and ``b = D/2``.  Its rigid-body mass matrix is
diagonal in the centre of gravity and is moved to the body origin CO (the centre of buoyancy) by the
system transformation ``H(r)``: ``M_RB = H(r_bg)^T M_CG H(r_bg)``.  The added mass of a spheroid in an
ideal fluid follows from Lamb's k-factors (Lamb, *Hydrodynamics*, 1932, Sec. 373; Fossen 2021,
Sec. 8.4.2); the added roll inertia of a smooth spheroid vanishes, so the model takes a fraction of
``I_x`` (the fins and appendages).
"""

from __future__ import annotations

import math

import numpy as np

from .parameters import TorpedoParameters

__all__ = [
    "added_mass_matrix",
    "lamb_k_factors",
    "mass_matrix",
    "rigid_body_mass_matrix",
    "skew",
    "transformation_matrix",
]


def skew(a) -> np.ndarray:
    """The cross-product matrix: ``skew(a) @ b == np.cross(a, b)``.

    Parameters
    ----------
    a : array_like
        A 3-vector.

    Returns
    -------
    numpy.ndarray
        The skew-symmetric 3 x 3 matrix ``S(a)``.

    Examples
    --------
    >>> a, b = np.array([1.0, 2.0, 3.0]), np.array([-1.0, 0.5, 2.0])
    >>> bool(np.allclose(skew(a) @ b, np.cross(a, b)))
    True
    """
    a = np.asarray(a, dtype=float)
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def transformation_matrix(r) -> np.ndarray:
    """``H(r) = [[I, S(r)^T], [0, I]]``, moving velocities from the CO to the point ``r``.

    Parameters
    ----------
    r : array_like
        The point (m), a 3-vector in body axes from the CO.

    Returns
    -------
    numpy.ndarray
        The 6 x 6 matrix ``H(r)``.

    Examples
    --------
    >>> H = transformation_matrix([0.1, -0.2, 0.3])
    >>> bool(np.allclose(np.linalg.inv(H), transformation_matrix([-0.1, 0.2, -0.3])))
    True
    """
    H = np.eye(6)
    H[:3, 3:] = skew(r).T
    return H


def lamb_k_factors(a: float, b: float) -> tuple[float, float, float]:
    """Lamb's k-factors ``(k1, k2, k')`` of a prolate spheroid with semi-axes ``a > b``.

    ``k1`` scales the added mass in surge, ``k2`` in sway and heave, ``k'`` the added inertia in pitch
    and yaw (relative to the displaced fluid's mass and the spheroid's ``I_y``).

    Parameters
    ----------
    a : float
        Semi-major axis (m), along the body's x axis.
    b : float
        Semi-minor axis (m), ``0 < b < a``.

    Examples
    --------
    >>> k1, k2, kp = lamb_k_factors(0.8, 0.095)
    >>> round(k1, 4), round(k2, 4), round(kp, 4)
    (0.027, 0.9487, 0.8506)
    """
    e = math.sqrt(1.0 - (b / a) ** 2)
    log_term = math.log((1.0 + e) / (1.0 - e))
    alpha_0 = 2.0 * (1.0 - e * e) / e**3 * (0.5 * log_term - e)
    beta_0 = 1.0 / (e * e) - (1.0 - e * e) / (2.0 * e**3) * log_term
    k1 = alpha_0 / (2.0 - alpha_0)
    k2 = beta_0 / (2.0 - beta_0)
    k_prime = e**4 * (beta_0 - alpha_0) / ((2.0 - e * e) * (2.0 * e * e - (2.0 - e * e) * (beta_0 - alpha_0)))
    return k1, k2, k_prime


def rigid_body_mass_matrix(parameters: TorpedoParameters | None = None) -> np.ndarray:
    """``M_RB`` expressed in the CO: ``H(r_bg)^T diag(m, m, m, I_x, I_y, I_z) H(r_bg)``.

    Parameters
    ----------
    parameters : TorpedoParameters, optional
        The vehicle (default ``TorpedoParameters()``).

    Returns
    -------
    numpy.ndarray
        The symmetric (6, 6) rigid-body mass matrix.

    Examples
    --------
    >>> M = rigid_body_mass_matrix()
    >>> bool(np.allclose(M, M.T)), round(float(M[0, 4]), 4)     # surge-pitch coupling m z_g
    (True, 0.6206)
    """
    p = parameters or TorpedoParameters()
    m = p.mass
    M_cg = np.diag([m, m, m, *p.inertia])
    H = transformation_matrix(p.r_bg)
    return H.T @ M_cg @ H


def added_mass_matrix(parameters: TorpedoParameters | None = None) -> np.ndarray:
    """``M_A = diag(m k1, m k2, m k2, r44 I_x, k' I_y, k' I_y)`` in the CO.

    Parameters
    ----------
    parameters : TorpedoParameters, optional
        As for :func:`rigid_body_mass_matrix`.

    Returns
    -------
    numpy.ndarray
        The diagonal (6, 6) added-mass matrix.

    Examples
    --------
    >>> MA = added_mass_matrix()
    >>> bool(np.all(np.diag(MA) > 0)), bool(np.count_nonzero(MA - np.diag(np.diag(MA))) == 0)
    (True, True)
    """
    p = parameters or TorpedoParameters()
    a, b = p.semi_axes
    k1, k2, k_prime = lamb_k_factors(a, b)
    m = p.mass
    ix, iy, _ = p.inertia
    return np.diag([m * k1, m * k2, m * k2, p.roll_added_inertia_ratio * ix, k_prime * iy, k_prime * iy])


def mass_matrix(parameters: TorpedoParameters | None = None) -> np.ndarray:
    """``M = M_RB + M_A`` (symmetric positive definite).

    Parameters
    ----------
    parameters : TorpedoParameters, optional
        The vehicle, as for :func:`rigid_body_mass_matrix`.

    Returns
    -------
    numpy.ndarray
        Shape (6, 6).

    Examples
    --------
    >>> bool(np.all(np.linalg.eigvalsh(mass_matrix()) > 0))
    True
    """
    return rigid_body_mass_matrix(parameters) + added_mass_matrix(parameters)
