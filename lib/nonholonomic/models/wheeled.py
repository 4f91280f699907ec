"""Wheeled robots of seed §2.7: the unicycle and the rear-wheel-drive kinematic car."""

from __future__ import annotations

import sympy as sp

from ..core.constraints import from_constraints
from ..core.system import DriftlessSystem
from ..core.validation import check_scalar

__all__ = ["kinematic_car", "unicycle"]


def unicycle() -> DriftlessSystem:
    """The unicycle: a wheel rolling without slipping (seed eq. (2.16)-(2.17)).

    States ``(x, y, theta)``: contact point and heading.  Inputs ``v`` (forward speed) and
    ``omega`` (turning rate).  Constraint: no sideways slip,
    ``x' sin(theta) - y' cos(theta) = 0``.

    Examples
    --------
    >>> uni = unicycle()
    >>> uni.constraints
    Matrix([[sin(theta), -cos(theta), 0]])
    >>> uni.singularities
    ()
    """
    x, y, theta = sp.symbols("x y theta", real=True)
    C = sp.Matrix([[sp.sin(theta), -sp.cos(theta), 0]])
    basis = [[sp.cos(theta), sp.sin(theta), 0], [0, 0, 1]]
    return from_constraints(
        C,
        (x, y, theta),
        basis=basis,
        inputs=("v", "omega"),
        name="unicycle",
        units={"x": "m", "y": "m", "theta": "rad", "v": "m/s", "omega": "rad/s"},
    )


def kinematic_car(wheelbase: float = 1.0) -> DriftlessSystem:
    """The rear-wheel-drive car-like robot (seed eq. (2.18)-(2.19)).

    States ``(x, y, theta, phi)``: rear-axle midpoint, heading and steering angle.  Inputs
    ``v`` (rear driving speed) and ``omega`` (steering rate).  Two constraints: neither the
    front nor the rear wheel slips sideways.  The model is undefined at ``cos(phi) = 0``
    (front wheel perpendicular to the body).

    Parameters
    ----------
    wheelbase : float
        Distance ``l`` between the axles, in metres; must be positive.

    Examples
    --------
    >>> car = kinematic_car(wheelbase=2.0)
    >>> car.fields[0].T
    Matrix([[cos(theta), sin(theta), tan(phi)/l, 0]])
    >>> dict(car.parameters)
    {l: 2.0}
    >>> car.singularities
    (Singularity('cos(phi) = 0'),)
    """
    wheelbase = check_scalar(
        wheelbase,
        "wheelbase",
        where="kinematic_car",
        positive=True,
        expected="positive (a finite length in metres)",
    )
    x, y, theta, phi = sp.symbols("x y theta phi", real=True)
    l = sp.Symbol("l", positive=True)
    C = sp.Matrix(
        [
            [sp.sin(theta + phi), -sp.cos(theta + phi), -l * sp.cos(phi), 0],
            [sp.sin(theta), -sp.cos(theta), 0, 0],
        ]
    )
    basis = [[sp.cos(theta), sp.sin(theta), sp.tan(phi) / l, 0], [0, 0, 0, 1]]
    return from_constraints(
        C,
        (x, y, theta, phi),
        basis=basis,
        inputs=("v", "omega"),
        parameters={l: wheelbase},
        name="car",
        state_ranges={"phi": (-1.3, 1.3)},
        units={"x": "m", "y": "m", "theta": "rad", "phi": "rad", "v": "m/s", "omega": "rad/s"},
    )
