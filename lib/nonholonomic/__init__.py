"""nonholonomic: feedback control and nonlinear controllability of nonholonomic systems.

The library behind the executable textbook.  Typical use::

    import nonholonomic as nh
    car = nh.models.kinematic_car(wheelbase=1.0)
    nh.controllability.accessibility(car).growth_vector   # (2, 3, 4)

Modules, in the order of the book's one-way flow (each imports only from those before it):

* :mod:`~nonholonomic.system` - :class:`DriftlessSystem`, the driftless model q' = G(q) v
* :mod:`~nonholonomic.constraints` - Pfaffian constraints -> kinematic model
* :mod:`~nonholonomic.lie` - Lie brackets, Lie derivatives, ad
* :mod:`~nonholonomic.controllability` - accessibility filtration, LARC, Kalman and Gramian tests
* :mod:`~nonholonomic.models` - unicycle, kinematic car, AUV
* :mod:`~nonholonomic.forms` - chained and power forms (the AUV's transformation and its inverses)
* :mod:`~nonholonomic.trajectories` - references from flat outputs (seed §4.2)
* :mod:`~nonholonomic.controllers` - approximate linearization, dynamic extension, time-varying stabilizer
* :mod:`~nonholonomic.closed_loop` - any controller on the chained, original or power plant; batches
* :mod:`~nonholonomic.scenarios`, :mod:`~nonholonomic.figures` - the seed's scenarios A-C and figures 4.1-4.34
* :mod:`~nonholonomic.simulation` - open-loop simulation with singularity events, bracket motions
* :mod:`~nonholonomic.diagnostics` - exponential versus algebraic decay fits
* :mod:`~nonholonomic.plotting` - the book's figure conventions
* :mod:`~nonholonomic.widgets` - :class:`~nonholonomic.widgets.Explorer`, sliders that redraw a figure
* helpers: :mod:`~nonholonomic.numeric` (compile sympy once), :mod:`~nonholonomic.symbolic`
  (fast trigonometric simplification), :mod:`~nonholonomic.config` (test mode),
  :mod:`~nonholonomic.errors`, :mod:`~nonholonomic.errata` (the seed's errors, checked live)
"""

from . import (
    book,
    closed_loop,
    config,
    constraints,
    controllability,
    controllers,
    diagnostics,
    errata,
    figures,
    forms,
    lie,
    linearization,
    models,
    numeric,
    plotting,
    scenarios,
    simulation,
    symbolic,
    trajectories,
    widgets,
)
from .errors import SingularConfigurationError
from .system import DriftlessSystem, Singularity

__version__ = "0.1.0"

__all__ = [
    "book",
    "DriftlessSystem",
    "SingularConfigurationError",
    "Singularity",
    "closed_loop",
    "config",
    "constraints",
    "controllability",
    "controllers",
    "diagnostics",
    "errata",
    "figures",
    "forms",
    "lie",
    "linearization",
    "models",
    "numeric",
    "plotting",
    "scenarios",
    "simulation",
    "symbolic",
    "trajectories",
    "widgets",
]
