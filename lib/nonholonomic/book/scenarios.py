"""The three simulation scenarios of the seed's Chapter 4, ready to run on any plant.

* **A** (seed §4.3.1): approximate linearization, reference (4.7) with a = 1, omega = pi, poles all at -2,
  plant initial chained state ``x(0) = (1, a omega, 2, 0, 3, 0)`` (the seed labels these values x_d(0),
  but the reference starts at (4.10) = (0, a omega, 0, 0, 1, 0)), horizon 20 s.
* **B** (seed §4.4.3): dynamic extension, same reference and plant initial state, compensator
  ``zeta(0) = (1, 0)``, poles at -2 (k_v = k_p = 4), horizon 20 s.
* **C** (seed §4.5.4): power-form stabilization with c1 = c2 = 2 from ``y(0) = (-5, -2, -7, -5)``,
  ``z1(0) = z2(0) = 1``.  The *seed* variant is the law as printed; the book presents the *corrected*
  variant (see :mod:`nonholonomic.control.controllers.time_varying`), saturated with the levels of §4.5.4
  (:data:`SEED_SATURATION`), over 2,500 s: long enough to park (the position stays within 5 cm of the
  target from about 1,620 s on).  :data:`FASTER_SATURATION` is a set of levels that parks in about
  500 s (see its description).

* **D** (beyond the seed): the homogeneous rho-exponential stabilizer
  (:class:`~nonholonomic.control.controllers.HomogeneousStabilizer`) from scenario C's initial state, over 60
  s
  (integrated with ``atol = 1e-14``, so that the decay is resolved down to rho ~ 1e-8).

A :class:`Scenario` keeps its initial state in chained (A, B) or power (C) coordinates and maps it into
the coordinates of whichever plant is simulated.

Examples
--------
>>> run = scenario_a(t_final=5.0).run("chained")
>>> print(run.status)
completed
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..control.controllers import (
    ApproximateLinearization,
    Controller,
    DynamicExtension,
    HomogeneousStabilizer,
    PowerFormStabilizer,
    Saturation,
    SigmaProcessStabilizer,
)
from ..control.trajectories import FlatReference, sinusoid
from ..core.validation import check_field_names, check_keywords
from ..sim.closed_loop import ClosedLoopResult, simulate_closed_loop

#: The keywords of :func:`simulate_closed_loop` that :meth:`Scenario.run` takes from the scenario.
_SET_BY_RUN = ("controller", "plant", "initial_state", "t_final", "reference", "reference_parameters",
               "initial_compensator")  # fmt: skip

__all__ = [
    "FASTER_SATURATION",
    "SEED_SATURATION",
    "Scenario",
    "scenario_a",
    "scenario_b",
    "scenario_c",
    "scenario_d",
]

#: The saturation levels of seed §4.5.4, in the library's reading (see :class:`Saturation`).
SEED_SATURATION = Saturation()

#: Levels that park scenario C about three times sooner than the seed's (arrival within 5 cm at about
#: 500 s instead of 1,620 s).  While saturated, the averaged law moves z_j at c_j delta_rho delta_j / 4,
#: so the seed's delta_z2 = 0.1 makes depth five times slower than the lateral channel (delta_z1 = 0.5).
#: Here both channels get 0.5, and delta_rho = 0.5 doubles the oscillation that drives them.  The price is
#: in the attitude and surge oscillations, whose amplitudes the bounds set: pitch within about
#: 0.62 rad (35 deg, the chart ends at 90 deg) and surge within about 0.64 m/s after the first 10 s.
#: Larger bounds buy little: the last centimetres follow the unsaturated, algebraic law whatever the
#: bounds (with all three at 1 the arrival is at about 410 s, with pitch oscillations of 55 deg).
FASTER_SATURATION = Saturation(rho=0.5, z1=0.5, z2=0.5, eps=0.001)

_C_SUMMARY_TIMES = (0, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 1500, 2000, 2500)


@dataclass(frozen=True)
class Scenario:
    """A controller, a reference (or the origin), an initial state and a horizon.

    Attributes
    ----------
    key : str
        ``"A"``, ``"B"``, ``"C"`` or ``"D"``.
    title : str
        A one-line description, for reports and figure titles.
    controller : Controller
        The feedback law.
    initial_state : tuple of float
        Chained coordinates (scenarios A, B) or power coordinates (C, D); see ``coordinates``.
    coordinates : {"chained", "power"}
        The coordinates of ``initial_state``.
    t_final : float
        The horizon in seconds.
    reference : FlatReference or None
        The reference tracked (None for point stabilization).
    reference_parameters : dict
        Values of the reference's parameters (``a``, ``omega``).
    initial_compensator : tuple or None
        The dynamic compensator's initial state (scenario B).
    summary_times : tuple of float
        The times reported in ``summary.json``.
    time_grid : {"uniform", "log"}
        The output times :meth:`run` uses when none are given: 50 per second ("uniform"), or 100 per
        second over the first 10 s and 4 per second after that ("log", for long runs shown on a
        logarithmic time axis).
    atol : float or None
        The absolute tolerance :meth:`run` uses when none is given (None: the simulator's default).

    Examples
    --------
    >>> a = scenario_a()
    >>> a.key, a.coordinates, a.t_final, a.reference.name
    ('A', 'chained', 20.0, 'sinusoid (4.7)')
    """

    key: str
    title: str
    controller: Controller
    initial_state: tuple[float, ...]
    coordinates: str
    t_final: float
    reference: FlatReference | None = None
    reference_parameters: dict = field(default_factory=dict)
    initial_compensator: tuple[float, ...] | None = None
    summary_times: tuple[float, ...] = (0, 1, 2, 5, 10, 20)
    time_grid: str = "uniform"
    atol: float | None = None

    def __post_init__(self) -> None:
        from ..core.validation import check_choice, check_final_time

        where = f"scenario_{self.key.lower()}"
        object.__setattr__(self, "t_final", check_final_time(self.t_final, where=where))
        check_choice(self.time_grid, "time_grid", where=where, choices=("uniform", "log"))

    def initial_state_for(self, plant: str) -> np.ndarray:
        """The initial state in the coordinates of ``plant`` ("chained", "original" or "power").

        Parameters
        ----------
        plant : Plant or str
            The plant whose coordinates are wanted.

        Examples
        --------
        Scenario A starts at the chained state ``(1, pi, 2, 0, 3, 0)``; on the power plant
        ``z1 = x1 x2 - x3``:

        >>> a = scenario_a()
        >>> a.initial_state_for("power").round(4)
        array([ 1.    ,  3.1416,  0.    ,  0.    ,  1.1416, -3.    ])
        >>> a.initial_state_for("original").round(4) + 0.0  # the AUV: psi = atan(x2), ...
        array([1.    , 2.    , 3.    , 0.    , 0.    , 1.2626])
        """
        from ..core.errors import ArgumentError
        from ..forms import auv_chained, chained_to_power
        from ..sim.plants import as_plant

        try:
            key = as_plant(plant).key
        except (ValueError, TypeError):
            expected = "one of 'chained', 'original', 'power' or a Plant"
            raise ArgumentError(f"Scenario {self.key}.initial_state_for", "plant", expected, plant) from None
        s = np.asarray(self.initial_state, dtype=float)
        power = chained_to_power((2, 2, 1))
        x = power.from_power(s) if self.coordinates == "power" else s
        if key == "chained":
            return x
        if key == "power":
            return power.to_power(x)
        return auv_chained().from_chained(x)

    def with_(self, **changes) -> Scenario:
        """A copy with some fields changed (for sweeps and widgets).

        Parameters
        ----------
        **changes
            New values of fields (``t_final=5.0``, ``controller=...``); they are validated like the originals.

        Examples
        --------
        >>> a = scenario_a()
        >>> a.with_(t_final=5.0).t_final, a.t_final
        (5.0, 20.0)
        """
        return replace(self, **check_field_names(changes, Scenario, where=f"Scenario {self.key}.with_"))

    def times(self) -> np.ndarray:
        """The output times of :meth:`run` when none are given (see ``time_grid``).

        Examples
        --------
        >>> grid = scenario_c(t_final=100.0).times()
        >>> float(grid[1]), float(grid[-1]), len(grid)
        (0.01, 100.0, 1361)
        """
        if self.time_grid == "log":
            fine = np.linspace(0.0, min(10.0, self.t_final), int(100 * min(10.0, self.t_final)) + 1)
            if self.t_final <= 10.0:
                return fine
            coarse = np.linspace(10.0, self.t_final, int(4 * (self.t_final - 10.0)) + 1)
            return np.unique(np.concatenate([fine, coarse[1:]]))
        return np.linspace(0.0, self.t_final, round(50 * self.t_final) + 1)

    def run(self, plant: str = "chained", **options) -> ClosedLoopResult:
        """Simulate on ``plant``; ``options`` go to :func:`~nonholonomic.sim.closed_loop.simulate_closed_loop`
        (the output times default to :meth:`times`).

        Parameters
        ----------
        plant : Plant or str, default "chained"
            The plant simulated; the initial state is mapped into its coordinates.
        **options
            Keywords of :func:`~nonholonomic.sim.closed_loop.simulate_closed_loop` (``timepts``, ``rtol``,
            ``atol``, ...); ``timepts`` defaults to :meth:`times` and ``atol`` to the scenario's.

        Examples
        --------
        The tracking error of scenario A shrinks from its initial ``|x(0) - x_d(0)| = 3``:

        >>> import numpy as np
        >>> run = scenario_a(t_final=1.0).run("chained", timepts=[0.0, 0.5, 1.0])
        >>> str(run.status), np.linalg.norm(run.chained_error, axis=1).round(3)
        ('completed', array([3.   , 2.93 , 2.624]))
        """
        where = f"Scenario {self.key}.run"
        options = check_keywords(options, simulate_closed_loop, where=where, exclude=_SET_BY_RUN)
        if options.get("timepts") is None:
            options["timepts"] = self.times()
        if self.atol is not None and options.get("atol") is None:
            options["atol"] = self.atol
        return simulate_closed_loop(
            self.controller,
            plant,
            self.initial_state_for(plant),
            self.t_final,
            reference=self.reference,
            reference_parameters=self.reference_parameters or None,
            initial_compensator=self.initial_compensator,
            **options,
        )

    def parameters(self) -> dict:
        """Gains, poles and initial states, for reports.

        Examples
        --------
        >>> info = scenario_a().parameters()
        >>> info["poles"], info["gains"]["k1"], info["reference"]
        ([-2.0, -2.0, -2.0, -2.0, -2.0, -2.0], 2.0, 'sinusoid (4.7)')
        """
        ctrl = self.controller
        out: dict = {
            "controller": repr(ctrl),
            "t_final": self.t_final,
            "initial_state": list(self.initial_state),
        }
        out["initial_state_coordinates"] = self.coordinates
        if hasattr(ctrl, "poles"):
            out["poles"] = [complex(p).real if complex(p).imag == 0 else str(complex(p)) for p in ctrl.poles]
        if isinstance(ctrl, ApproximateLinearization):
            out["gains"] = dict(zip([f"k{i}" for i in range(1, 7)], ctrl.gains.tolist()))
        if isinstance(ctrl, DynamicExtension):
            out["gains"] = {"kp": ctrl.kp.tolist(), "kv": ctrl.kv.tolist()}
        if isinstance(ctrl, PowerFormStabilizer):
            out["gains"] = {"c1": ctrl.c1, "c2": ctrl.c2}
            out["variant"] = ctrl.variant
            sat = ctrl.saturation
            out["saturation"] = (
                None if sat is None else {"rho": sat.rho, "z1": sat.z1, "z2": sat.z2, "eps": sat.eps}
            )
        if isinstance(ctrl, HomogeneousStabilizer):
            out["gains"] = {"k": ctrl.k, "a": ctrl.a, "c1": ctrl.c1, "c2": ctrl.c2, "omega": ctrl.omega}
        if isinstance(ctrl, SigmaProcessStabilizer):
            out["gains"] = {
                "k": ctrl.k,
                "k6": ctrl.k6,
                "g1": float(ctrl.gains[0]),
                "g2": float(ctrl.gains[1]),
            }
        if self.reference is not None:
            out["reference"] = self.reference.name
            out["reference_parameters"] = {
                str(k): v for k, v in {**self.reference.parameters, **self.reference_parameters}.items()
            }
        if self.initial_compensator is not None:
            out["initial_compensator"] = list(self.initial_compensator)
        return out


def _reference(a: float, omega: float) -> FlatReference:
    return sinusoid(a=a, omega=omega)


def _power_start(y0, z0, where: str) -> tuple[float, ...]:
    """``(y1..y4, z1, z2)`` from the checked ``y0`` (4 numbers) and ``z0`` (2 numbers)."""
    from ..core.validation import check_array

    y = check_array(y0, "y0", where=where, shape=(4,), labels=("y1", "y2", "y3", "y4"))
    z = check_array(z0, "z0", where=where, shape=(2,), labels=("z1", "z2"))
    return (*y.tolist(), *z.tolist())


def scenario_a(
    *,
    poles=None,
    a: float = 1.0,
    omega: float = np.pi,
    offset: tuple[float, ...] | None = None,
    t_final: float = 20.0,
) -> Scenario:
    """Scenario A: approximate linearization (seed §4.3.1).

    ``offset`` replaces the seed's plant-minus-reference offset ``x(0) - x_d(0) = (1, 0, 2, 0, 2, 0)``.

    Parameters
    ----------
    poles : sequence of float, optional
        The closed-loop poles of :class:`~nonholonomic.control.controllers.ApproximateLinearization`
        (default: all at -2, the seed's).
    a, omega : float
        Amplitude and angular frequency of the sinusoidal reference (4.7); default 1 and pi.
    offset : sequence of 6 floats, optional
        ``x(0) - x_d(0)`` in chained coordinates.
    t_final : float, default 20.0
        The horizon in seconds.

    Examples
    --------
    >>> a = scenario_a()
    >>> a.initial_state  # x_d(0) = (0, a omega, 0, 0, 1, 0) plus the offset
    (1.0, 3.141592653589793, 2.0, 0.0, 3.0, 0.0)
    >>> scenario_a(offset=(0, 0, 0, 0, 0, 0)).initial_state[2:]
    (0.0, 0.0, 1.0, 0.0)
    """
    from ..core.validation import check_array, check_scalar

    a = check_scalar(a, "a", where="scenario_a")
    omega = check_scalar(omega, "omega", where="scenario_a")
    offset = (1.0, 0.0, 2.0, 0.0, 2.0, 0.0) if offset is None else offset
    offset = check_array(offset, "offset", where="scenario_a", shape=(6,))
    start = np.array([0.0, a * omega, 0.0, 0.0, 1.0, 0.0]) + offset
    return Scenario(
        key="A",
        title="approximate linearization (seed §4.3.1)",
        controller=ApproximateLinearization(poles=poles),
        initial_state=tuple(start.tolist()),
        coordinates="chained",
        t_final=t_final,
        reference=_reference(1.0, np.pi),
        reference_parameters={"a": a, "omega": omega},
    )


def scenario_b(
    *,
    poles=None,
    a: float = 1.0,
    omega: float = np.pi,
    offset: tuple[float, ...] | None = None,
    initial_compensator: tuple[float, float] = (1.0, 0.0),
    t_final: float = 20.0,
) -> Scenario:
    """Scenario B: dynamic extension (seed §4.4.3) with the offset of scenario A.

    Parameters
    ----------
    poles : sequence of float, optional
        The poles of :class:`~nonholonomic.control.controllers.DynamicExtension` (default: all at -2).
    a, omega : float
        Amplitude and angular frequency of the reference (4.7).
    offset : sequence of 6 floats, optional
        ``x(0) - x_d(0)``, as in :func:`scenario_a`.
    initial_compensator : (float, float), default (1.0, 0.0)
        The compensator state ``zeta(0)``.
    t_final : float, default 20.0
        The horizon in seconds.

    Examples
    --------
    >>> b = scenario_b()
    >>> b.key, b.initial_state == scenario_a().initial_state, b.initial_compensator
    ('B', True, (1.0, 0.0))
    """
    base = scenario_a(a=a, omega=omega, offset=offset, t_final=t_final)
    return replace(
        base,
        key="B",
        title="exact linearization by dynamic extension (seed §4.4.3)",
        controller=DynamicExtension(poles=poles),
        initial_compensator=tuple(float(v) for v in initial_compensator),
    )


def scenario_c(
    *,
    variant: str = "corrected",
    c1: float = 2.0,
    c2: float = 2.0,
    saturation: Saturation | None = SEED_SATURATION,
    y0: tuple[float, float, float, float] = (-5.0, -2.0, -7.0, -5.0),
    z0: tuple[float, float] = (1.0, 1.0),
    t_final: float = 2500.0,
) -> Scenario:
    """Scenario C: time-varying point stabilization in power form (seed §4.5.4), over 2,500 s by default.

    Parameters
    ----------
    variant : {"corrected", "seed"}, default "corrected"
        The law's phase: the corrected one or the seed's printed one.
    c1, c2 : float, default 2.0
        The gains of the law (4.39).
    saturation : Saturation or None, default SEED_SATURATION
        The saturation levels (None: the unsaturated law).
    y0 : 4 floats, default (-5, -2, -7, -5)
        The initial y in power coordinates.
    z0 : 2 floats, default (1, 1)
        The initial z1, z2.
    t_final : float, default 2500.0
        The horizon in seconds.

    Examples
    --------
    >>> c = scenario_c()
    >>> c.initial_state, c.coordinates, c.time_grid
    ((-5.0, -2.0, -7.0, -5.0, 1.0, 1.0), 'power', 'log')
    >>> c.initial_state_for("chained")  # x3 = y1 y2 - z1, x5 = y1 y3 - z2
    array([-5., -2.,  9., -7., 34., -5.])
    """
    where = "scenario_c"
    return Scenario(
        key="C",
        title=f"time-varying point stabilization, {variant} law (seed §4.5.4)",
        controller=PowerFormStabilizer(c1=c1, c2=c2, variant=variant, saturation=saturation),
        initial_state=_power_start(y0, z0, where),
        coordinates="power",
        t_final=t_final,
        summary_times=(*(t for t in _C_SUMMARY_TIMES if t < t_final), t_final),
        time_grid="log",
    )


def scenario_d(
    *,
    k: float = 1.0,
    a: float = 1.0,
    c1: float = 2.0,
    c2: float = 2.0,
    omega: float = 1.0,
    y0: tuple[float, float, float, float] = (-5.0, -2.0, -7.0, -5.0),
    z0: tuple[float, float] = (1.0, 1.0),
    t_final: float = 60.0,
) -> Scenario:
    """Scenario D: the homogeneous rho-exponential stabilizer from scenario C's initial state (60 s).

    Parameters
    ----------
    k, a, c1, c2, omega : float
        The parameters of :class:`~nonholonomic.control.controllers.HomogeneousStabilizer`.
    y0 : 4 floats, default (-5, -2, -7, -5)
        The initial y in power coordinates (scenario C's).
    z0 : 2 floats, default (1, 1)
        The initial z1, z2.
    t_final : float, default 60.0
        The horizon in seconds.

    Examples
    --------
    >>> d = scenario_d()
    >>> d.initial_state == scenario_c().initial_state, d.coordinates, d.t_final
    (True, 'power', 60.0)
    """
    where = "scenario_d"
    return Scenario(
        key="D",
        title="homogeneous rho-exponential stabilization (M'Closkey & Murray), from scenario C's start",
        controller=HomogeneousStabilizer(k=k, a=a, c1=c1, c2=c2, omega=omega),
        initial_state=_power_start(y0, z0, where),
        coordinates="power",
        t_final=t_final,
        summary_times=(*(t for t in (0, 1, 2, 5, 10, 20, 30, 40, 50) if t < t_final), t_final),
        atol=1e-14,
    )
