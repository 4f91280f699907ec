"""One perturbation's level swept: a Monte-Carlo batch per level, its measures as curves."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np

from .cases import RobustnessCase, check_run_options
from .montecarlo import SampledRuns
from .perturbation import Perturbation

__all__ = ["Sweep", "sweep"]

_FIELDS = tuple(f.name for f in fields(Perturbation))


@dataclass
class Sweep:
    """Measures of one case against the levels of one field of :class:`Perturbation`.

    Attributes
    ----------
    case : RobustnessCase
    parameter : str
        The swept field (``"noise"``, ``"saturation"``, ``"period"``, ``"delay"``, ``"gain"``...).
    levels : (L,) array
    batches : list of SampledRuns
        One Monte-Carlo batch per level (same seed: common random numbers).
    summaries : list of dict
        :meth:`SampledRuns.summary` per level.

    Examples
    --------
    >>> from nonholonomic.robustness import book_cases
    >>> s = sweep(book_cases(["A"])["A"].with_(t_final=4.0), "delay", [0, 1], runs=1)
    >>> s.parameter, len(s.batches), s.levels.tolist()
    ('delay', 2, [0.0, 1.0])
    """

    case: RobustnessCase
    parameter: str
    levels: np.ndarray
    batches: list
    summaries: list

    @property
    def completed_fraction(self) -> np.ndarray:
        return self.metric("completed_fraction")

    def metric(self, name: str) -> np.ndarray:
        """A measure's mean over the completed runs at each level (NaN where undefined).

        Parameters
        ----------
        name : str
            A key of :meth:`SampledRuns.summary` (a measure of :data:`METRICS`, ``completed_fraction``...).

        Examples
        --------
        >>> from nonholonomic.robustness import book_cases
        >>> s = sweep(book_cases(["A"])["A"].with_(t_final=4.0), "noise", [0.0, 0.05], runs=2)
        >>> bool(s.metric("total_variation")[1] > s.metric("total_variation")[0])
        True
        """
        return np.array([np.nan if s[name] is None else s[name] for s in self.summaries], dtype=float)

    @property
    def ultimate_bound(self) -> np.ndarray:
        return self.metric("ultimate_bound")

    def as_dict(self) -> dict:
        """JSON-ready: the levels and, per measure, one value per level (None where undefined).

        Examples
        --------
        >>> from nonholonomic.robustness import book_cases
        >>> d = sweep(book_cases(["A"])["A"].with_(t_final=4.0), "noise", [0.0, 0.01], runs=1).as_dict()
        >>> d["parameter"], d["levels"], len(d["ultimate_bound"])
        ('noise', [0.0, 0.01], 2)
        """
        out: dict = {"parameter": self.parameter, "levels": [float(v) for v in self.levels]}
        for name in self.summaries[0]:
            out[name] = [s[name] for s in self.summaries]
        return out


def sweep(
    case: RobustnessCase,
    parameter: str,
    levels: Sequence[float],
    *,
    base: Perturbation | None = None,
    runs: int = 8,
    seed: int = 0,
    keep_runs: bool = True,
    **options,
) -> Sweep:
    """A Monte-Carlo batch of ``case`` for each level of ``parameter`` (other fields from ``base``).

    Parameters
    ----------
    case : RobustnessCase
    parameter : str
        A field of :class:`Perturbation`.
    levels : sequence of float
    base : Perturbation, optional
        The other fields (default: the case's nominal perturbation).
    runs, seed : int
        Runs per level and their seed (the same at every level).
    keep_runs : bool
        Keep each level's :class:`SampledRuns` (False: only their summaries, to save memory).
    options
        Passed to :func:`~nonholonomic.robustness.monte_carlo` (``executor``, ``t_final``...).

    Examples
    --------
    >>> from nonholonomic.robustness import book_cases
    >>> a = book_cases(["A"])["A"].with_(t_final=8.0)
    >>> s = sweep(a, "noise", [0.0, 0.02, 0.08], runs=3)
    >>> bool(np.all(np.diff(s.ultimate_bound) > 0))
    True
    """
    from ..core.errors import ArgumentError
    from ..core.validation import check_array, check_choice, check_instance

    options = check_run_options(options, where="sweep", exclude=("runs", "seed"))
    check_instance(case, "case", where="sweep", types=RobustnessCase)
    if base is not None:
        check_instance(base, "base", where="sweep", types=Perturbation)
    check_choice(parameter, "parameter", where="sweep", choices=_FIELDS)
    if parameter == "current":
        raise ArgumentError(
            "sweep", "parameter", "a scalar field (sweep a current by building Perturbations)", parameter
        )
    levels = check_array(levels, "levels", where="sweep", ndim=1, finite=parameter != "saturation")
    base = case.perturbation() if base is None else base
    batches: list[SampledRuns] = []
    summaries = []
    for level in levels:
        value = int(level) if parameter == "delay" else float(level)
        batch = case.run(base.with_(**{parameter: value}), runs=runs, seed=seed, **options)
        summaries.append(batch.summary())
        batches.append(batch if keep_runs else None)
    return Sweep(case=case, parameter=parameter, levels=levels, batches=batches, summaries=summaries)
