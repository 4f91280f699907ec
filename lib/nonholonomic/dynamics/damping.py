"""Dissipative forces of the torpedo: linear damping, cross-flow drag, and the hull's lift and drag.

* **Linear damping** ``D nu_r``: diagonal, from time constants (surge, sway, heave, yaw) and relative
  damping ratios of the pendulum modes (roll, pitch).  The surge and sway terms fade as ``exp(-3 U_r)``:
  they matter at low speed, where the quadratic terms below vanish.
* **Cross-flow drag** (strip theory): each strip of length ``dx`` at ``x`` meets the cross flow
  ``v_r + x r`` and resists with ``-1/2 rho D C_d,2D |v_r + x r| (v_r + x r) dx``; summed over the hull
  this gives a sway force and a yaw moment (the reference's 21 points ``x = -L/2, ..., L/2``).
* **Lift and drag** of the hull seen as a wing of span ``D`` and area ``S = 0.7 L D`` at the angle of
  attack ``alpha = atan2(w_r, u_r)``: ``C_L = C_L_alpha alpha``, ``C_D = C_D0 + C_L^2 / (pi e AR)``,
  rotated from flow to body axes.

All three take power out of the relative motion for every velocity (the tests check it on random ones):
``nu_r^T D nu_r > 0``, and the cross-flow and lift-drag forces never push along ``nu_r``.
"""

from __future__ import annotations

import math

import numpy as np

from .mass import mass_matrix
from .parameters import TorpedoParameters

__all__ = ["cross_flow_drag", "lift_and_drag", "linear_damping_diagonal", "linear_damping_matrix"]


def linear_damping_diagonal(parameters: TorpedoParameters | None = None) -> np.ndarray:
    """The diagonal of the linear damping matrix at zero speed (N s/m, N m s/rad).

    Surge, sway, heave and yaw from the time constants (``M_ii / T``); roll and pitch from the relative
    damping of the pendulum modes (``2 zeta omega M_ii``, ``omega^2 = W (z_g - z_b) / M_ii``).

    Parameters
    ----------
    parameters : TorpedoParameters, optional
        The vehicle, whose time constants and damping ratios are used (default ``TorpedoParameters()``).

    Returns
    -------
    numpy.ndarray
        Shape (6,), every entry positive.

    Examples
    --------
    >>> d = linear_damping_diagonal()
    >>> bool(np.all(d > 0))
    True
    >>> d.round(3)
    array([ 1.593,  3.023,  3.023,  0.589, 10.787,  7.454])
    """
    p = parameters or TorpedoParameters()
    M = mass_matrix(p)
    bg = p.r_bg[2] - p.r_bb[2]
    w_roll = math.sqrt(p.weight * bg / M[3, 3])
    w_pitch = math.sqrt(p.weight * bg / M[4, 4])
    return np.array(
        [
            M[0, 0] / p.t_surge,
            M[1, 1] / p.t_sway,
            M[2, 2] / p.t_sway,
            M[3, 3] * 2.0 * p.zeta_roll * w_roll,
            M[4, 4] * 2.0 * p.zeta_pitch * w_pitch,
            M[5, 5] / p.t_yaw,
        ]
    )


def linear_damping_matrix(nu_r, parameters: TorpedoParameters | None = None) -> np.ndarray:
    """``D(nu_r)``: :func:`linear_damping_diagonal` with surge and sway scaled by ``exp(-3 U_r)``.

    ``U_r = |(u_r, v_r, w_r)|``; the rate 3 is ``parameters.linear_damping_decay``.

    Parameters
    ----------
    nu_r : array_like
        Velocity relative to the water ``(u, v, w, p, q, r)`` in body axes (m/s, rad/s).
    parameters : TorpedoParameters, optional
        The vehicle (default ``TorpedoParameters()``).

    Returns
    -------
    numpy.ndarray
        The (6, 6) diagonal matrix.

    Examples
    --------
    >>> D0 = linear_damping_matrix(np.zeros(6)); D2 = linear_damping_matrix([2.0, 0, 0, 0, 0, 0])
    >>> bool(D2[0, 0] < D0[0, 0]), bool(D2[5, 5] == D0[5, 5])
    (True, True)
    """
    p = parameters or TorpedoParameters()
    nu_r = np.asarray(nu_r, dtype=float)
    d = linear_damping_diagonal(p)
    fade = math.exp(-p.linear_damping_decay * float(np.linalg.norm(nu_r[:3])))
    d[0] *= fade
    d[1] *= fade
    return np.diag(d)


def cross_flow_drag(nu_r, parameters: TorpedoParameters | None = None) -> np.ndarray:
    """Strip-theory cross-flow force ``(0, Y, 0, 0, 0, N)`` (N, N m).

    Parameters
    ----------
    nu_r, parameters
        As for :func:`linear_damping_matrix`.

    Returns
    -------
    numpy.ndarray
        Shape (6,): only the sway force and the yaw moment are non-zero.

    Examples
    --------
    >>> tau = cross_flow_drag([0.0, 0.2, 0.0, 0.0, 0.0, 0.0])
    >>> bool(tau[1] < 0), abs(float(tau[5])) < 1e-12     # opposes sway; symmetric hull: no moment
    (True, True)
    """
    p = parameters or TorpedoParameters()
    nu_r = np.asarray(nu_r, dtype=float)
    n = p.cross_flow_strips
    dx = p.length / n
    x = -p.length / 2.0 + dx * np.arange(n + 1)
    cross = nu_r[1] + x * nu_r[5]
    k = 0.5 * p.rho * p.diameter * p.cross_flow_coefficient * dx
    Y = -k * float(np.sum(np.abs(cross) * cross))
    N = -k * float(np.sum(x * np.abs(cross) * cross))
    return np.array([0.0, Y, 0.0, 0.0, 0.0, N])


def lift_and_drag(nu_r, parameters: TorpedoParameters | None = None) -> np.ndarray:
    """The hull's lift and drag in body axes ``(X, 0, Z, 0, 0, 0)`` (N).

    Parameters
    ----------
    nu_r : array_like
        The relative velocity, as for :func:`linear_damping_matrix`.
    parameters : TorpedoParameters, optional
        The vehicle.

    Returns
    -------
    numpy.ndarray
        Shape (6,): surge and heave forces.

    Examples
    --------
    >>> tau = lift_and_drag([2.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    >>> bool(tau[0] < 0), float(tau[2])                       # pure drag at zero angle of attack
    (True, 0.0)
    """
    p = parameters or TorpedoParameters()
    nu_r = np.asarray(nu_r, dtype=float)
    u, v, w = nu_r[:3]
    alpha = math.atan2(w, u)
    U2 = u * u + v * v + w * w
    cl = p.lift_slope * alpha
    cd = p.zero_lift_drag_coefficient + cl * cl / (math.pi * p.oswald_efficiency * p.aspect_ratio)
    q_s = 0.5 * p.rho * U2 * p.wetted_reference_area
    drag, lift = q_s * cd, q_s * cl
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([-ca * drag + sa * lift, 0.0, -sa * drag - ca * lift, 0.0, 0.0, 0.0])
