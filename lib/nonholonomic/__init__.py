"""nonholonomic: feedback control and nonlinear controllability of nonholonomic systems.

The library behind the executable textbook.  Typical use::

    import nonholonomic as nh
    car = nh.models.kinematic_car(wheelbase=1.0)
    nh.controllability.accessibility(car).growth_vector   # (2, 3, 4)

Modules, in the order of the book's one-way flow (each imports only from those before it):

* :mod:`~nonholonomic.core.system` - :class:`DriftlessSystem`, the driftless model q' = G(q) v
* :mod:`~nonholonomic.core.constraints` - Pfaffian constraints -> kinematic model
* :mod:`~nonholonomic.core.lie` - Lie brackets, Lie derivatives, ad
* :mod:`~nonholonomic.analysis.controllability` - accessibility filtration, LARC, Kalman and Gramian tests
* :mod:`~nonholonomic.models` - unicycle, kinematic car, AUV
* :mod:`~nonholonomic.forms` - chained and power forms (the AUV's transformation and its inverses)
* :mod:`~nonholonomic.control.trajectories` - references from flat outputs (seed §4.2)
* :mod:`~nonholonomic.control.controllers` - approximate linearization, dynamic extension, time-varying
  stabilizer
* :mod:`~nonholonomic.sim.closed_loop` - any controller on the chained, original or power plant; batches
* :mod:`~nonholonomic.book.scenarios`, :mod:`~nonholonomic.book.figures` - the seed's scenarios A-C and
  figures 4.1-4.34
* :mod:`~nonholonomic.sim.simulation` - open-loop simulation with singularity events, bracket motions
* :mod:`~nonholonomic.analysis.diagnostics` - exponential versus algebraic decay fits
* :mod:`~nonholonomic.book.plotting` - the book's figure conventions
* :mod:`~nonholonomic.book.widgets` - :class:`~nonholonomic.book.widgets.Explorer`, sliders that redraw a
  figure
* :mod:`~nonholonomic.sim` - the compiled simulation core (generated kernels, DOP853, one result type)
* :mod:`~nonholonomic.book.viewer`, :mod:`~nonholonomic.book.pictures`, :mod:`~nonholonomic.book.exercises` -
  the vehicle
  viewer, the book's pictures, self-checking exercises
* helpers: :mod:`~nonholonomic.core.numeric` (compile sympy once), :mod:`~nonholonomic.core.symbolic`
  (fast trigonometric simplification), :mod:`~nonholonomic.core.validation` (argument checks),
  :mod:`~nonholonomic.core.errors`, :mod:`~nonholonomic.book.errata` (the seed's errors, checked live)
"""

import importlib
from typing import TYPE_CHECKING

__version__ = "0.1.0"

#: Submodules, imported on first use (``import nonholonomic`` loads neither matplotlib nor ipywidgets,
#: nor numba nor sympy, until a submodule that needs them is touched).
_SUBMODULES = {
    "analysis": "analysis",
    "averaging": "analysis.averaging",
    "book": "book",
    "bridge": "core.bridge",
    "cli": "cli",
    "closed_loop": "sim.closed_loop",
    "constraints": "core.constraints",
    "control": "control",
    "controllability": "analysis.controllability",
    "controllers": "control.controllers",
    "core": "core",
    "diagnostics": "analysis.diagnostics",
    "dynamics": "dynamics",
    "errata": "book.errata",
    "errors": "core.errors",
    "exercises": "book.exercises",
    "figures": "book.figures",
    "forms": "forms",
    "lie": "core.lie",
    "linearization": "analysis.linearization",
    "model": "core.model",
    "models": "models",
    "numeric": "core.numeric",
    "numerics": "core.numerics",
    "pictures": "book.pictures",
    "planning": "planning",
    "plotting": "book.plotting",
    "reproduce": "book.reproduce",
    "robustness": "robustness",
    "sampling": "core.sampling",
    "scenarios": "book.scenarios",
    "sim": "sim",
    "simulation": "sim.simulation",
    "singularity": "core.singularity",
    "symbolic": "core.symbolic",
    "system": "core.system",
    "trajectories": "control.trajectories",
    "validation": "core.validation",
    "viewer": "book.viewer",
    "widgets": "book.widgets",
}
#: Names re-exported at the top level, and the submodule that defines each.
_NAMES = {
    "DriftlessSystem": "core.system",
    "Singularity": "core.system",
    "SingularConfigurationError": "core.errors",
}

__all__ = sorted([*_SUBMODULES, *_NAMES])


def __getattr__(name: str):
    if name in _SUBMODULES:
        module = importlib.import_module(f".{_SUBMODULES[name]}", __name__)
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
    from . import forms, models, sim  # noqa: F401
    from .book import scenarios  # noqa: F401
    from .control import controllers  # noqa: F401
    from .core.errors import SingularConfigurationError  # noqa: F401
    from .core.system import DriftlessSystem, Singularity  # noqa: F401
    from .sim import closed_loop, simulation  # noqa: F401
