"""The errata's generic checkers and their one tolerance policy.

An erratum is confirmed when the seed's version fails a property and the corrected version holds it.  The
properties are of a few kinds, each with a checker here:

* :func:`formula` - a formula of the seed against the truth at random states: both versions are sympy
  expressions (compiled once), the truth is computed independently by the library;
* :func:`verdict` - the same comparison when the two residuals are already computed (bespoke truths);
* :func:`rank` - a generic rank of a matrix function at random states;
* simulation checks use :func:`nonholonomic.sim.closed_loop.simulate_closed_loop` directly with the tolerances
  below.

The tolerance policy, one level per kind of computation (a residual below it means "holds"):

* :data:`EXACT` (1e-9): closed forms evaluated in double precision;
* :data:`DIFFERENCED` (1e-6): a derivative by central differences (h = 1e-6) or an integrated trajectory.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import sympy as sp

from . import CheckResult

__all__ = [
    "DIFFERENCED",
    "EXACT",
    "SAMPLES",
    "formula",
    "random_states",
    "rank",
    "residual",
    "trig",
    "verdict",
]

#: Closed forms evaluated in double precision hold to this residual.
EXACT = 1e-9
#: Derivatives by central differences (h = 1e-6) and integrated trajectories hold to this residual.
DIFFERENCED = 1e-6
#: Random states (and inputs) each check evaluates at.
SAMPLES = 24


def random_states(system, count: int = SAMPLES, seed: int = 1221, margin: float = 0.1) -> np.ndarray:
    """``count`` reproducible random states of ``system``, at least ``margin`` from its singular set.

    Parameters
    ----------
    system : DriftlessSystem
        The model.
    count : int, optional
        How many (default :data:`SAMPLES`).
    seed : int, optional
        The random seed.
    margin : float, optional
        Distance to the singular set.

    Returns
    -------
    numpy.ndarray

    Examples
    --------
    >>> from nonholonomic.models import unicycle
    >>> random_states(unicycle(), 5).shape
    (5, 3)
    """
    return system.sample_states(np.random.default_rng(seed), count, margin=margin)


def trig(q: np.ndarray) -> tuple[np.ndarray, ...]:
    """``(sin phi, cos phi, sin theta, cos theta, sin psi, cos psi)`` of AUV states ``(N, 6)``.

    Parameters
    ----------
    q : numpy.ndarray
        AUV states ``(x, y, z, phi, theta, psi)``, one per row.

    Returns
    -------
    tuple of numpy.ndarray

    Examples
    --------
    >>> import numpy as np
    >>> [round(float(v[0]), 3) for v in trig(np.zeros((1, 6)))]
    [0.0, 1.0, 0.0, 1.0, 0.0, 1.0]
    """
    q = np.atleast_2d(q)
    phi, theta, psi = q[:, 3], q[:, 4], q[:, 5]
    return np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta), np.sin(psi), np.cos(psi)


def residual(a, b) -> float:
    """``max |a - b|``.

    Parameters
    ----------
    a, b : array_like
        Values to compare.

    Returns
    -------
    float

    Examples
    --------
    >>> residual([1.0, 2.0], [1.0, 2.5])
    0.5
    """
    return float(np.max(np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))))


def verdict(
    seed_residual: float,
    correct_residual: float,
    what: str,
    *,
    count: int = SAMPLES,
    tolerance: float = EXACT,
) -> CheckResult:
    """Both versions compared with the truth: each holds where its residual is below ``tolerance``.

    Parameters
    ----------
    seed_residual, correct_residual : float
        ``max |version - truth|`` of the seed's and of the corrected version.
    what : str
        The quantity compared, for the detail (for example ``"u3 - x4'"``).
    count : int, optional
        Over how many random states (for the detail).
    tolerance : float, optional
        :data:`EXACT` (default) or :data:`DIFFERENCED`.

    Returns
    -------
    CheckResult

    Examples
    --------
    >>> verdict(0.3, 1e-12, "u - u'").passed
    True
    """
    return CheckResult(
        seed_holds=seed_residual < tolerance,
        correct_holds=correct_residual < tolerance,
        detail=f"max |{what}| over {count} random states: seed {seed_residual:.3g}, "
        f"library {correct_residual:.3g}",
    )


def formula(
    symbols: Sequence[sp.Symbol],
    seed: sp.Expr,
    correct: sp.Expr | Callable[[np.ndarray], np.ndarray],
    truth: Callable[[np.ndarray], np.ndarray],
    points: Callable[[], np.ndarray],
    what: str,
    *,
    tolerance: float = EXACT,
) -> Callable[[], CheckResult]:
    """A check: the seed's formula and the corrected one against the truth at random points.

    Parameters
    ----------
    symbols : sequence of sympy.Symbol
        The arguments, in the order of the columns of the points.
    seed : sympy.Expr
        The seed's formula as printed.
    correct : sympy.Expr or callable
        The corrected formula, or the library function that computes it (``points -> values``).
    truth : callable
        ``points -> values`` computed independently (a definition, a derivative by differences, ...).
    points : callable
        ``() -> (N, len(symbols))`` random points (states and inputs).
    what : str
        The quantity compared, for the detail.
    tolerance : float, optional
        :data:`EXACT` (default) or :data:`DIFFERENCED`.

    Returns
    -------
    callable
        ``() -> CheckResult``.

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> x = sp.Symbol("x")
    >>> check = formula([x], 2 * sp.sin(x), sp.sin(2 * x), lambda p: np.sin(2 * p[:, 0]),
    ...                 lambda: np.linspace(0.1, 1, 5)[:, None], "sin 2x")
    >>> check().passed
    True
    """

    def compiled(expression):
        if callable(expression) and not isinstance(expression, sp.Basic):
            return expression
        function = sp.lambdify(tuple(symbols), expression, modules="numpy")
        return lambda p: np.broadcast_to(function(*p.T), (len(p),))

    seed_values, correct_values = compiled(seed), compiled(correct)

    def check() -> CheckResult:
        p = points()
        exact = truth(p)
        return verdict(
            residual(seed_values(p), exact), residual(correct_values(p), exact), what, count=len(p),
            tolerance=tolerance,
        )  # fmt: skip

    return check


def rank(matrix: Callable[[np.ndarray], np.ndarray], points: np.ndarray, *, tol: float = EXACT) -> int:
    """The generic (largest) numeric rank of ``matrix(q)`` over the rows of ``points``.

    Parameters
    ----------
    matrix : callable
        ``(N, n) -> (N, r, c)`` matrices.
    points : numpy.ndarray
        The states.
    tol : float, optional
        Relative singular-value threshold.

    Returns
    -------
    int

    Examples
    --------
    >>> import numpy as np
    >>> rank(lambda q: np.stack([np.eye(2) * q[:, :1, None]] * 1)[0], np.ones((3, 2)))
    2
    """
    stack = np.asarray(matrix(points), dtype=float)
    return max(int(np.linalg.matrix_rank(M, tol=tol * max(1.0, np.abs(M).max()))) for M in stack)
