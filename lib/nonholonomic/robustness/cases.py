"""The book's controllers as robustness cases: a scenario, a plant, a horizon, a sample period, a measure.

A :class:`RobustnessCase` wraps a :class:`~nonholonomic.book.scenarios.Scenario` (controller, reference,
initial state) with what a robustness experiment adds: the plant (the AUV itself by default, where a
current means something), the horizon, the nominal sample period and the error measure.  :func:`book_cases`
returns one case per controller of the book; :data:`BOOK_CASES` maps keys to the factories it calls, so a
new controller joins every robustness table by one entry (a scenario ``D`` of
:mod:`nonholonomic.book.scenarios` is one such entry).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

from .montecarlo import SampledRuns, monte_carlo
from .perturbation import Perturbation

#: The keywords of :func:`monte_carlo` that :meth:`RobustnessCase.run` sets from the case or its arguments.
_SET_BY_RUN = ("controller", "plant", "initial_state", "perturbation", "reference", "reference_parameters",
               "initial_compensator")  # fmt: skip


def check_run_options(options: dict, *, where: str, exclude: tuple[str, ...] = ()) -> dict:
    """``options`` for :meth:`RobustnessCase.run` (keywords of :func:`monte_carlo` a case does not set).

    ``exclude`` names further keywords that the caller (``where``) sets itself.
    """
    from ..core.validation import check_keywords

    return check_keywords(options, monte_carlo, where=where, exclude=(*_SET_BY_RUN, *exclude))

__all__ = ["BOOK_CASES", "RobustnessCase", "book_cases"]


@dataclass(frozen=True)
class RobustnessCase:
    """A scenario prepared for robustness experiments.

    Attributes
    ----------
    scenario : Scenario
    plant : str
        ``"original"`` (default), ``"chained"`` or ``"power"``.
    t_final : float
        Horizon of the experiments (s).
    period : float
        Nominal sample period (s): the ``period`` of the perturbations built by :meth:`perturbation`.
    error : str
        The error measure (see :data:`~nonholonomic.robustness.montecarlo.ERRORS`).
    eps : float
        The level of ``time_to_epsilon``.
    title : str
        The label of figures (default: the scenario's key and the controller's name).

    Examples
    --------
    >>> from nonholonomic.book.scenarios import scenario_a
    >>> case = RobustnessCase(scenario_a(), t_final=10.0, period=0.002)
    >>> case.key, case.tracker, case.label
    ('A', True, 'A: approximate linearization')
    """

    scenario: object
    plant: str = "original"
    t_final: float = 20.0
    period: float = 0.01
    error: str = "original"
    eps: float = 0.05
    title: str = ""

    def __post_init__(self) -> None:
        from ..book.scenarios import Scenario
        from ..core.validation import check_choice, check_final_time, check_instance, check_positive
        from .montecarlo import ERRORS

        where = "RobustnessCase"
        check_instance(self.scenario, "scenario", where=where, types=Scenario)
        check_choice(self.plant, "plant", where=where, choices=("chained", "original", "power"))
        object.__setattr__(self, "t_final", check_final_time(self.t_final, where=where))
        object.__setattr__(self, "period", check_positive(self.period, "period", where=where))
        check_choice(self.error, "error", where=where, choices=ERRORS)
        object.__setattr__(self, "eps", check_positive(self.eps, "eps", where=where))
        check_instance(self.title, "title", where=where, types=str)

    @property
    def key(self) -> str:
        return self.scenario.key

    @property
    def label(self) -> str:
        """``title``, or the scenario's key and the controller's name."""
        return self.title or f"{self.scenario.key}: {self.scenario.controller.name}"

    @property
    def controller(self):
        return self.scenario.controller

    @property
    def tracker(self) -> bool:
        return self.scenario.reference is not None

    def with_(self, **changes) -> RobustnessCase:
        """A copy with some fields changed.

        Parameters
        ----------
        **changes
            New values of fields (``t_final``, ``plant``, ``period``...).

        Examples
        --------
        >>> book_cases(["A"])["A"].with_(t_final=5.0).t_final
        5.0
        """
        from ..core.validation import check_field_names

        return replace(self, **check_field_names(changes, RobustnessCase, where="RobustnessCase.with_"))

    def perturbation(self, **fields) -> Perturbation:
        """A :class:`Perturbation` with this case's sample period unless ``period`` is given.

        Parameters
        ----------
        **fields
            Fields of :class:`Perturbation`.

        Examples
        --------
        >>> book_cases(["C"])["C"].perturbation(noise=0.01).period
        0.1
        """
        from ..core.validation import check_field_names

        fields = check_field_names(fields, Perturbation, where="RobustnessCase.perturbation")
        fields.setdefault("period", self.period)
        return Perturbation(**fields)

    def initial_state(self):
        """The scenario's initial state in this case's plant coordinates.

        Examples
        --------
        >>> book_cases(["A"])["A"].initial_state().shape
        (6,)
        """
        return self.scenario.initial_state_for(self.plant)

    def run(self, perturbation: Perturbation | None = None, *, initial_state=None, **options) -> SampledRuns:
        """:func:`~nonholonomic.robustness.monte_carlo` of this case.

        Parameters
        ----------
        perturbation : Perturbation, optional
            Default: :meth:`perturbation` (the nominal loop at this case's period).
        initial_state : array, optional
            Plant state(s) replacing the scenario's (one row, or one per run).
        **options
            Passed to :func:`~nonholonomic.robustness.monte_carlo` (``runs``, ``seed``, ``executor``,
            ``t_final``, ``error``, ``eps``...).

        Examples
        --------
        >>> runs = book_cases(["A"])["A"].run(runs=2, t_final=3.0)
        >>> len(runs), bool(runs.completed.all())
        (2, True)
        """
        s = self.scenario
        options = check_run_options(options, where="RobustnessCase.run")
        return monte_carlo(
            s.controller,
            self.plant,
            self.initial_state() if initial_state is None else initial_state,
            options.pop("t_final", self.t_final),
            perturbation=self.perturbation() if perturbation is None else perturbation,
            reference=s.reference,
            reference_parameters=s.reference_parameters or None,
            initial_compensator=s.initial_compensator,
            error=options.pop("error", self.error),
            eps=options.pop("eps", self.eps),
            **options,
        )


# A and B: the seed's start, 10 s (their transients end within 4 s), sampled at 500 Hz (the hold's own
# error, about 8 h times the reference's speed, stays below 2 cm)
def _case_a() -> RobustnessCase:
    from ..book.scenarios import scenario_a

    return RobustnessCase(scenario_a(), t_final=10.0, period=0.002)


def _case_b() -> RobustnessCase:
    from ..book.scenarios import scenario_b

    return RobustnessCase(scenario_b(), t_final=10.0, period=0.002)


def _case_c() -> RobustnessCase:
    from ..book.scenarios import FASTER_SATURATION, scenario_c

    # the faster levels park in about 500 s; 10 Hz sampling is ample for a manoeuvre this slow
    return RobustnessCase(scenario_c(saturation=FASTER_SATURATION, t_final=600.0), t_final=600.0, period=0.1,
                          eps=0.5)  # fmt: skip


def _case_d() -> RobustnessCase:
    from ..book.scenarios import scenario_d

    return RobustnessCase(scenario_d(), t_final=60.0, period=0.01)


def _case_sigma() -> RobustnessCase:
    from ..book.scenarios import scenario_c
    from ..control.controllers import SigmaProcessStabilizer

    # Astolfi's law from scenario C's start, over 30 s (x1 decays like exp(-t); later the law's own margin
    # on x1 / rho, which the noise-free run reaches at about 40 s, would end the run)
    s = replace(
        scenario_c(),
        key="sigma",
        title="sigma-process stabilization (Astolfi) from scenario C's start",
        controller=SigmaProcessStabilizer(),
        t_final=30.0,
    )
    return RobustnessCase(s, t_final=30.0, period=0.01, title="sigma: discontinuous sigma-process")


#: Factories of the book's robustness cases, by key: the seed's scenarios A, B, C, the homogeneous
#: stabilizer of scenario D and the discontinuous sigma-process stabilizer from C's start.
BOOK_CASES: dict[str, Callable[[], RobustnessCase]] = {
    "A": _case_a,
    "B": _case_b,
    "C": _case_c,
    "D": _case_d,
    "sigma": _case_sigma,
}


def book_cases(keys=None) -> dict[str, RobustnessCase]:
    """One case per controller of the book (the keys of :data:`BOOK_CASES`, or those given).

    Parameters
    ----------
    keys : sequence of str, optional
        Keys of :data:`BOOK_CASES` (default: all of them).

    Examples
    --------
    >>> cases = book_cases(["A", "C"])
    >>> [(k, c.controller.name, c.plant) for k, c in cases.items()]  # doctest: +ELLIPSIS
    [('A', ..., 'original'), ('C', ..., 'original')]
    """
    from ..core.errors import ArgumentTypeError
    from ..core.validation import check_choice

    if isinstance(keys, str) or not (keys is None or isinstance(keys, (list, tuple, set, frozenset))):
        raise ArgumentTypeError("book_cases", "keys", f"a sequence of keys of {tuple(BOOK_CASES)}", keys)
    keys = list(BOOK_CASES) if keys is None else list(keys)
    for k in keys:
        check_choice(k, "keys", where="book_cases", choices=tuple(BOOK_CASES))
    return {k: BOOK_CASES[k]() for k in keys}
