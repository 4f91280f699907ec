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
* :mod:`~nonholonomic.sim` - the compiled simulation core (generated kernels, DOP853, one result type)
* :mod:`~nonholonomic.viewer`, :mod:`~nonholonomic.pictures`, :mod:`~nonholonomic.exercises` - the vehicle
  viewer, the book's pictures, self-checking exercises
* helpers: :mod:`~nonholonomic.numeric` (compile sympy once), :mod:`~nonholonomic.symbolic`
  (fast trigonometric simplification), :mod:`~nonholonomic.validation` (argument checks),
  :mod:`~nonholonomic.errors`, :mod:`~nonholonomic.errata` (the seed's errors, checked live)
"""

import importlib
from typing import TYPE_CHECKING

__version__ = "0.1.0"

#: Submodules, imported on first use (``import nonholonomic`` loads neither matplotlib nor ipywidgets,
#: nor numba nor sympy, until a submodule that needs them is touched).
_SUBMODULES = (
    "averaging",
    "book",
    "bridge",
    "cli",
    "closed_loop",
    "constraints",
    "controllability",
    "controllers",
    "diagnostics",
    "dynamics",
    "errata",
    "errors",
    "exercises",
    "figures",
    "forms",
    "lie",
    "linearization",
    "model",
    "models",
    "numeric",
    "numerics",
    "pictures",
    "planning",
    "plotting",
    "robustness",
    "sampling",
    "scenarios",
    "sim",
    "simulation",
    "singularity",
    "symbolic",
    "trajectories",
    "validation",
    "viewer",
    "widgets",
)
#: Names re-exported at the top level, and the submodule that defines each.
_NAMES = {
    "DriftlessSystem": "system",
    "Singularity": "system",
    "SingularConfigurationError": "errors",
}

__all__ = sorted([*_SUBMODULES, *_NAMES])


def __getattr__(name: str):
    if name in _SUBMODULES:
        module = importlib.import_module(f".{name}", __name__)
        globals()[name] = module
        return module
    if name in _NAMES:
        value = getattr(importlib.import_module(f".{_NAMES[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'nonholonomic' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})


if TYPE_CHECKING:  # pragma: no cover - for type checkers and IDEs
    from . import closed_loop, controllers, forms, models, scenarios, sim, simulation  # noqa: F401
    from .errors import SingularConfigurationError  # noqa: F401
    from .system import DriftlessSystem, Singularity  # noqa: F401
