"""Discontinuous exponential point stabilization: Astolfi's sigma-process on the AUV's chained form.

The chained form (2, 2, 1) is ``x1' = u1, x2' = u2, x3' = x2 u1, x4' = u3, x5' = x4 u1, x6' = u4``.
With ``u1 = -k x1`` the generator decays exponentially and never reaches zero from ``x1(0) != 0``.  On
``x1 != 0`` the sigma-process (a blow-up of the origin along x1)

    xi3 = x3 / x1,   xi5 = x5 / x1

turns each chain into a *linear, time-invariant, controllable* system, because
``xi3' = (x3' x1 - x3 x1') / x1^2 = (u1 / x1) (x2 - xi3) = -k x2 + k xi3``:

    x2' = u2,   xi3' = -k x2 + k xi3        (and the same for x4, xi5 with u3).

A linear feedback ``u2 = -g1 x2 - g2 xi3`` with gains from poles (python-control) makes it exponentially
stable; then ``x3 = x1 xi3`` decays at the rate of x1 plus that of xi3.  ``u4 = -k6 x6`` closes the last,
decoupled integrator.  In the original coordinates the law

    u1 = -k x1,   u2 = -g1 x2 - g2 x3 / x1,   u3 = -g1 x4 - g2 x5 / x1,   u4 = -k6 x6

is discontinuous at ``x1 = 0`` (``x3 / x1`` has no limit there), which is what lets it beat the algebraic
rate of smooth laws: on ``x1 != 0`` the closed loop is exponentially stable in the Euclidean norm (Astolfi,
1996, "Discontinuous control of nonholonomic systems", Systems & Control Letters 27).  The set
``x1 = 0`` is the law's singular set: a start there is refused, and a run stops with status "singular"
if ``x1 / rho`` (rho the chained homogeneous norm, so the test does not depend on the state's size)
reaches the event margin.  With the xi poles faster than ``-k`` (the default), ``x1 / rho`` tends to a
nonzero constant: the run never comes near the singular set.

Examples
--------
>>> ctrl = SigmaProcessStabilizer()
>>> ctrl.gains.round(3).tolist()  # g1, g2 for poles -2, -3 with k = 1
[6.0, -12.0]
>>> SigmaProcessStabilizer(poles=(1.0, -2.0))
Traceback (most recent call last):
...
nonholonomic.core.errors.ArgumentError: SigmaProcessStabilizer: poles must be in the open left half-plane ...
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ...core.errors import ArgumentError
from ...core.validation import check_positive
from .base import CHAINED_STATES, Controller, ControllerEvent, check_poles
from .homogeneous import CHAINED_NORM, RHO_FLOOR

__all__ = ["SigmaProcessStabilizer", "sigma_gains"]

_K, _K6, _G1, _G2 = sp.symbols("sk sk6 sg1 sg2", real=True)


def sigma_gains(k: float, poles, *, where: str = "sigma_gains") -> np.ndarray:
    """``(g1, g2)`` placing the poles of ``[[-g1, -g2], [-k, k]]`` (the blown-up chain, python-control).

    Parameters
    ----------
    k : float
        The positive rate of ``x1`` (``u1 = -k x1``); the blown-up chain is ``xi' = -k x2 + k xi``.
    poles : pair of complex
        The two closed-loop poles of the chain: in the open left half-plane, real or a conjugate pair.
    where : str, optional
        The function named in error messages.

    Returns
    -------
    numpy.ndarray
        ``(g1, g2)`` with ``u2 = -g1 x2 - g2 xi3``.

    Raises
    ------
    ArgumentError
        For a non-positive ``k`` or poles that are not two stable, real or conjugate numbers.

    Examples
    --------
    >>> import numpy as np
    >>> g = sigma_gains(1.0, (-2.0, -3.0))
    >>> np.sort(np.linalg.eigvals([[-g[0], -g[1]], [-1.0, 1.0]])).round(9).tolist()
    [-3.0, -2.0]
    >>> sigma_gains(1.0, (-1e300, -1e300))  # the gains would overflow to nan
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: sigma_gains: poles must be small enough for finite gains ...
    """
    import control

    k = check_positive(k, "k", where=where)
    p = check_poles(poles, 2, where=where)
    if np.any(p.real >= 0):
        raise ArgumentError(where, "poles", "in the open left half-plane (negative real parts)", poles)
    if not np.allclose(np.sort_complex(p), np.sort_complex(p.conj())):
        raise ArgumentError(where, "poles", "real or a conjugate pair", poles)
    A = np.array([[0.0, 0.0], [-k, k]])
    B = np.array([[1.0], [0.0]])
    with np.errstate(all="ignore"):
        g = np.real_if_close(control.acker(A, B, p)).astype(float).ravel()
        closed = np.array([[-g[0], -g[1]], [-k, k]])
        stable = bool(np.all(np.isfinite(g))) and bool(np.all(np.linalg.eigvals(closed).real < 0))
    if not stable:  # huge poles: the gains overflow (nan) or lose the poles to round-off
        raise ArgumentError(
            where, "poles", "small enough for finite gains keeping the chain stable (|pole| < about 1e150)",
            poles, received_text=f"{[complex(v) for v in p]} (the gains are {g.tolist()})",
        )  # fmt: skip
    return g


class SigmaProcessStabilizer(Controller):
    """Astolfi's discontinuous exponential stabilizer on the chained form (see the module).

    Parameters
    ----------
    k : float
        Rate of ``x1`` (``u1 = -k x1``).
    poles : pair of complex
        Poles of the blown-up chains ``(x2, x3/x1)`` and ``(x4, x5/x1)``; faster than ``-k`` keeps the
        run away from the singular set.
    k6 : float
        Rate of ``x6``.

    Examples
    --------
    >>> ctrl = SigmaProcessStabilizer(k=1.0, poles=(-2.0, -3.0), k6=1.0)
    >>> ctrl
    SigmaProcessStabilizer(k=1.0, poles=(-2.0, -3.0), k6=1.0)
    >>> ctrl.law()[0][1]  # discontinuous at x1 = 0
    -sg1*x2 - sg2*x3/x1
    """

    name = "discontinuous sigma-process stabilizer"
    needs_reference = False

    def __init__(self, k: float = 1.0, poles=(-2.0, -3.0), k6: float = 1.0) -> None:
        where = "SigmaProcessStabilizer"
        self.k = check_positive(k, "k", where=where)
        self.k6 = check_positive(k6, "k6", where=where)
        self.poles = tuple(complex(p) for p in check_poles(poles, 2, where=where))
        self.gains = sigma_gains(self.k, self.poles, where=where)

    @property
    def structure_key(self) -> tuple:
        """The expressions are fixed (gains are parameters); the event uses the chained norm's p."""
        return (*super().structure_key, "sigma x1", CHAINED_NORM.p, RHO_FLOOR)

    def gain_values(self) -> dict[sp.Symbol, float]:
        """The symbols ``sk, sk6, sg1, sg2`` (k, k6, g1, g2) and their values.

        Examples
        --------
        >>> SigmaProcessStabilizer().gain_values()
        {sk: 1.0, sk6: 1.0, sg1: 6.0, sg2: -12.0}
        """
        g1, g2 = (float(g) for g in self.gains)
        return {_K: self.k, _K6: self.k6, _G1: g1, _G2: g2}

    def law(self) -> tuple[sp.Matrix, sp.Matrix]:
        """``(u, xi_dot)``: ``u = (-k x1, -g1 x2 - g2 x3/x1, -g1 x4 - g2 x5/x1, -k6 x6)``, no compensator.

        Examples
        --------
        >>> u, xi_dot = SigmaProcessStabilizer().law()
        >>> u.T
        Matrix([[-sk*x1, -sg1*x2 - sg2*x3/x1, -sg1*x4 - sg2*x5/x1, -sk6*x6]])
        >>> xi_dot.shape
        (0, 1)
        """
        x1, x2, x3, x4, x5, x6 = CHAINED_STATES
        u = sp.Matrix(
            [
                -_K * x1,
                -_G1 * x2 - _G2 * x3 / x1,
                -_G1 * x4 - _G2 * x5 / x1,
                -_K6 * x6,
            ]
        )
        return u, sp.zeros(0, 1)

    def events(self) -> tuple[ControllerEvent, ...]:
        """Where the law is undefined: ``x1 / rho = 0``, rho the chained homogeneous norm (floored).

        Dividing by rho makes the event margin a relative distance to the singular set ``x1 = 0``.

        Examples
        --------
        >>> (event,) = SigmaProcessStabilizer().events()
        >>> event.expression
        x1/Max(1.0e-100, (x1**4 + x2**4 + x3**2 + x4**4 + x5**2 + x6**4)**(1/4))
        """
        x1 = CHAINED_STATES[0]
        rho = sp.Max(CHAINED_NORM.expression(CHAINED_STATES), RHO_FLOOR)
        return (ControllerEvent(x1 / rho, "x1 = 0 (the sigma-process x3/x1, x5/x1 is undefined)"),)

    def __repr__(self) -> str:
        poles = tuple(p.real if p.imag == 0 else p for p in self.poles)
        return f"SigmaProcessStabilizer(k={self.k}, poles={poles}, k6={self.k6})"
