"""The torpedo's actuators: four tail fins and a propeller, with limits and first-order lags.

**Fins.**  Each fin's angle ``delta`` follows its command through ``T_delta delta' = sat(delta_c) - delta``
(``T_delta = 0.1 s``, ``|delta| <= 15 deg``).  A fin at ``r_f`` placed at the angle ``a`` around the x
axis produces the lift ``f = 1/2 rho S_fin C_L delta U_f^2`` along ``(0, sin a, -cos a)`` and the moment
``r_f x F``.  As in the reference simulator, the speed seen by a fin is
``U_f^2 = u_r^2 + (v_r sin a)^2 + (w_r cos a)^2`` (the fin's own rotation is neglected).

**Propeller.**  The rpm ``n`` follows its command with ``T_n = 0.1 s`` (``|n| <= 1525 rpm``).  Thrust and
torque use linear fits of the Wageningen curves in the advance number ``J_a = V_a / (n D)``,
``V_a = 0.944 U``:  ``X = rho D^4 (K_T0 |n| n + (K_Tmax - K_T0)/J_max (V_a / D) |n|)`` for ``n > 0``
(``K_T0 |n| n`` when reversing, without the advance term), and likewise the roll moment with ``D^5`` and
``K_Q``.  The body feels ``(1 - t) X`` and the reaction moment scaled by 1/10 (the reference's fit to
trials).  One difference from the reference: the advance speed uses the speed relative to the water
(they agree without current).

The controls, in the reference simulator's order and signs:
``(delta_top, delta_bottom, delta_starboard, delta_port, n_rpm)``.  Its step scenario (a starboard turn
and a climb) is ``(d_r, -d_r, -d_s, d_s, n)`` with ``d_r = 5 deg``, ``d_s = -5 deg``.
"""

from __future__ import annotations

import numpy as np

from .parameters import TorpedoParameters

__all__ = ["CONTROL_NAMES", "fin_forces", "propeller_forces", "rudder_and_planes"]

#: The five controls, in order.
CONTROL_NAMES = ("delta_top", "delta_bottom", "delta_starboard", "delta_port", "n_rpm")


def rudder_and_planes(delta_r: float, delta_s: float, n_rpm: float) -> np.ndarray:
    """The five controls of a rudder angle ``delta_r`` and a stern-plane angle ``delta_s`` (rad), as the
    reference simulator's step scenario distributes them: ``(d_r, -d_r, -d_s, d_s, n)``.

    Parameters
    ----------
    delta_r : float
        Rudder angle (rad); positive turns to starboard.
    delta_s : float
        Stern-plane angle (rad); negative climbs.
    n_rpm : float
        Propeller command (rpm).

    Returns
    -------
    numpy.ndarray
        The five controls in the order of :data:`CONTROL_NAMES` (not saturated here).

    Examples
    --------
    >>> rudder_and_planes(0.1, -0.05, 1000.0).tolist()
    [0.1, -0.1, 0.05, -0.05, 1000.0]
    """
    return np.array([delta_r, -delta_r, -delta_s, delta_s, n_rpm], dtype=float)


def fin_forces(nu_r, deltas, parameters: TorpedoParameters | None = None) -> np.ndarray:
    """Generalized force (6,) of the four fins at deflections ``deltas`` (rad) in the relative flow ``nu_r``.

    Parameters
    ----------
    nu_r : array_like
        Velocity relative to the water ``(u, v, w, p, q, r)`` in body axes (only u, v, w are used).
    deltas : array_like
        The four fin deflections (rad), in the order of :data:`~nonholonomic.dynamics.parameters.FIN_NAMES`
        (used as given: the limit applies to the fin states, not here).
    parameters : TorpedoParameters, optional
        The vehicle (default ``TorpedoParameters()``).

    Returns
    -------
    numpy.ndarray
        ``(X, Y, Z, K, M, N)`` in body axes about the CO (N, N m).

    Examples
    --------
    >>> tau = fin_forces([2.0, 0, 0, 0, 0, 0], [0.1, -0.1, 0.0, 0.0])   # rudders for a starboard turn
    >>> bool(tau[1] < 0), bool(tau[5] > 0), abs(float(tau[3])) < 1e-12
    (True, True, True)
    """
    p = parameters or TorpedoParameters()
    nu_r = np.asarray(nu_r, dtype=float)
    u, v, w = nu_r[:3]
    tau = np.zeros(6)
    for fin, delta in zip(p.fins, np.asarray(deltas, dtype=float)):
        sa, ca = np.sin(fin.angle), np.cos(fin.angle)
        U2 = u * u + (v * sa) ** 2 + (w * ca) ** 2
        f = 0.5 * p.rho * fin.area * fin.lift_coefficient * delta * U2
        F = f * fin.direction
        tau[:3] += F
        tau[3:] += np.cross(fin.position, F)
    return tau


def propeller_forces(speed: float, n_rpm: float, parameters: TorpedoParameters | None = None) -> np.ndarray:
    """Generalized force (6,) of the propeller at ``n_rpm`` (saturated) and water speed ``speed``.

    Parameters
    ----------
    speed : float
        Speed through the water ``U`` (m/s); the advance speed is ``wake_factor * speed``.
    n_rpm : float
        Propeller speed (rpm), clipped to ``[-n_max, n_max]``.
    parameters : TorpedoParameters, optional
        The vehicle (default ``TorpedoParameters()``).

    Returns
    -------
    numpy.ndarray
        ``((1 - t) X, 0, 0, roll_scale K, 0, 0)`` (N, N m).

    Examples
    --------
    >>> tau = propeller_forces(2.5, 1525.0)
    >>> round(float(tau[0]), 2), bool(tau[3] > 0)
    (41.2, True)
    >>> bool(np.all(propeller_forces(2.5, 3000.0) == tau))    # the command saturates at n_max
    True
    >>> propeller_forces(0.0, -1000.0).round(4)               # reversing: no advance term
    array([-44.992 ,   0.    ,   0.    ,  -0.1073,   0.    ,   0.    ])
    """
    p = parameters or TorpedoParameters()
    pr = p.propeller
    n = float(np.clip(n_rpm, -pr.n_max, pr.n_max)) / 60.0
    D = pr.diameter
    va = pr.wake_factor * speed
    if n > 0:
        X = p.rho * D**4 * (pr.kt_0 * abs(n) * n + (pr.kt_max - pr.kt_0) / pr.ja_max * (va / D) * abs(n))
        K = p.rho * D**5 * (pr.kq_0 * abs(n) * n + (pr.kq_max - pr.kq_0) / pr.ja_max * (va / D) * abs(n))
    else:
        X = p.rho * D**4 * pr.kt_0 * abs(n) * n
        K = p.rho * D**5 * pr.kq_0 * abs(n) * n
    return np.array([(1.0 - pr.thrust_deduction) * X, 0.0, 0.0, pr.roll_scale * K, 0.0, 0.0])
