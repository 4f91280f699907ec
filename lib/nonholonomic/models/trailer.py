"""The kinematic car pulling one trailer, built from its three rolling constraints.

The car is the rear-wheel-drive car of seed eq. (2.18)-(2.19) (:func:`~nonholonomic.models.kinematic_car`);
a trailer with one axle is hitched at the midpoint of the car's rear axle, at distance ``d`` in front of the
trailer's axle.  States ``(x, y, theta, phi, theta1)``: the car's rear-axle midpoint, its heading, its
steering angle and the trailer's heading.  Inputs ``v`` (the car's rear driving speed) and ``omega`` (the
steering rate).  None of the three axles slips sideways:

* car rear axle:   ``x' sin(theta) - y' cos(theta) = 0``,
* car front axle:  ``x' sin(theta + phi) - y' cos(theta + phi) - l cos(phi) theta' = 0``,
* trailer axle at ``(x - d cos theta1, y - d sin theta1)``:
  ``x' sin(theta1) - y' cos(theta1) + d theta1' = 0``,

which leave the two fields

    g1 = (cos theta, sin theta, tan(phi)/l, 0, sin(theta - theta1)/d),   g2 = d/dphi.

The system has growth vector (2, 3, 4, 5) (it is a Goursat structure): it is converted to the chained form
with one chain of length 4 by :func:`nonholonomic.forms.chained_transform`.  The trailer's axle midpoint
``(x - d cos theta1, y - d sin theta1)`` is a flat output (the classic choice for ``h1, h2``, see
:func:`trailer_position`); the automatic search of ``chained_transform`` finds another valid pair.
"""

from __future__ import annotations

import sympy as sp

from ..core.constraints import from_constraints
from ..core.system import DriftlessSystem
from ..core.validation import check_scalar

__all__ = ["car_with_trailer", "trailer_position"]


def car_with_trailer(wheelbase: float = 1.0, hitch: float = 1.0) -> DriftlessSystem:
    """The kinematic car pulling one trailer hitched at its rear axle.

    Parameters
    ----------
    wheelbase : float
        Distance ``l`` between the car's axles, in metres (positive).
    hitch : float
        Distance ``d`` from the hitch (the car's rear-axle midpoint) to the trailer's axle, in metres
        (positive).

    Returns
    -------
    DriftlessSystem
        States ``(x, y, theta, phi, theta1)``, inputs ``(v, omega)``, parameters ``l`` and ``d``; the three
        Pfaffian constraints are kept (``C G = 0`` is verified).  Undefined where ``cos(phi) = 0``.

    Examples
    --------
    >>> truck = car_with_trailer(wheelbase=2.0, hitch=1.5)
    >>> truck.fields[0].T
    Matrix([[cos(theta), sin(theta), tan(phi)/l, 0, sin(theta - theta1)/d]])
    >>> dict(truck.parameters)
    {l: 2.0, d: 1.5}
    >>> truck.constraints.shape
    (3, 5)
    >>> import nonholonomic as nh
    >>> nh.controllability.accessibility(truck).growth_vector
    (2, 3, 4, 5)
    """
    wheelbase = check_scalar(
        wheelbase,
        "wheelbase",
        where="car_with_trailer",
        positive=True,
        expected="positive (a length in metres)",
    )
    hitch = check_scalar(
        hitch, "hitch", where="car_with_trailer", positive=True, expected="positive (a length in metres)"
    )
    x, y, theta, phi, theta1 = sp.symbols("x y theta phi theta1", real=True)
    l = sp.Symbol("l", positive=True)
    d = sp.Symbol("d", positive=True)
    C = sp.Matrix(
        [
            [sp.sin(theta + phi), -sp.cos(theta + phi), -l * sp.cos(phi), 0, 0],
            [sp.sin(theta), -sp.cos(theta), 0, 0, 0],
            [sp.sin(theta1), -sp.cos(theta1), 0, 0, d],
        ]
    )
    basis = [
        [sp.cos(theta), sp.sin(theta), sp.tan(phi) / l, 0, sp.sin(theta - theta1) / d],
        [0, 0, 0, 1, 0],
    ]
    return from_constraints(
        C,
        (x, y, theta, phi, theta1),
        basis=basis,
        inputs=("v", "omega"),
        parameters={l: wheelbase, d: hitch},
        name="car with trailer",
        state_ranges={"phi": (-1.3, 1.3)},
        units={
            "x": "m",
            "y": "m",
            "theta": "rad",
            "phi": "rad",
            "theta1": "rad",
            "v": "m/s",
            "omega": "rad/s",
        },
    )


def trailer_position(system: DriftlessSystem) -> tuple[sp.Expr, sp.Expr]:
    """The trailer's axle midpoint ``(x - d cos theta1, y - d sin theta1)``: a flat output of the system.

    Passed as ``h1, h2`` to :func:`nonholonomic.forms.chained_transform` it gives the classic chained form
    of the car with one trailer (the trailer's position, the tangent of its heading, ...).

    Parameters
    ----------
    system : DriftlessSystem
        A car with one trailer as built by :func:`car_with_trailer`: states named ``x``, ``y`` and
        ``theta1``, and a parameter named ``d`` (the hitch length).

    Returns
    -------
    (sympy.Expr, sympy.Expr)
        The axle midpoint's coordinates in the system's own symbols.

    Examples
    --------
    >>> trailer_position(car_with_trailer())
    (-d*cos(theta1) + x, -d*sin(theta1) + y)
    """
    names = {s.name: s for s in system.states}
    parameters = {p.name: p for p in system.parameters}
    x, y, theta1 = names["x"], names["y"], names["theta1"]
    d = parameters["d"]
    return x - d * sp.cos(theta1), y - d * sp.sin(theta1)
