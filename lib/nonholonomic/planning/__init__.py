"""Motion planning: open-loop steering of chained forms and of the systems that convert to them.

* :mod:`~nonholonomic.planning.steering` - :func:`steer` with the methods of :data:`METHODS`
  (Murray-Sastry sinusoids, piecewise-constant and polynomial inputs) and the :class:`Plan` it returns
* :mod:`~nonholonomic.planning.flatness` - :func:`flat_system`, a python-control ``FlatSystem`` for chained
  and power forms (``control.flatsys.point_to_point`` with its bases, costs and constraints), and
  :func:`steer_flat`
* :mod:`~nonholonomic.planning.path_following` - :class:`PathFollower`, path following for the AUV with the
  path parameter as a state, on a :class:`HelixPath` (also a timed reference for the tracking controllers)
* :mod:`~nonholonomic.planning.series` - exact polynomial-times-harmonic functions the planners integrate
"""

from .flatness import flat_system, steer_flat
from .path_following import HelixPath, PathFollower
from .series import Series
from .steering import METHODS, IdentityTransform, Plan, sinusoid_gain, steer, transform_for

__all__ = [
    "METHODS",
    "HelixPath",
    "IdentityTransform",
    "PathFollower",
    "Plan",
    "Series",
    "flat_system",
    "sinusoid_gain",
    "steer",
    "steer_flat",
    "transform_for",
]
