"""Regions of attraction of the trackers: a grid of initial offsets, converged or not."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..sim.result import Status
from .cases import RobustnessCase
from .perturbation import Perturbation

__all__ = ["AttractionMap", "attraction_map", "reference_start"]


@dataclass
class AttractionMap:
    """Which initial offsets from the reference's start a tracker recovers from.

    Attributes
    ----------
    axes : (str, str)
        The plant states offset (for the AUV, for example ``("y", "psi")``).
    units : (str, str)
        Their units.
    values : (array, array)
        The offsets along each axis (lengths n0 and n1).
    converged : (n0, n1) bool array
        Completed and ultimate bound at most ``tolerance``.
    ultimate_bound : (n0, n1) array
        ``inf`` where the run stopped (singular, diverged...).
    status : (n0, n1) object array of Status
    message : (n0, n1) object array of str
        What each run did (where it stopped and why).
    tolerance : float
    case : RobustnessCase
        The case that was run.
    perturbation : Perturbation
        The perturbation of every run.

    Examples
    --------
    >>> from nonholonomic.robustness import book_cases
    >>> m = attraction_map(book_cases(["A"])["A"].with_(t_final=4.0), ("y", "psi"), ([0.0], [0.0, 0.2]),
    ...                    tolerance=1.0)
    >>> m.axes, m.units, m.converged.shape
    (('y', 'psi'), ('m', 'rad'), (1, 2))
    """

    axes: tuple[str, str]
    units: tuple[str, str]
    values: tuple[np.ndarray, np.ndarray]
    converged: np.ndarray
    ultimate_bound: np.ndarray
    status: np.ndarray
    message: np.ndarray
    tolerance: float
    case: RobustnessCase
    perturbation: Perturbation

    @property
    def fraction(self) -> float:
        """The fraction of the grid that converged."""
        return float(np.mean(self.converged))


def reference_start(case: RobustnessCase) -> np.ndarray:
    """The reference's state at t = 0 in the case's plant coordinates (the origin for a stabilizer).

    Parameters
    ----------
    case : RobustnessCase
        A case on the original or chained plant.

    Examples
    --------
    >>> from nonholonomic.robustness import book_cases
    >>> np.round(reference_start(book_cases(["A"])["A"].with_(plant="chained")), 4)
    array([0.    , 3.1416, 0.    , 0.    , 1.    , 0.    ])
    """
    from ..control.trajectories import SIGNAL_BLOCKS
    from ..sim.closed_loop_kernels import N_OBSERVATIONS, OBSERVATION_SLICES, compiled_closed_loop
    from ..sim.plants import as_plant

    s = case.scenario
    plant = as_plant(case.plant)
    loop = compiled_closed_loop(s.controller, plant, s.reference)
    p = loop.parameter_vector(s.controller, s.reference, s.reference_parameters or None)
    out = np.empty(N_OBSERVATIONS)
    loop.observe(0.0, np.zeros(loop.n), p, out)
    if plant.key == "original":
        return out[OBSERVATION_SLICES["reference_original_state"]].copy()
    xd = out[OBSERVATION_SLICES["signals"]][SIGNAL_BLOCKS["xd"]]
    if plant.key == "chained":
        return xd.copy()
    from ..core.errors import ArgumentError

    raise ArgumentError("reference_start", "case", "a case on the original or chained plant", case.plant)


def attraction_map(
    case: RobustnessCase,
    axes: tuple[str, str],
    values: tuple[Sequence[float], Sequence[float]],
    *,
    perturbation: Perturbation | None = None,
    tolerance: float = 0.1,
    seed: int = 0,
    **options,
) -> AttractionMap:
    """Run ``case`` from the reference's start plus every offset of the grid; which runs converge.

    All grid points run as one batch (in parallel, or in chunks on ``options["executor"]``).

    Parameters
    ----------
    case : RobustnessCase
    axes : (str, str)
        Names of two plant states (``case.controller``'s plant: ``x, y, z, phi, theta, psi`` for the AUV).
    values : (sequence, sequence)
        Offsets along each axis.
    perturbation : Perturbation, optional
        Default: the case's nominal one.
    tolerance : float
        A run converged if it completed with an ultimate bound at most this.
    seed : int
        Seed of the runs' noise (if the perturbation has any).
    options
        Passed to :func:`~nonholonomic.robustness.monte_carlo`.

    Examples
    --------
    >>> from nonholonomic.robustness import book_cases
    >>> a = book_cases(["A"])["A"].with_(t_final=8.0)
    >>> m = attraction_map(a, ("y", "psi"), ([0.0, 1.0], [0.0, 0.5]))
    >>> m.converged.shape, bool(m.converged[0, 0])
    ((2, 2), True)
    """
    from ..core.errors import ArgumentError
    from ..core.validation import check_instance, check_scalar
    from .cases import RobustnessCase, check_run_options

    where = "attraction_map"
    options = check_run_options(options, where=where, exclude=("seed",))
    check_instance(case, "case", where=where, types=RobustnessCase)
    tolerance = check_scalar(tolerance, "tolerance", where=where, positive=True)
    (i, j), (v0, v1), grid = _offset_grid(case, axes, values, where)
    shape = (v0.size, v1.size)
    inside, outside_message = _inside_the_chart(case, grid)
    bound = np.full(grid.shape[0], np.inf)
    status = np.full(grid.shape[0], Status.SINGULAR, dtype=object)
    message = np.array(outside_message, dtype=object)
    completed = np.zeros(grid.shape[0], dtype=bool)
    if not inside.any():
        raise ArgumentError(where, "values", "offsets that keep some starts inside the chart of the chained "
                            "coordinates", received_text="every start outside it")  # fmt: skip
    runs = case.run(perturbation, initial_state=grid[inside], seed=seed, **options)
    bound[inside] = runs.metrics["ultimate_bound"]
    status[inside], message[inside], completed[inside] = runs.status, runs.message, runs.completed
    return AttractionMap(
        axes=(axes[0], axes[1]),
        units=tuple(_units(case)[k] for k in (i, j)),
        values=(v0, v1),
        converged=((bound <= tolerance) & completed).reshape(shape),
        ultimate_bound=bound.reshape(shape),
        status=status.reshape(shape),
        message=message.reshape(shape),
        tolerance=tolerance,
        case=case,
        perturbation=runs.perturbation,
    )


def _offset_grid(case, axes, values, where: str):
    """The two state indices, the checked offsets, and the starts: the reference's plus each grid offset."""
    from ..core.errors import ArgumentError, ArgumentTypeError
    from ..core.validation import check_array

    if isinstance(axes, str) or not isinstance(axes, (tuple, list)):
        raise ArgumentTypeError(where, "axes", "a pair of plant-state names", axes)
    if isinstance(values, str) or not isinstance(values, (tuple, list)) or len(values) != 2:
        raise ArgumentTypeError(where, "values", "a pair of sequences of offsets (one per axis)", values)
    start = reference_start(case)
    names = _plant_state_names(case)
    if len(axes) != 2 or any(a not in names for a in axes) or axes[0] == axes[1]:
        raise ArgumentError(where, "axes", f"two different names among {names}", axes)
    v0 = check_array(values[0], "values[0]", where=where, ndim=1)
    v1 = check_array(values[1], "values[1]", where=where, ndim=1)
    i, j = names.index(axes[0]), names.index(axes[1])
    grid = np.repeat(start[None, :], v0.size * v1.size, axis=0)
    A, B = np.meshgrid(v0, v1, indexing="ij")
    grid[:, i] += A.ravel()
    grid[:, j] += B.ravel()
    return (i, j), (v0, v1), grid


def _inside_the_chart(case: RobustnessCase, grid: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """Rows of ``grid`` inside the chained coordinates' domain (the original plant's), and a message per row.

    A start outside it (cos(psi) or cos(theta) negative) is never run: the law computed at x = Phi(q)
    would steer a mirrored pose; it is reported as not converged, with the quantity that is negative.
    """
    n = grid.shape[0]
    if case.plant != "original":
        return np.ones(n, dtype=bool), [""] * n
    from ..forms import auv_chained
    from ..sim.closed_loop import DOMAIN_LABELS as labels

    margins = np.atleast_2d(auv_chained().domain_margins(grid))
    inside = np.all(margins >= 0.0, axis=1)
    messages = [
        ""
        if ok
        else "not run: the start is outside the chart of the chained coordinates ("
        + ", ".join(f"{labels[k]} = {m[k]:.3g}" for k in range(3) if m[k] < 0)
        + ")"
        for ok, m in zip(inside, margins)
    ]
    return inside, messages


def _plant_state_names(case: RobustnessCase) -> list[str]:
    from ..sim.plants import as_plant

    return [str(s) for s in as_plant(case.plant).model().states]


def _units(case: RobustnessCase) -> tuple[str, ...]:
    from ..sim.plants import as_plant

    return as_plant(case.plant).model().state_units
