"""The feedback laws of Chapter 4 and beyond, each written symbolically on the AUV's chained form (2, 2, 1).

* :class:`ApproximateLinearization` - LTV tracking with scheduled gains from poles (seed §4.3)
* :class:`DynamicExtension` - exact linearization by a two-state dynamic compensator (seed §4.4)
* :class:`PowerFormStabilizer` - smooth time-varying point stabilization, optionally saturated (seed §4.5)
* :class:`HomogeneousStabilizer` - rho-exponential homogeneous time-periodic stabilization (beyond the seed)
* :class:`SigmaProcessStabilizer` - Astolfi's discontinuous exponential stabilizer (beyond the seed)

A controller provides its law as sympy expressions of the time ``t``, the chained state ``x``, its
compensator state ``xi`` and the reference signals (:data:`nonholonomic.control.trajectories.SIGNAL_NAMES`);
:mod:`nonholonomic.sim.closed_loop` composes it with a plant and compiles the result once.
"""

from .approximate import ApproximateLinearization
from .base import CHAINED_STATES, Controller, ControllerEvent
from .discontinuous import SigmaProcessStabilizer
from .dynamic import DynamicExtension
from .homogeneous import Dilation, HomogeneousNorm, HomogeneousStabilizer
from .saturation import Saturation, smooth_saturation
from .time_varying import PowerFormStabilizer

__all__ = [
    "CHAINED_STATES",
    "ApproximateLinearization",
    "Controller",
    "ControllerEvent",
    "Dilation",
    "DynamicExtension",
    "HomogeneousNorm",
    "HomogeneousStabilizer",
    "PowerFormStabilizer",
    "Saturation",
    "SigmaProcessStabilizer",
    "smooth_saturation",
]
