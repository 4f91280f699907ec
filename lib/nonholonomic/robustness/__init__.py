"""The robustness laboratory: any controller of the book under noise, saturation, current, gain errors,
sampling and delay.

* :class:`Perturbation` - what goes wrong between controller and vehicle (a small reusable object);
* :func:`monte_carlo` - seeded batches of sampled-data runs (compiled, parallel, or on any executor);
* :mod:`~nonholonomic.robustness.metrics` - ultimate bound, time to epsilon, decay rate, ISE, peak and RMS
  input, total variation;
* :func:`sweep` - one measure against a perturbation's level (noise, saturation, period, delay...);
* :func:`attraction_map` - which initial offsets a tracker recovers from;
* :mod:`~nonholonomic.robustness.cases` - the book's controllers as robustness cases;
* :mod:`~nonholonomic.robustness.plots` - bound against noise and saturation, attraction maps
  (matplotlib imported when called).

The simulation is sampled-data (see :mod:`nonholonomic.sim.sampled`): the law sees the measurement at the
sample instants and its input is held in between, which makes noise, hold and delay well defined.
"""

from .attraction import AttractionMap, attraction_map
from .cases import BOOK_CASES, RobustnessCase, book_cases
from .metrics import METRICS
from .montecarlo import ERRORS, SampledRuns, monte_carlo
from .perturbation import NOMINAL, Perturbation
from .sweeps import Sweep, sweep

__all__ = [
    "BOOK_CASES",
    "ERRORS",
    "METRICS",
    "NOMINAL",
    "AttractionMap",
    "Perturbation",
    "RobustnessCase",
    "SampledRuns",
    "Sweep",
    "attraction_map",
    "book_cases",
    "monte_carlo",
    "sweep",
]
