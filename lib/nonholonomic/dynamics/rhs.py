"""The torpedo's equations of motion as compiled scalar code (numba), for the library's DOP853.

:func:`torpedo_model` writes the 17 derivatives of the state (see :mod:`~nonholonomic.dynamics.equations`
for the same model in matrix form) for given commands, reading every constant from a flat parameter
vector built by :func:`parameter_vector` (so a new vehicle, current or command never recompiles).  It
allocates nothing: matrices are read from the parameter vector and products are written out.  ``rhs``
and ``events`` are the integrator's kernels ``(t, y, p, out)``; the commands are the first five entries
of ``p``.  A closed loop calls :func:`torpedo_model` from its own kernel with computed commands.

Parameter layout (offsets are module constants): commands (5), ``M^-1`` (36), ``M_RB`` (36), ``M_A``
(36), Munk switch, linear damping diagonal (6), its decay rate, ``W``, ``B``, ``r_bg`` (3), ``r_bb`` (3),
``rho``, ``L``, ``D``, ``C_d,2D``, strip count, ``S``, ``C_D0``, ``C_L_alpha``, ``1/(pi e AR)``, per fin
``(1/2 rho S_fin C_L, x, y, z, sin a, cos a)`` (4 x 6), ``T_delta``, ``delta_max``, propeller (11), the
current in NED (3).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .damping import linear_damping_diagonal
from .mass import added_mass_matrix, mass_matrix, rigid_body_mass_matrix
from .parameters import TorpedoParameters

__all__ = ["N_PARAMETERS", "N_STATES", "events", "parameter_vector", "rhs", "torpedo_model"]

N_STATES = 17
CMD, MINV, MRB, MA = 0, 5, 41, 77
KEEP_MUNK, DLIN, DECAY, W, B, RG, RB = 113, 114, 120, 121, 122, 123, 126
RHO, LENGTH, DIAM, CD2D, NSTRIP, S_REF, CD0, CLA, INDUCED = 129, 130, 131, 132, 133, 134, 135, 136, 137
FIN, T_DELTA, DELTA_MAX = 138, 162, 163
PROP = 164  # rho D^4, rho D^5, KT0, KQ0, KT slope / D, KQ slope / D, wake, t, roll scale, n_max, T_n
CURRENT = 175
N_PARAMETERS = 178

_OPTIONS = {"cache": True, "nogil": True, "error_model": "numpy", "fastmath": False}


def parameter_vector(parameters: TorpedoParameters | None = None, controls=None) -> np.ndarray:
    """The flat parameter vector of :func:`torpedo_model` (commands first, zero if not given).

    Parameters
    ----------
    parameters : TorpedoParameters, optional
        The vehicle (default ``TorpedoParameters()``).
    controls : array_like, optional
        The five commands written into the first entries (default zeros).

    Returns
    -------
    numpy.ndarray
        :data:`N_PARAMETERS` floats in the layout of the module docstring.

    Examples
    --------
    >>> p = parameter_vector()
    >>> p.shape, bool(np.isfinite(p).all())
    ((178,), True)
    >>> parameter_vector(controls=[0.1, -0.1, 0.0, 0.0, 1525.0])[CMD : CMD + 5].tolist()
    [0.1, -0.1, 0.0, 0.0, 1525.0]
    >>> parameter_vector(TorpedoParameters().with_current(0.5, np.pi / 2))[CURRENT : CURRENT + 3].round(6)
    array([0. , 0.5, 0. ])
    """
    pr = parameters or TorpedoParameters()
    p = np.zeros(N_PARAMETERS)
    if controls is not None:
        p[CMD : CMD + 5] = np.asarray(controls, dtype=float)
    p[MINV : MINV + 36] = np.linalg.inv(mass_matrix(pr)).ravel()
    p[MRB : MRB + 36] = rigid_body_mass_matrix(pr).ravel()
    p[MA : MA + 36] = added_mass_matrix(pr).ravel()
    p[KEEP_MUNK] = 1.0 if pr.munk_terms else 0.0
    p[DLIN : DLIN + 6] = linear_damping_diagonal(pr)
    p[DECAY] = pr.linear_damping_decay
    p[W], p[B] = pr.weight, pr.buoyancy
    p[RG : RG + 3] = pr.r_bg
    p[RB : RB + 3] = pr.r_bb
    p[RHO], p[LENGTH], p[DIAM] = pr.rho, pr.length, pr.diameter
    p[CD2D], p[NSTRIP] = pr.cross_flow_coefficient, pr.cross_flow_strips
    p[S_REF], p[CD0], p[CLA] = pr.wetted_reference_area, pr.zero_lift_drag_coefficient, pr.lift_slope
    p[INDUCED] = 1.0 / (math.pi * pr.oswald_efficiency * pr.aspect_ratio)
    for k, fin in enumerate(pr.fins):
        x, y, z = fin.position
        p[FIN + 6 * k : FIN + 6 * k + 6] = (
            0.5 * pr.rho * fin.area * fin.lift_coefficient, x, y, z, math.sin(fin.angle), math.cos(fin.angle),
        )  # fmt: skip
    p[T_DELTA], p[DELTA_MAX] = pr.fin_time_constant, pr.fin_limit
    q = pr.propeller
    D = q.diameter
    p[PROP : PROP + 11] = (
        pr.rho * D**4, pr.rho * D**5, q.kt_0, q.kq_0, (q.kt_max - q.kt_0) / q.ja_max / D,
        (q.kq_max - q.kq_0) / q.ja_max / D, q.wake_factor, q.thrust_deduction, q.roll_scale, q.n_max,
        q.time_constant,
    )  # fmt: skip
    speed, direction = pr.current_speed, pr.current_direction
    p[CURRENT : CURRENT + 3] = (speed * math.cos(direction), speed * math.sin(direction), 0.0)
    return p


@numba.njit(**_OPTIONS)
def _row(p, base, i, a0, a1, a2, a3, a4, a5):
    k = base + 6 * i
    return p[k] * a0 + p[k + 1] * a1 + p[k + 2] * a2 + p[k + 3] * a3 + p[k + 4] * a4 + p[k + 5] * a5


@numba.njit(**_OPTIONS)
def _clip(x, limit):
    if x > limit:
        return limit
    if x < -limit:
        return -limit
    return x


@numba.njit(**_OPTIONS)
def torpedo_model(y, p, c0, c1, c2, c3, c4, out):
    """Write ``y'`` (17) for the commands ``(c0, ..., c4)`` into ``out`` (see the module docstring).

    Parameters
    ----------
    y : numpy.ndarray
        The state; its first 17 entries are read (a closed loop's longer state may be passed).
    p : numpy.ndarray
        A parameter vector that starts with :func:`parameter_vector`'s (its commands are not read).
    c0, c1, c2, c3, c4 : float
        The commanded fin angles (top, bottom, starboard, port; rad) and rpm, saturated here.
    out : numpy.ndarray
        Receives the 17 derivatives (its first 17 entries are written).

    Examples
    --------
    >>> p = parameter_vector()
    >>> y = np.zeros(N_STATES); y[6] = 2.0; y[16] = 1525.0
    >>> out = np.empty(N_STATES)
    >>> torpedo_model(y, p, 0.1, -0.1, 0.0, 0.0, 1525.0, out)
    >>> out[12:].round(4)           # the rudders start to move at (0.1 - 0) / T_delta
    array([ 1., -1.,  0.,  0.,  0.])
    """
    phi, theta, psi = y[3], y[4], y[5]
    u, v, w, pp, q, r = y[6], y[7], y[8], y[9], y[10], y[11]
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    R00, R01, R02 = cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st
    R10, R11, R12 = sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf
    R20, R21, R22 = -st, ct * sf, ct * cf
    # current: body components and their rate (constant in NED)
    vn, ve, vd = p[CURRENT], p[CURRENT + 1], p[CURRENT + 2]
    cu = R00 * vn + R10 * ve + R20 * vd
    cv = R01 * vn + R11 * ve + R21 * vd
    cw = R02 * vn + R12 * ve + R22 * vd
    dcu = -(q * cw - r * cv)
    dcv = -(r * cu - pp * cw)
    dcw = -(pp * cv - q * cu)
    ur, vr, wr = u - cu, v - cv, w - cw
    # Coriolis of the rigid body and of the added mass (Kirchhoff form), at the relative velocity
    a0 = _row(p, MRB, 0, ur, vr, wr, pp, q, r)
    a1 = _row(p, MRB, 1, ur, vr, wr, pp, q, r)
    a2 = _row(p, MRB, 2, ur, vr, wr, pp, q, r)
    a3 = _row(p, MRB, 3, ur, vr, wr, pp, q, r)
    a4 = _row(p, MRB, 4, ur, vr, wr, pp, q, r)
    a5 = _row(p, MRB, 5, ur, vr, wr, pp, q, r)
    b0 = _row(p, MA, 0, ur, vr, wr, pp, q, r)
    b1 = _row(p, MA, 1, ur, vr, wr, pp, q, r)
    b2 = _row(p, MA, 2, ur, vr, wr, pp, q, r)
    b3 = _row(p, MA, 3, ur, vr, wr, pp, q, r)
    b4 = _row(p, MA, 4, ur, vr, wr, pp, q, r)
    b5 = _row(p, MA, 5, ur, vr, wr, pp, q, r)
    e0, e1, e2 = a0 + b0, a1 + b1, a2 + b2
    e3, e4, e5 = a3 + b3, a4 + b4, a5 + b5
    # C nu = [nu2 x e1 ; nu1 x e1 + nu2 x e2]
    C0 = q * e2 - r * e1
    C1 = r * e0 - pp * e2
    C2 = pp * e1 - q * e0
    C3 = vr * e2 - wr * e1 + q * e5 - r * e4
    C4 = wr * e0 - ur * e2 + r * e3 - pp * e5
    C5 = ur * e1 - vr * e0 + pp * e4 - q * e3
    if p[KEEP_MUNK] == 0.0:  # the entries of C_A the reference drops (skew pairs)
        C0 -= b2 * q - b1 * r
        C1 -= b0 * r
        C2 -= -b0 * q
        C4 -= -b2 * ur + b0 * wr
        C5 -= b1 * ur - b0 * vr
    # linear damping, fading in surge and sway with the relative speed
    U2 = ur * ur + vr * vr + wr * wr
    U = math.sqrt(U2)
    fade = math.exp(-p[DECAY] * U)
    f0 = -p[DLIN] * fade * ur - C0
    f1 = -p[DLIN + 1] * fade * vr - C1
    f2 = -p[DLIN + 2] * wr - C2
    f3 = -p[DLIN + 3] * pp - C3
    f4 = -p[DLIN + 4] * q - C4
    f5 = -p[DLIN + 5] * r - C5
    # restoring forces g(eta), moved to the right-hand side
    Wt, Bt = p[W], p[B]
    gx, gy, gz = p[RG] * Wt - p[RB] * Bt, p[RG + 1] * Wt - p[RB + 1] * Bt, p[RG + 2] * Wt - p[RB + 2] * Bt
    f0 -= (Wt - Bt) * st
    f1 -= -(Wt - Bt) * ct * sf
    f2 -= -(Wt - Bt) * ct * cf
    f3 -= -gy * ct * cf + gz * ct * sf
    f4 -= gz * st + gx * ct * cf
    f5 -= -gx * ct * sf - gy * st
    # cross-flow drag (strip theory)
    n_strips = int(p[NSTRIP])
    length = p[LENGTH]
    dx = length / n_strips
    k_cf = 0.5 * p[RHO] * p[DIAM] * p[CD2D] * dx
    for i in range(n_strips + 1):
        x = -0.5 * length + i * dx
        c = vr + x * r
        f1 -= k_cf * abs(c) * c
        f5 -= k_cf * x * abs(c) * c
    # lift and drag of the hull
    alpha = math.atan2(wr, ur)
    cl = p[CLA] * alpha
    cd = p[CD0] + cl * cl * p[INDUCED]
    qs = 0.5 * p[RHO] * U2 * p[S_REF]
    ca, sa = math.cos(alpha), math.sin(alpha)
    f0 += -ca * qs * cd + sa * qs * cl
    f2 += -sa * qs * cd - ca * qs * cl
    # fins
    limit = p[DELTA_MAX]
    for k in range(4):
        base = FIN + 6 * k
        s_a, c_a = p[base + 4], p[base + 5]
        delta = _clip(y[12 + k], limit)
        Uf2 = ur * ur + (vr * s_a) ** 2 + (wr * c_a) ** 2
        lift = p[base] * delta * Uf2
        Fy, Fz = lift * s_a, -lift * c_a
        px, py, pz = p[base + 1], p[base + 2], p[base + 3]
        f1 += Fy
        f2 += Fz
        f3 += py * Fz - pz * Fy
        f4 += -px * Fz
        f5 += px * Fy
    # propeller
    n_max = p[PROP + 9]
    n = _clip(y[16], n_max) / 60.0
    va = p[PROP + 6] * U
    if n > 0.0:
        X = p[PROP] * (p[PROP + 2] * abs(n) * n + p[PROP + 4] * va * abs(n))
        K = p[PROP + 1] * (p[PROP + 3] * abs(n) * n + p[PROP + 5] * va * abs(n))
    else:
        X = p[PROP] * p[PROP + 2] * abs(n) * n
        K = p[PROP + 1] * p[PROP + 3] * abs(n) * n
    f0 += (1.0 - p[PROP + 7]) * X
    f3 += p[PROP + 8] * K
    # nu' = nu_c' + M^-1 f
    out[6] = dcu + _row(p, MINV, 0, f0, f1, f2, f3, f4, f5)
    out[7] = dcv + _row(p, MINV, 1, f0, f1, f2, f3, f4, f5)
    out[8] = dcw + _row(p, MINV, 2, f0, f1, f2, f3, f4, f5)
    out[9] = _row(p, MINV, 3, f0, f1, f2, f3, f4, f5)
    out[10] = _row(p, MINV, 4, f0, f1, f2, f3, f4, f5)
    out[11] = _row(p, MINV, 5, f0, f1, f2, f3, f4, f5)
    # kinematics eta' = J(eta) nu
    out[0] = R00 * u + R01 * v + R02 * w
    out[1] = R10 * u + R11 * v + R12 * w
    out[2] = R20 * u + R21 * v + R22 * w
    out[3] = pp + (sf * q + cf * r) * st / ct
    out[4] = cf * q - sf * r
    out[5] = (sf * q + cf * r) / ct
    # actuators: first-order lags towards the saturated commands
    t_delta = p[T_DELTA]
    out[12] = (_clip(c0, limit) - y[12]) / t_delta
    out[13] = (_clip(c1, limit) - y[13]) / t_delta
    out[14] = (_clip(c2, limit) - y[14]) / t_delta
    out[15] = (_clip(c3, limit) - y[15]) / t_delta
    out[16] = (_clip(c4, n_max) - y[16]) / p[PROP + 10]


_SIGNATURE = "void(float64, float64[::1], float64[::1], float64[::1])"


@numba.njit(_SIGNATURE, **_OPTIONS)
def rhs(t, y, p, out):
    """The integrator's kernel: :func:`torpedo_model` with the commands ``p[0:5]``.

    Parameters
    ----------
    t : float
        Time (unused: the model is time-invariant between switches of the commands).
    y : numpy.ndarray
        The 17 states.
    p : numpy.ndarray
        :func:`parameter_vector` with the commands.
    out : numpy.ndarray
        Receives ``y'`` (17).

    Examples
    --------
    >>> from nonholonomic.dynamics.equations import state_derivative
    >>> p = parameter_vector(controls=[0, 0, 0, 0, 1525.0])
    >>> y = np.zeros(N_STATES); y[6] = 2.0; y[16] = 1525.0
    >>> out = np.empty(N_STATES)
    >>> rhs(0.0, y, p, out)
    >>> bool(np.allclose(out, state_derivative(y, [0, 0, 0, 0, 1525.0])))   # the matrix form agrees
    True
    """
    torpedo_model(y, p, p[CMD], p[CMD + 1], p[CMD + 2], p[CMD + 3], p[CMD + 4], out)


@numba.njit(_SIGNATURE, **_OPTIONS)
def events(t, y, p, out):
    """The Euler-angle singularity: ``cos(theta)`` (the run stops before it reaches the margin).

    Parameters
    ----------
    t : float
        Time (unused).
    y : numpy.ndarray
        The 17 states.
    p : numpy.ndarray
        :func:`parameter_vector` (unused).
    out : numpy.ndarray
        Receives the one event function.

    Examples
    --------
    >>> y = np.zeros(N_STATES); y[4] = 0.3
    >>> out = np.empty(1)
    >>> events(0.0, y, parameter_vector(), out)
    >>> out.round(6)
    array([0.955336])
    """
    out[0] = math.cos(y[4])
