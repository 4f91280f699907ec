"""Smooth time-varying point stabilization in power form (seed §4.5, eq. (4.39)-(4.41)).

On the power form of the AUV, ``y' = u, z1' = y1 u2, z2' = y1 u3`` (coordinates
``(y1, y2, y3, y4, z1, z2)`` of :func:`nonholonomic.forms.chained_to_power`), the seed's law is

    u1 = -y1 + rho(z) (cos t - sin t),   u2 = -y2 + c1 z1 cos t,   u3 = -y3 + c2 z2 cos t,   u4 = -y4,

with ``rho = z1^2 + z2^2 + z3^2`` (and ``z3 = y4`` in the seed's seven-coordinate instance), and its
saturated version (4.40) replaces rho, z1, z2 by ``sigma(rho), sigma(z1), sigma(z2)``.

What really happens (shown in notebook 04.04 and checked by the tests): the fast states follow
``y1 ~ rho cos t`` and ``u2 ~ c1 z1 (cos t - sin t)/2``, so on average ``z1' = y1 u2 ~ +c1 rho z1 / 4``:
**the printed phase destabilizes z**.  Flipping the sign of the ``sin t`` term (``variant="corrected"``,
``u1 = -y1 + rho (cos t + sin t)``) gives ``y1 ~ rho sin t`` and the averaged ``z1' ~ -c1 rho z1 / 4``:
the origin is attracting, with the algebraic (not exponential) rate that smooth time-varying feedback of
a driftless system can achieve (seed ref. [3]).
"""

from __future__ import annotations

import sympy as sp

from ...core.validation import check_choice, check_instance, check_positive
from .base import CHAINED_STATES, Controller
from .saturation import Saturation, smooth_saturation

__all__ = ["VARIANTS", "PowerFormStabilizer"]

#: ``"seed"``: the law as printed; ``"corrected"``: the sign of the sin t term flipped.
VARIANTS = ("seed", "corrected")

_C = sp.symbols("c1 c2", real=True)
#: Saturation levels as symbols: the linear zone eps and the bounds of sigma(rho), sigma(z1), sigma(z2).
_SAT = sp.symbols("sat_eps sat_rho sat_z1 sat_z2", positive=True)


def power_coordinates() -> sp.Matrix:
    """(y1, y2, y3, y4, z1, z2) in the chained symbols of :data:`CHAINED_STATES`."""
    from ...forms import chained_to_power

    T = chained_to_power((2, 2, 1))
    by_name = {s.name: s for s in CHAINED_STATES}
    return T.map.xreplace({s: by_name[s.name] for s in T.map.free_symbols})


class PowerFormStabilizer(Controller):
    """The time-varying law (4.39), or (4.40) with saturations, for the AUV's power form.

    Parameters
    ----------
    c1, c2 : float
        Positive gains (the seed uses 2 and 2).
    variant : {"seed", "corrected"}
        The law as printed, or with the phase of ``u1``'s oscillation corrected (see the module).
    saturation : Saturation or None
        None for the smooth law (4.39); the levels of (4.40) otherwise.

    Examples
    --------
    >>> ctrl = PowerFormStabilizer(c1=2.0, c2=2.0)
    >>> ctrl.variant, ctrl.saturation
    ('seed', None)
    >>> PowerFormStabilizer(c1=-1.0)
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: PowerFormStabilizer: c1 must be a positive finite number; got -1.0
    """

    name = "time-varying power-form stabilizer"
    needs_reference = False

    def __init__(
        self,
        c1: float = 2.0,
        c2: float = 2.0,
        *,
        variant: str = "seed",
        saturation: Saturation | None = None,
    ) -> None:
        where = "PowerFormStabilizer"
        self.c1 = check_positive(c1, "c1", where=where)
        self.c2 = check_positive(c2, "c2", where=where)
        self.variant = check_choice(variant, "variant", where=where, choices=VARIANTS)
        if saturation is not None:
            check_instance(
                saturation, "saturation", where=where, types=Saturation, expected="a Saturation or None"
            )
        self.saturation = saturation

    @property
    def structure_key(self) -> tuple:
        """The law's expressions depend on the variant and on whether it saturates (not on the levels)."""
        return (*super().structure_key, self.variant, self.saturation is not None)

    def gain_values(self) -> dict[sp.Symbol, float]:
        """The gains ``c1, c2`` and, when saturated, the levels ``sat_eps, sat_rho, sat_z1, sat_z2``.

        Examples
        --------
        >>> PowerFormStabilizer().gain_values()
        {c1: 2.0, c2: 2.0}
        >>> from nonholonomic.control.controllers import Saturation
        >>> PowerFormStabilizer(saturation=Saturation()).gain_values()
        {c1: 2.0, c2: 2.0, sat_eps: 0.001, sat_rho: 0.26, sat_z1: 0.5, sat_z2: 0.1}
        """
        values = {_C[0]: self.c1, _C[1]: self.c2}
        if self.saturation is not None:
            sat = self.saturation
            values.update(zip(_SAT, (sat.eps, sat.rho, sat.z1, sat.z2)))
        return values

    def law(self) -> tuple[sp.Matrix, sp.Matrix]:
        """``(u, xi_dot)``: the law (4.39) (or (4.40)) in the chained state and t; no compensator.

        ``u = (-y1 + rho (cos t -+ sin t), -y2 + c1 z1 cos t, -y3 + c2 z2 cos t, -y4)`` with the power
        coordinates of :func:`power_coordinates` and ``rho = z1^2 + z2^2 + y4^2`` (``-`` for the seed's
        variant, ``+`` for the corrected one); with a saturation, rho, z1 and z2 pass through
        :func:`~nonholonomic.control.controllers.saturation.smooth_saturation`.

        Examples
        --------
        >>> u, xi_dot = PowerFormStabilizer().law()
        >>> u[1], u[3]
        (c1*(x1*x2 - x3)*cos(t) - x2, -x6)
        >>> u[0]
        -x1 + (-sin(t) + cos(t))*(x6**2 + (x1*x2 - x3)**2 + (x1*x4 - x5)**2)
        >>> PowerFormStabilizer(variant="corrected").law()[0][0]
        -x1 + (sin(t) + cos(t))*(x6**2 + (x1*x2 - x3)**2 + (x1*x4 - x5)**2)
        """
        t = self.time
        y1, y2, y3, y4, z1, z2 = power_coordinates()
        rho = z1**2 + z2**2 + y4**2  # the seed's z3 is y4
        s1, s2 = z1, z2
        if self.saturation is not None:  # levels are arguments of the compiled loop, not constants
            eps, d_rho, d_z1, d_z2 = _SAT
            rho = smooth_saturation(rho, eps, d_rho)
            s1 = smooth_saturation(z1, eps, d_z1)
            s2 = smooth_saturation(z2, eps, d_z2)
        phase = -1 if self.variant == "seed" else 1
        u = sp.Matrix(
            [
                -y1 + rho * (sp.cos(t) + phase * sp.sin(t)),
                -y2 + _C[0] * s1 * sp.cos(t),
                -y3 + _C[1] * s2 * sp.cos(t),
                -y4,
            ]
        )
        return u, sp.zeros(0, 1)

    def __repr__(self) -> str:
        return (
            f"PowerFormStabilizer(c1={self.c1}, c2={self.c2}, variant={self.variant!r}, "
            f"saturation={self.saturation})"
        )
