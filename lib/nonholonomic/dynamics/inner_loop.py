"""The inner loop: commanded kinematic inputs ``(v, omega_x, omega_y, omega_z)`` -> fin angles and rpm.

The kinematic model's inputs are the surge speed and the three body rates, ``(u, p, q, r)`` of the
torpedo.  Each of these four degrees of freedom is driven through one virtual actuator: the propeller's
thrust (surge), a common deflection of all four fins (roll), the stern planes in opposition (pitch) and
the rudders in opposition (yaw).  Per channel the loop is a **feedback linearization of the diagonal
model**: it asks for the generalized force

    tau_i = M_ii (k_i (c_i - nu_i) + k_I,i z_i) + D_ii nu_i + g_i(eta) (- the propeller's roll moment)

(``c_i`` the command, ``z_i' = c_i - nu_i`` an integral state) and inverts the actuator:
``delta = tau / (b U_r^2)`` with the fins' effectiveness ``b`` at unit speed, thrust -> rpm through the
propeller's quadratic in ``n``.  What the diagonal model leaves out (cross-flow drag, the sway and heave
the fins also push, the couplings of ``M`` and ``C``, the 0.1 s actuator lags) is left to the integral
action and the gains.

**Allocation and saturation.**  ``top = d_r + d_phi``, ``bottom = -d_r + d_phi``,
``starboard = -d_s + d_phi``, ``port = d_s + d_phi`` (the reference simulator's signs).  Steering comes
first: rudders and planes may use the whole fin limit, roll gets what they leave, at most ``roll_share``
of the limit (the pendulum keeps roll stable without help), so no fin is ever commanded beyond its
limit; the rpm is clipped at +-1525.  A saturated channel stops integrating (anti-windup).

Roll is the weak channel: four fins 0.1 m from the axis give about 5 N m per radian of common deflection
at 2.5 m/s, against a pendulum stiffness ``W z_g`` of 6 N m/rad; the vehicle can hold only small roll
angles and its roll rate follows slowly.  At low speed every fin loses its authority (``b U_r^2``); the
loop then divides by ``max(U_r, U_min)^2`` and saturates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from .actuators import fin_forces
from .damping import linear_damping_diagonal
from .mass import mass_matrix
from .parameters import TorpedoParameters
from .rhs import CURRENT, DELTA_MAX, PROP

__all__ = ["N_INNER", "InnerLoopGains", "inner_commands", "inner_parameter_vector"]

N_INNER = 24


@dataclass(frozen=True)
class InnerLoopGains:
    """Bandwidths (1/s) and integral gains (1/s^2) of the four channels, and the loop's limits.

    Parameters
    ----------
    bandwidth : tuple of 4 float, optional
        ``(k_u, k_p, k_q, k_r)`` (1/s): the proportional gains of surge, roll, pitch and yaw.
    integral : tuple of 4 float, optional
        ``k_I`` (1/s^2) of the same channels.
    min_speed : float, optional
        U_min (m/s): below it the fins are treated as at U_min (their authority ``b U_r^2`` vanishes).
    roll_share : float, optional
        Fraction of the fin limit the roll channel may use (steering comes first).

    Examples
    --------
    >>> InnerLoopGains().bandwidth
    (1.0, 2.0, 2.0, 2.0)
    >>> InnerLoopGains(bandwidth=(0.5, 1.0, 1.0, 1.0), roll_share=0.2).roll_share
    0.2
    """

    bandwidth: tuple[float, float, float, float] = (1.0, 2.0, 2.0, 2.0)  #: k_u, k_p, k_q, k_r
    integral: tuple[float, float, float, float] = (0.2, 0.5, 0.5, 0.5)  #: k_I for u, p, q, r
    min_speed: float = 0.5  #: U_min (m/s): below it the fins are treated as at U_min
    roll_share: float = 0.4  #: fraction of the fin limit the roll channel may use


def inner_parameter_vector(parameters: TorpedoParameters, gains: InnerLoopGains | None = None) -> np.ndarray:
    """The inner loop's constants (see :func:`inner_commands`).

    Layout (:data:`N_INNER` entries): bandwidths (4), integral gains (4), the diagonal mass
    ``M_uu, M_pp, M_qq, M_rr`` (4) and linear damping (4) of the four channels, the hull's drag factor
    ``1/2 rho S C_D0``, the fins' roll, pitch and yaw effectiveness at unit speed (3), ``U_min``, the
    roll channel's fin limit, the pendulum stiffness ``W (z_g - z_b)`` and the damping's decay rate.

    Parameters
    ----------
    parameters : TorpedoParameters
        The vehicle.
    gains : InnerLoopGains, optional
        The loop's gains (default ``InnerLoopGains()``).

    Examples
    --------
    >>> p = inner_parameter_vector(TorpedoParameters())
    >>> p.shape, bool(p[17] < 0), bool(p[18] < 0), bool(p[19] > 0)   # roll, pitch, yaw effectiveness
    ((24,), True, True, True)
    >>> q = inner_parameter_vector(TorpedoParameters(), InnerLoopGains(bandwidth=(0.5, 1.0, 1.0, 1.0)))
    >>> q[0:4].tolist(), round(float(q[21]), 4)     # the roll channel's limit: 0.4 x 15 deg
    ([0.5, 1.0, 1.0, 1.0], 0.1047)
    """
    g = gains or InnerLoopGains()
    M = mass_matrix(parameters)
    D = linear_damping_diagonal(parameters)
    unit = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    b_roll = fin_forces(unit, [1.0, 1.0, 1.0, 1.0], parameters)[3]
    b_pitch = fin_forces(unit, [0.0, 0.0, -1.0, 1.0], parameters)[4]
    b_yaw = fin_forces(unit, [1.0, -1.0, 0.0, 0.0], parameters)[5]
    p = np.zeros(N_INNER)
    p[0:4] = g.bandwidth
    p[4:8] = g.integral
    p[8:12] = M[0, 0], M[3, 3], M[4, 4], M[5, 5]
    p[12:16] = D[0], D[3], D[4], D[5]
    p[16] = 0.5 * parameters.rho * parameters.wetted_reference_area * parameters.zero_lift_drag_coefficient
    p[17:20] = b_roll, b_pitch, b_yaw
    p[20] = g.min_speed
    p[21] = g.roll_share * parameters.fin_limit
    p[22] = parameters.weight * (parameters.r_bg[2] - parameters.r_bb[2])
    p[23] = parameters.linear_damping_decay
    return p


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _clip(x, limit):
    return min(max(x, -limit), limit)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def inner_commands(y, pt, o, c_u, c_p, c_q, c_r, z_u, z_p, z_q, z_r):
    """Fin and propeller commands and integrator rates for the kinematic commands ``(c_u, c_p, c_q, c_r)``.

    ``y`` is the torpedo's state (17 entries read), ``pt`` a parameter vector that starts with the
    torpedo's (see :mod:`~nonholonomic.dynamics.rhs`) and holds the inner loop's constants
    (:func:`inner_parameter_vector`) from offset ``o`` on.
    Returns ``(d_top, d_bottom, d_starboard, d_port, n_rpm, z_u', z_p', z_q', z_r', saturated)``;
    ``saturated`` adds 1 if the rudders or planes are at their limit, 2 for the roll channel, 4 for the
    propeller.

    Parameters
    ----------
    y : numpy.ndarray
        The torpedo's state (its first 17 entries).
    pt : numpy.ndarray
        The torpedo's parameter vector followed, from offset ``o``, by :func:`inner_parameter_vector`.
    o : int
        Where the inner loop's constants start in ``pt``.
    c_u, c_p, c_q, c_r : float
        The commanded surge speed (m/s) and body rates (rad/s).
    z_u, z_p, z_q, z_r : float
        The four integral states.

    Examples
    --------
    >>> from nonholonomic.dynamics.rhs import N_PARAMETERS, N_STATES, parameter_vector
    >>> p = TorpedoParameters()
    >>> pt = np.concatenate([parameter_vector(p), inner_parameter_vector(p)])
    >>> y = np.zeros(N_STATES); y[6] = 1.5; y[16] = 1000.0          # 1.5 m/s, 1000 rpm
    >>> k = inner_commands(y, pt, N_PARAMETERS, 1.5, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0)
    >>> np.round(k[:4], 4).tolist()    # a yaw rate of 2 rad/s: rudders at the limit, nothing left for roll
    [0.2618, -0.2618, 0.0, 0.0]
    >>> k[8], k[9]                     # the yaw integrator stops (anti-windup); steering and roll saturated
    (0.0, 3.0)
    """
    phi, theta, psi = y[3], y[4], y[5]
    u, p, q, r = y[6], y[9], y[10], y[11]
    cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    vn, ve = pt[CURRENT], pt[CURRENT + 1]
    # the current in body axes (R^T v_c for a horizontal current), for the speed through the water
    cu = cp * ct * vn + sp * ct * ve
    cv = (-sp * cf + cp * st * sf) * vn + (cp * cf + sf * st * sp) * ve
    cw = (sp * sf + cp * cf * st) * vn + (-cp * sf + st * sp * cf) * ve
    ur, vr, wr = u - cu, y[7] - cv, y[8] - cw
    U_true = math.sqrt(ur * ur + vr * vr + wr * wr)
    U = max(U_true, pt[o + 20])
    U2 = U * U
    e_u, e_p, e_q, e_r = c_u - u, c_p - p, c_q - q, c_r - r
    # surge: thrust for the commanded acceleration plus the drag at the present speed
    fade = math.exp(-pt[o + 23] * U_true)
    X_req = (
        pt[o + 8] * (pt[o + 0] * e_u + pt[o + 4] * z_u) + pt[o + 16] * abs(ur) * ur + pt[o + 12] * fade * ur
    )
    rho_d4, kt0, kt_slope = pt[PROP], pt[PROP + 2], pt[PROP + 4]
    wake, t_ded, n_max = pt[PROP + 6], pt[PROP + 7], pt[PROP + 9]
    x_p = X_req / ((1.0 - t_ded) * rho_d4)
    if x_p >= 0.0:
        b = kt_slope * wake * U_true
        n_rps = (-b + math.sqrt(b * b + 4.0 * kt0 * x_p)) / (2.0 * kt0)
    else:
        n_rps = -math.sqrt(-x_p / kt0)
    rpm_raw = 60.0 * n_rps
    rpm = _clip(rpm_raw, n_max)
    # the propeller's roll moment at the present rpm (the loop compensates it)
    n_now = _clip(y[16], n_max) / 60.0
    va = wake * U_true
    if n_now > 0.0:
        K_prop = pt[PROP + 1] * (pt[PROP + 3] * n_now * n_now + pt[PROP + 5] * va * n_now)
    else:
        K_prop = -pt[PROP + 1] * pt[PROP + 3] * n_now * n_now
    K_prop *= pt[PROP + 8]
    wzg = pt[o + 22]
    K_req = pt[o + 9] * (pt[o + 1] * e_p + pt[o + 5] * z_p) + pt[o + 13] * p + wzg * ct * sf - K_prop
    M_req = pt[o + 10] * (pt[o + 2] * e_q + pt[o + 6] * z_q) + pt[o + 14] * q + wzg * st
    N_req = pt[o + 11] * (pt[o + 3] * e_r + pt[o + 7] * z_r) + pt[o + 15] * r
    limit = pt[DELTA_MAX]
    # steering first (rudders, planes), roll gets what is left of the fin limit, up to its share
    d_s_raw = M_req / (pt[o + 18] * U2)
    d_r_raw = N_req / (pt[o + 19] * U2)
    d_s = _clip(d_s_raw, limit)
    d_r = _clip(d_r_raw, limit)
    roll_limit = min(pt[o + 21], limit - max(abs(d_s), abs(d_r)))
    d_phi_raw = K_req / (pt[o + 17] * U2)
    d_phi = _clip(d_phi_raw, roll_limit)
    sat_u = rpm != rpm_raw
    sat_p = d_phi != d_phi_raw
    sat_q = d_s != d_s_raw
    sat_r = d_r != d_r_raw
    dz_u = 0.0 if sat_u else e_u
    dz_p = 0.0 if sat_p else e_p
    dz_q = 0.0 if sat_q else e_q
    dz_r = 0.0 if sat_r else e_r
    # which channels are saturated: 1 steering (rudders or planes), 2 roll, 4 propeller
    saturated = (1.0 if (sat_q or sat_r) else 0.0) + (2.0 if sat_p else 0.0) + (4.0 if sat_u else 0.0)
    return (d_r + d_phi, -d_r + d_phi, -d_s + d_phi, d_s + d_phi, rpm, dz_u, dz_p, dz_q, dz_r, saturated)
