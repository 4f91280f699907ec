"""The torpedo's equations of motion in matrix form, evaluated with numpy (readable; not for loops).

State ``y`` (17): ``eta = (x, y, z, phi, theta, psi)`` (NED position, zyx Euler angles),
``nu = (u, v, w, p, q, r)`` (body velocities), the four fin angles and the propeller rpm.  With the
relative velocity ``nu_r = nu - nu_c`` (``nu_c = (R^T v_c, 0)`` a current constant in NED, so
``nu_c' = (-omega x nu_c, 0)``):

    eta'  = J(eta) nu
    M nu_r' + C_RB(nu_r) nu_r + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau_fins + tau_prop
                                                                       + tau_cross-flow + tau_lift-drag
    nu'   = nu_c' + nu_r'
    T_delta delta' = sat(delta_c) - delta,   T_n n' = sat(n_c) - n

This module is the model written as the textbook writes it; :mod:`nonholonomic.dynamics.rhs` is the
same model as compiled scalar code, and the tests check that both agree at random states.
"""

from __future__ import annotations

import math

import numpy as np

from .actuators import fin_forces, propeller_forces
from .coriolis import coriolis_matrix, without_munk_terms
from .damping import cross_flow_drag, lift_and_drag, linear_damping_matrix
from .mass import added_mass_matrix, mass_matrix, rigid_body_mass_matrix
from .parameters import TorpedoParameters
from .restoring import restoring_forces

__all__ = ["current_velocity", "euler_kinematics", "rotation", "state_derivative"]


def rotation(phi: float, theta: float, psi: float) -> np.ndarray:
    """The zyx rotation ``R = R_z(psi) R_y(theta) R_x(phi)`` from body to NED.

    Parameters
    ----------
    phi : float
        Roll (rad).
    theta : float
        Pitch (rad).
    psi : float
        Yaw (rad).

    Examples
    --------
    >>> R = rotation(0.1, -0.2, 0.3)
    >>> bool(np.allclose(R @ R.T, np.eye(3)))
    True
    >>> (rotation(0.0, 0.0, np.pi / 2) @ [1.0, 0.0, 0.0]).round(6)   # heading east: body x is east
    array([0., 1., 0.])
    """
    cf, sf, ct, st, cp, sp = (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta),
                              math.cos(psi), math.sin(psi))  # fmt: skip
    return np.array(
        [
            [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
            [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
            [-st, ct * sf, ct * cf],
        ]
    )


def euler_kinematics(eta, nu) -> np.ndarray:
    """``eta' = J(eta) nu`` (singular at theta = +-pi/2).

    Parameters
    ----------
    eta : array_like
        Position and attitude ``(x, y, z, phi, theta, psi)`` (NED, zyx Euler angles).
    nu : array_like
        Body velocity ``(u, v, w, p, q, r)``.

    Returns
    -------
    numpy.ndarray
        ``eta'`` (6,): the NED velocity and the Euler angle rates.

    Examples
    --------
    >>> euler_kinematics(np.zeros(6), [1.0, 0, 0, 0, 0, 0.1]).tolist()
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.1]
    """
    eta, nu = np.asarray(eta, dtype=float), np.asarray(nu, dtype=float)
    phi, theta = eta[3], eta[4]
    cf, sf, ct, tt = math.cos(phi), math.sin(phi), math.cos(theta), math.tan(theta)
    T = np.array([[1.0, sf * tt, cf * tt], [0.0, cf, -sf], [0.0, sf / ct, cf / ct]])
    return np.concatenate([rotation(*eta[3:]) @ nu[:3], T @ nu[3:]])


def current_velocity(eta, nu, parameters: TorpedoParameters | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(nu_c, nu_c')``: the current in body axes and its rate for a current constant in NED.

    Parameters
    ----------
    eta : array_like
        Position and attitude ``(x, y, z, phi, theta, psi)``.
    nu : array_like
        Body velocity ``(u, v, w, p, q, r)`` (its angular part turns the current in body axes).
    parameters : TorpedoParameters, optional
        The vehicle (default ``TorpedoParameters()``).

    Examples
    --------
    >>> p = TorpedoParameters().with_current(0.5, 0.0)
    >>> nu_c, d = current_velocity(np.zeros(6), np.zeros(6), p)
    >>> nu_c.tolist()
    [0.5, 0.0, 0.0, 0.0, 0.0, 0.0]
    >>> nu_c, d = current_velocity([0, 0, 0, 0, 0, np.pi / 2], [0, 0, 0, 0, 0, 0.1], p)  # heading east
    >>> nu_c.round(6), d.round(6)           # the northward current flows to port; yawing turns it
    (array([ 0. , -0.5,  0. ,  0. ,  0. ,  0. ]), array([-0.05, -0.  ,  0.  ,  0.  ,  0.  ,  0.  ]))
    """
    p = parameters or TorpedoParameters()
    eta, nu = np.asarray(eta, dtype=float), np.asarray(nu, dtype=float)
    v_ned = p.current_speed * np.array([math.cos(p.current_direction), math.sin(p.current_direction), 0.0])
    c = rotation(*eta[3:]).T @ v_ned
    return np.concatenate([c, np.zeros(3)]), np.concatenate([-np.cross(nu[3:], c), np.zeros(3)])


def state_derivative(y, controls, parameters: TorpedoParameters | None = None) -> np.ndarray:
    """``y'`` (17,) at the state ``y`` (17,) under the commanded ``controls`` (5,), in matrix form.

    Parameters
    ----------
    y : array_like
        The state (17): ``eta`` (6), ``nu`` (6), the four fin angles (rad) and the propeller rpm.
    controls : array_like
        The five commands, in the order of :data:`~nonholonomic.dynamics.actuators.CONTROL_NAMES`
        (saturated here: fins at ``fin_limit``, rpm at ``n_max``).
    parameters : TorpedoParameters, optional
        The vehicle (default ``TorpedoParameters()``).

    Examples
    --------
    >>> y = np.zeros(17); y[6] = 2.0; y[16] = 1525.0
    >>> dy = state_derivative(y, [0, 0, 0, 0, 1525.0])
    >>> bool(dy[6] > 0), float(dy[0])                   # accelerating from 2 m/s towards 2.54 m/s
    (True, 2.0)
    """
    p = parameters or TorpedoParameters()
    y = np.asarray(y, dtype=float)
    controls = np.asarray(controls, dtype=float)
    eta, nu, deltas, n = y[:6], y[6:12], y[12:16], y[16]
    nu_c, dnu_c = current_velocity(eta, nu, p)
    nu_r = nu - nu_c
    C_RB = coriolis_matrix(rigid_body_mass_matrix(p), nu_r)
    C_A = coriolis_matrix(added_mass_matrix(p), nu_r)
    if not p.munk_terms:
        C_A = without_munk_terms(C_A)
    D = linear_damping_matrix(nu_r, p)
    deltas_used = np.clip(deltas, -p.fin_limit, p.fin_limit)
    tau = (
        fin_forces(nu_r, deltas_used, p)
        + propeller_forces(float(np.linalg.norm(nu_r[:3])), n, p)
        + cross_flow_drag(nu_r, p)
        + lift_and_drag(nu_r, p)
    )
    rhs = tau - (C_RB + C_A + D) @ nu_r - restoring_forces(eta[3], eta[4], p)
    nu_dot = dnu_c + np.linalg.solve(mass_matrix(p), rhs)
    delta_dot = (np.clip(controls[:4], -p.fin_limit, p.fin_limit) - deltas) / p.fin_time_constant
    pr = p.propeller
    n_dot = (np.clip(controls[4], -pr.n_max, pr.n_max) - n) / pr.time_constant
    return np.concatenate([euler_kinematics(eta, nu), nu_dot, delta_dot, [n_dot]])
