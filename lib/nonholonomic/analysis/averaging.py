"""Averaging of the smooth time-varying point stabilizer on the power form (seed §4.5).

Replacing the fast states y by their periodic steady state for frozen z gives the averaged dynamics

    seed law (4.39):  y1 ~ rho cos t,   z1' ~ +c1 rho z1 / 4,   z2' ~ +c2 rho z2 / 4,
    corrected law:    y1 ~ rho sin t,   z1' ~ -c1 rho z1 / 4,   z2' ~ -c2 rho z2 / 4,

(``rho = z1^2 + z2^2``): the seed's phase drives z away, the corrected one to the origin, at an algebraic
rate.  :func:`averaged_drift` is that rate, :func:`orbit_start` the fast states' orbit at t = 0, and
:func:`drift_over_one_period` measures the rate from one simulated period.
"""

from __future__ import annotations

import numpy as np

__all__ = ["averaged_drift", "drift_over_one_period", "orbit_start"]

_VARIANTS = ("seed", "corrected")


def _checked(z, variant, c1, c2, *, where: str, name: str, batch: bool = False):
    """``z`` (2,) (or (..., 2) with ``batch``), the variant and the gains, checked."""
    from ..core.validation import check_array, check_choice, check_scalar

    z = check_array(z, name, where=where, shape=(..., 2) if batch else (2,), labels=("z1", "z2"))
    variant = check_choice(variant, "variant", where=where, choices=_VARIANTS)
    c1, c2 = (check_scalar(c, n, where=where, positive=True) for c, n in ((c1, "c1"), (c2, "c2")))
    return z, variant, c1, c2


def orbit_start(z0, variant: str, c1: float = 2.0, c2: float = 2.0) -> np.ndarray:
    """Power state at t = 0 on the fast states' periodic orbit for frozen ``z0 = (z1, z2)``.

    ``y1 = rho cos t`` (seed law) or ``rho sin t`` (corrected), ``y2 = c1 z1 (cos t + sin t)/2``,
    ``y3 = c2 z2 (cos t + sin t)/2``, ``y4 = 0`` (with ``rho = z1^2 + z2^2``), evaluated at t = 0.

    Parameters
    ----------
    z0 : array_like
        ``(z1, z2)``.
    variant : {"seed", "corrected"}
        The law: the seed's (``y1 = rho cos t``) or the corrected one (``y1 = rho sin t``).
    c1, c2 : float, optional
        The gains (default 2).

    Returns
    -------
    numpy.ndarray
        ``(y1, y2, y3, y4, z1, z2)``.

    Examples
    --------
    >>> orbit_start((0.1, 0.2), "corrected")
    array([0. , 0.1, 0.2, 0. , 0.1, 0.2])
    """
    (z1, z2), variant, c1, c2 = _checked(z0, variant, c1, c2, where="orbit_start", name="z0")
    rho = z1**2 + z2**2
    return np.array([rho if variant == "seed" else 0.0, c1 * z1 / 2, c2 * z2 / 2, 0.0, z1, z2])


def averaged_drift(z, variant: str, c1: float = 2.0, c2: float = 2.0) -> np.ndarray:
    """The averaged rate ``(z1', z2') = +-(c1 rho z1, c2 rho z2) / 4`` (``+`` for the seed's law).

    Parameters
    ----------
    z : array_like
        ``(..., 2)`` values of ``(z1, z2)``.
    variant, c1, c2
        As for :func:`orbit_start`.

    Returns
    -------
    numpy.ndarray
        Shaped like ``z``.

    Examples
    --------
    >>> averaged_drift([0.1, 0.0], "corrected")
    array([-0.0005,  0.    ])
    """
    z, variant, c1, c2 = _checked(z, variant, c1, c2, where="averaged_drift", name="z", batch=True)
    rho = np.sum(z**2, axis=-1, keepdims=True)
    sign = 1.0 if variant == "seed" else -1.0
    return sign * rho * np.asarray([c1, c2]) * z / 4


def drift_over_one_period(
    z0, variant: str, c1: float = 2.0, c2: float = 2.0
) -> tuple[np.ndarray, np.ndarray]:
    """Mean rate of z over one period 2 pi of the smooth law, simulated and averaged.

    Parameters
    ----------
    z0 : array_like
        ``(z1, z2)`` at the start.
    variant, c1, c2
        As for :func:`orbit_start`.

    Returns
    -------
    tuple of numpy.ndarray
        ``(measured, predicted)``: ``(z(2 pi) - z(0)) / 2 pi`` from the power-form closed loop started on
        the periodic orbit (:func:`orbit_start`), and :func:`averaged_drift` at ``z0``.

    Examples
    --------
    >>> import numpy as np
    >>> measured, predicted = drift_over_one_period((0.05, 0.04), "corrected")
    >>> bool(np.allclose(measured, predicted, rtol=0.05))
    True
    """
    from ..control.controllers import PowerFormStabilizer
    from ..sim.closed_loop import simulate_closed_loop

    z0, variant, c1, c2 = _checked(z0, variant, c1, c2, where="drift_over_one_period", name="z0")
    controller = PowerFormStabilizer(c1, c2, variant=variant)
    period = 2 * np.pi
    run = simulate_closed_loop(
        controller,
        "power",
        orbit_start(z0, variant, c1, c2),
        period,
        timepts=[0.0, period],
        rtol=1e-10,
        atol=1e-12,
    )
    measured = (run.states[-1, 4:6] - run.states[0, 4:6]) / period
    return measured, averaged_drift(z0, variant, c1, c2)
