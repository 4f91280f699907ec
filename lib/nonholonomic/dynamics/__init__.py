"""Beyond kinematics: the 6-DOF dynamics of a torpedo-shaped AUV with fins and a propeller.

``M nu' + C(nu) nu + D(nu) nu + g(eta) = tau`` for the vehicle based on the REMUS 100 of Fossen's
*Handbook of Marine Craft Hydrodynamics and Motion Control* (2nd ed. 2021, Sec. 8.4.2) and his Python
Vehicle Simulator, in small modules:

* :mod:`~.parameters` - the data (geometry, coefficients, fins, propeller, current)
* :mod:`~.mass` - rigid-body mass of the spheroid and added mass from Lamb's k-factors
* :mod:`~.coriolis` - Coriolis matrices derived from a mass matrix (Kirchhoff, with sympy)
* :mod:`~.damping` - linear damping, cross-flow drag, the hull's lift and drag
* :mod:`~.restoring` - weight and buoyancy
* :mod:`~.actuators` - fins and propeller (limits, time constants)
* :mod:`~.equations` - the model in matrix form (numpy), :mod:`~.rhs` - the same model compiled (numba)
* :mod:`~.controls` - constant and piecewise-constant commands, the reference's step scenario
* :mod:`~.vehicle` - :func:`torpedo`, :class:`Torpedo` and its ``simulate``
* :mod:`~.inner_loop`, :mod:`~.kinematic_loop`, :mod:`~.kinematic_control` - the book's kinematic
  controllers as outer loops of the torpedo (:func:`simulate_kinematic_control`); :mod:`~.sampled_loop`
  the same outer loop as a digital controller (noise, zero-order hold, delay)

Examples
--------
>>> import nonholonomic as nh
>>> run = nh.dynamics.torpedo().simulate(nh.dynamics.reference_steps(), 20.0, timepts=[0.0, 20.0])
>>> run.status == "completed", bool(run.nu[-1, 1] < 0)        # a starboard turn slips to port
(True, True)
"""

from .actuators import CONTROL_NAMES, fin_forces, propeller_forces, rudder_and_planes
from .controls import ControlSchedule, reference_steps
from .inner_loop import InnerLoopGains
from .kinematic_control import KinematicControlResult, simulate_kinematic_control, torpedo_reference
from .parameters import FIN_NAMES, TorpedoParameters
from .vehicle import STATE_NAMES, Torpedo, TorpedoResult, torpedo

__all__ = [
    "CONTROL_NAMES",
    "FIN_NAMES",
    "STATE_NAMES",
    "ControlSchedule",
    "InnerLoopGains",
    "KinematicControlResult",
    "Torpedo",
    "TorpedoParameters",
    "TorpedoResult",
    "fin_forces",
    "propeller_forces",
    "reference_steps",
    "rudder_and_planes",
    "simulate_kinematic_control",
    "torpedo",
    "torpedo_reference",
]
