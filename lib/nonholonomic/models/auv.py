"""Kinematics of the autonomous underwater vehicle (seed §3.1).

The body frame is related to the inertial frame by the zyx Euler angles (roll phi, pitch
theta, yaw psi): ``R = Rz(psi) Ry(theta) Rx(phi)`` (seed eq. (3.1)-(3.2)).  The vehicle moves
only along its body x axis with speed v and turns with body rates omega:

* ``p' = R (v, 0, 0)^T``  gives J1 (seed eq. (3.3));
* ``R' = R S(omega)``      gives the Euler-angle rates ``eta' = J2(eta) omega`` (seed eq. (3.4)).

Both are derived here symbolically, not typed in.  The two Pfaffian constraints say that the
velocity has no component along the body y and z axes, ``s^T p' = a^T p' = 0`` with
``R = [n s a]`` (seed eq. (3.8)-(3.10)).
"""

from __future__ import annotations

from functools import cache

import sympy as sp

from ..core.constraints import from_constraints
from ..core.errors import ArgumentError, ArgumentTypeError
from ..core.symbolic import trig_reduce
from ..core.system import DriftlessSystem
from ..core.validation import check_expression, check_matrix

__all__ = ["auv", "euler_rate_matrix", "rotation_matrix", "skew", "vee"]

_STATES = sp.symbols("x y z phi theta psi", real=True)


def skew(w) -> sp.Matrix:
    """The skew-symmetric matrix S(w) with ``S(w) u = w x u`` (seed §3.1.2).

    Parameters
    ----------
    w : sequence of 3 expressions
        The vector ``(a, b, c)``; numbers or sympy expressions.

    Returns
    -------
    sympy.Matrix
        The 3 x 3 matrix ``[[0, -c, b], [c, 0, -a], [-b, a, 0]]``.

    Examples
    --------
    >>> import sympy as sp
    >>> skew(sp.symbols("a b c"))
    Matrix([
    [ 0, -c,  b],
    [ c,  0, -a],
    [-b,  a,  0]])
    """
    if (
        isinstance(w, (str, bytes))
        or not hasattr(w, "__len__")
        or (isinstance(w, sp.Basic) and not isinstance(w, sp.MatrixBase))
    ):
        raise ArgumentTypeError("skew", "w", "a vector of 3 entries", w)
    if len(w) != 3:
        raise ArgumentError("skew", "w", "a vector of 3 entries", w)
    a, b, c = (check_expression(e, f"w[{i}]", where="skew") for i, e in enumerate(w))
    return sp.Matrix([[0, -c, b], [c, 0, -a], [-b, a, 0]])


def vee(S: sp.Matrix) -> sp.Matrix:
    """Inverse of :func:`skew`: the vector w of a skew-symmetric matrix S(w).

    Parameters
    ----------
    S : sympy.Matrix
        A 3 x 3 matrix; only its entries below the diagonal pattern ``S[2, 1], S[0, 2], S[1, 0]`` are read
        (skew-symmetry is not checked).

    Returns
    -------
    sympy.Matrix
        The 3 x 1 column ``w``.

    Examples
    --------
    >>> import sympy as sp
    >>> w = sp.Matrix(sp.symbols("a b c"))
    >>> vee(skew(w)) == w
    True
    >>> vee(sp.Matrix([[0, -3, 2], [3, 0, -1], [-2, 1, 0]])).T
    Matrix([[1, 2, 3]])
    """
    S = check_matrix(S, "S", where="vee", shape=(3, 3))
    return sp.Matrix([S[2, 1], S[0, 2], S[1, 0]])


def rotation_matrix(phi=None, theta=None, psi=None) -> sp.Matrix:
    """``R = Rz(psi) Ry(theta) Rx(phi)``, body-to-inertial (seed eq. (3.1)-(3.2)).

    Called without arguments it uses the model's symbols.

    Parameters
    ----------
    phi, theta, psi : sympy expression or number, optional
        Roll, pitch and yaw; each one left out is the model's own symbol (``phi``, ``theta``, ``psi``).

    Returns
    -------
    sympy.Matrix
        The 3 x 3 rotation matrix from the body frame to the inertial frame.

    Examples
    --------
    >>> import sympy as sp
    >>> R = rotation_matrix()
    >>> sp.simplify(R * R.T) == sp.eye(3), sp.simplify(R.det())
    (True, 1)
    >>> R[2, 0]
    -sin(theta)
    """
    phi = _STATES[3] if phi is None else check_expression(phi, "phi", where="rotation_matrix")
    theta = _STATES[4] if theta is None else check_expression(theta, "theta", where="rotation_matrix")
    psi = _STATES[5] if psi is None else check_expression(psi, "psi", where="rotation_matrix")
    c, s = sp.cos, sp.sin
    Rx = sp.Matrix([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
    Ry = sp.Matrix([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
    Rz = sp.Matrix([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
    return Rz * Ry * Rx


def euler_rate_matrix() -> sp.Matrix:
    """J2(eta) with ``eta' = J2 omega``, derived from ``R' = R S(omega)`` (seed eq. (3.5)).

    ``R^T R'`` is skew-symmetric and linear in the Euler rates: ``vee(R^T R') = W(eta) eta'``.
    J2 is W's inverse; it exists where ``cos(theta) != 0``.

    Examples
    --------
    >>> euler_rate_matrix()
    Matrix([
    [1, sin(phi)*tan(theta), cos(phi)*tan(theta)],
    [0,            cos(phi),           -sin(phi)],
    [0, sin(phi)/cos(theta), cos(phi)/cos(theta)]])
    """
    angles = _STATES[3:]
    R = rotation_matrix()
    # column i of W is vee(R^T dR/d eta_i): omega = vee(R^T R') = W(eta) eta'
    W = sp.Matrix.hstack(*(vee((R.T * R.diff(a)).applyfunc(trig_reduce)) for a in angles))
    return (W.adjugate() / trig_reduce(W.det())).applyfunc(sp.trigsimp)


@cache
def auv() -> DriftlessSystem:
    """The kinematic AUV: q = (x, y, z, phi, theta, psi), inputs (v, wx, wy, wz).

    Fields (seed eq. (3.12)): g1 = (J1, 0) from the first column of R, g2..g4 = (0, J2).
    Built from the constraints ``s^T p' = a^T p' = 0`` and checked against them.  Undefined
    at ``cos(theta) = 0`` (gimbal lock, theta = +-pi/2).  The derivation runs once; later calls
    return the same (immutable in use) object.

    Examples
    --------
    >>> vehicle = auv()
    >>> vehicle.n, vehicle.m, vehicle.inputs
    (6, 4, ('v', 'wx', 'wy', 'wz'))
    >>> vehicle.singularities
    (Singularity('cos(theta) = 0'),)
    """
    R = rotation_matrix()
    J1 = R[:, 0]  # p' = R (v, 0, 0)^T
    J2 = euler_rate_matrix()
    zeros = sp.zeros(3, 1)
    fields = [sp.Matrix.vstack(J1, zeros)]
    fields += [sp.Matrix.vstack(zeros, J2[:, j]) for j in range(3)]
    s, a = R[:, 1], R[:, 2]
    C = sp.Matrix([[*s, 0, 0, 0], [*a, 0, 0, 0]])
    return from_constraints(
        C,
        _STATES,
        basis=fields,
        inputs=("v", "wx", "wy", "wz"),
        name="auv",
        state_ranges={"theta": (-1.4, 1.4), "x": (-3.0, 3.0), "y": (-3.0, 3.0), "z": (-3.0, 3.0)},
        units={
            **dict.fromkeys(("x", "y", "z"), "m"),
            **dict.fromkeys(("phi", "theta", "psi"), "rad"),
            "v": "m/s",
            **dict.fromkeys(("wx", "wy", "wz"), "rad/s"),
        },
    )
