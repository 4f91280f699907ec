"""The simulation core: generated scalar code, a compiled DOP853 with events, one result type.

Data flows one way: symbolic model -> generated code (:mod:`~nonholonomic.sim.codegen`) -> numba kernels
cached on disk (:mod:`~nonholonomic.sim.cache`) -> the compiled stepper (:mod:`~nonholonomic.sim.dop853`)
-> :class:`Result` / :class:`BatchResult`.  Plants are objects (:mod:`~nonholonomic.sim.plants`).  numba
is imported only when a compiled run starts, so ``import nonholonomic`` stays light.
"""

from .plants import CHAINED, ORIGINAL, PLANTS, POWER, Plant, as_plant
from .result import BatchResult, ClosedLoopResult, Result, Status

__all__ = [
    "CHAINED",
    "ORIGINAL",
    "PLANTS",
    "POWER",
    "BatchResult",
    "ClosedLoopResult",
    "Plant",
    "Result",
    "Status",
    "as_plant",
]
