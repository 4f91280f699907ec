"""Closed loops of Chapter 4: any controller on the chained, original or power-form plant.

A controller's law (sympy, on the chained state) is composed with the plant symbolically and compiled
**once** per (controller structure, plant) into one broadcasting numpy function of

    (t, plant state, compensator state, 22 reference signals, gains).

Gains and reference parameters are arguments, so a widget that moves a pole or the amplitude never
recompiles.  The plants:

* ``"chained"``: the chained form (3.24), ``x' = F(x) u``;
* ``"original"``: the AUV (3.11) driven through the verified input map, ``q' = G(q) beta(q)^{-1} u`` with
  ``u`` computed at ``x = Phi(q)`` (seed eq. (3.23), (3.25));
* ``"power"``: the power form (4.38), ``y' = u, z1' = y1 u2, z2' = y1 u3``.

:func:`simulate_closed_loop` integrates one run (scipy DOP853 by default) with terminal events at the
singularities of the plant (``cos theta``, ``cos psi``, ``1 + trace R`` for the original plant) and of the
law (``u_d1 = 0``, ``zeta1 = 0``); the result carries states, inputs, the reference and the errors in both
coordinate systems.  :func:`simulate_batch` integrates many initial conditions at once (one vectorized
system), freezing any run that reaches a singularity.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from ..control.controllers.base import CHAINED_STATES, SIGNALS, Controller
from ..control.trajectories import SIGNAL_NAMES, TIME, FlatReference, signal_block
from ..core.errors import SingularConfigurationError
from ..core.numeric import CompiledMatrix, compile_matrix
from ..core.singularity import DEFAULT_EVENT_MARGIN, Condition, start_sides
from ..core.singularity import START_HINT as _START_HINT
from .closed_loop_run import wrap_angles
from .plants import Plant, as_plant
from .result import BatchResult, ClosedLoopResult, Status, solution_arrays

__all__ = [
    "DEFAULT_EVENT_MARGIN",
    "PLANTS",
    "SOLVERS",
    "BatchResult",
    "ClosedLoop",
    "ClosedLoopResult",
    "Status",
    "closed_loop",
    "simulate_batch",
    "simulate_closed_loop",
    "wrap_angles",
]

#: ``"auto"``: compiled whenever possible (symbolic reference, DOP853); ``"compiled"``: the generated,
#: numba-compiled closed loop on the compiled DOP853 (:mod:`nonholonomic.sim`); ``"scipy"``: the reference
#: path, lambdified numpy functions on :func:`scipy.integrate.solve_ivp`.
SOLVERS = ("auto", "compiled", "scipy")

PLANTS = ("chained", "original", "power")

_SIGNAL_SYMBOLS = tuple(SIGNALS[name] for name in SIGNAL_NAMES)


@dataclass(frozen=True)
class _Event:
    expression: sp.Expr
    description: str


def _controller_key(controller: Controller) -> tuple:
    return controller.structure_key


class ClosedLoop:
    """A controller composed with a plant and compiled to numpy (the reference path, ``solver="scipy"``).

    Build it with :func:`closed_loop` (cached).  ``state_names`` lists the plant states followed by the
    compensator states.  The default path generates and compiles the same composition with the reference
    included (:mod:`nonholonomic.sim.closed_loop_kernels`).

    Parameters
    ----------
    controller : Controller
        The law (its structure and gain symbols; gain values are arguments).
    plant : Plant or {"chained", "original", "power"}
        The plant.

    Examples
    --------
    >>> from nonholonomic.control.controllers import ApproximateLinearization
    >>> loop = ClosedLoop(ApproximateLinearization(), "power")
    >>> loop.state_names, loop.n, loop.gain_symbols
    (('y1', 'y2', 'y3', 'y4', 'z1', 'z2'), 6, (k1, k2, k3, k4, k5, k6))
    """

    def __init__(self, controller: Controller, plant: Plant | str) -> None:
        plant = as_plant(plant)
        self.plant = plant.key
        self.controller_name = controller.name
        model = plant.model()
        state = model.states
        self.state_units = model.state_units
        events = [_Event(e.expression, e.description) for e in model.events]
        self.plant_states = tuple(str(s) for s in state)
        xi = controller.compensator_symbols
        self.compensator_states = tuple(str(s) for s in xi)
        self.state_names = (*self.plant_states, *self.compensator_states)
        u_law, xi_dot = controller.law()
        substitution = dict(zip(CHAINED_STATES, model.chained_state))
        u = u_law.xreplace(substitution)
        xi_dot = xi_dot.xreplace(substitution)
        for e in controller.events():
            events.append(_Event(e.expression.xreplace(substitution), e.description))
        velocity = model.velocity.xreplace(dict(zip(model.inputs, u)))
        rhs = sp.Matrix.vstack(velocity, xi_dot) if xi else velocity
        self.gain_symbols = tuple(controller.gain_values())
        arguments = (TIME, *state, *xi, *_SIGNAL_SYMBOLS, *self.gain_symbols)
        self._rhs: CompiledMatrix = compile_matrix(rhs, arguments)
        self._inputs: CompiledMatrix = compile_matrix(u, arguments)
        self._chained: CompiledMatrix = compile_matrix(model.chained_state, arguments)
        self.events = tuple(events)
        self._events: CompiledMatrix | None = (
            compile_matrix(sp.Matrix([e.expression for e in events]), arguments) if events else None
        )
        self.n_plant = len(state)
        self.n_compensator = len(xi)

    @property
    def n(self) -> int:
        """Number of closed-loop states (plant + compensator)."""
        return self.n_plant + self.n_compensator

    def arguments(self, t, states, signals, gains) -> np.ndarray:
        """Stack (t, states, signals, gains) along the last axis, broadcasting the batch.

        Parameters
        ----------
        t : float or array
            Time(s).
        states : (n,) or (..., n) array
            Closed-loop state(s): plant, then compensator.
        signals : (22,) or (..., 22) array
            The reference signals at ``t`` (:meth:`FlatReference.signals`; zeros for the origin).
        gains : (n_gains,) array
            The controller's gains in the order of ``gain_symbols``.

        Examples
        --------
        >>> import numpy as np
        >>> from nonholonomic.control.controllers import ApproximateLinearization
        >>> from nonholonomic.control.trajectories import sinusoid
        >>> controller = ApproximateLinearization()
        >>> loop = closed_loop(controller, "chained")
        >>> gains = loop.gains(controller)
        >>> x = np.array([1.0, np.pi, 2.0, 0.0, 3.0, 0.0])  # scenario A's start
        >>> args = loop.arguments(0.0, x, sinusoid().signals(0.0), gains)
        >>> args.shape  # t, 6 states, 22 signals, 6 gains
        (35,)
        >>> loop.arguments(np.zeros(2), np.stack([x, x]), sinusoid().signals(0.0), gains).shape
        (2, 35)
        """
        states = np.asarray(states, dtype=float)
        if states.ndim == 1 and np.ndim(t) == 0:  # one state: the integrator's hot path
            return np.concatenate(([t], states, signals, gains))
        batch = states.shape[:-1]
        t = np.broadcast_to(np.asarray(t, dtype=float)[..., None], (*batch, 1))
        signals = np.broadcast_to(signals, (*batch, len(_SIGNAL_SYMBOLS)))
        gains = np.broadcast_to(gains, (*batch, len(self.gain_symbols)))
        return np.concatenate([t, states, signals, gains], axis=-1)

    def gains(self, controller: Controller) -> np.ndarray:
        """``controller``'s gain values in the order of :attr:`gain_symbols` (the arguments' last block).

        Parameters
        ----------
        controller : Controller
            A controller of the loop's structure.

        Examples
        --------
        >>> from nonholonomic.control.controllers import ApproximateLinearization
        >>> loop = closed_loop(ApproximateLinearization(), "chained")
        >>> loop.gain_symbols, loop.gains(ApproximateLinearization(poles=[-1.0] * 6))
        ((k1, k2, k3, k4, k5, k6), array([1., 2., 1., 2., 1., 1.]))
        """
        values = controller.gain_values()
        return np.array([values[s] for s in self.gain_symbols], dtype=float)

    def derivative(self, args: np.ndarray) -> np.ndarray:
        """The closed-loop derivative (plant, then compensator) at the given arguments.

        Parameters
        ----------
        args : (..., 1 + n + 22 + n_gains) array
            Arguments stacked by :meth:`arguments`.

        Examples
        --------
        The power-form stabilizer on the power plant, one away from the origin along ``y1``:

        >>> import numpy as np
        >>> from nonholonomic.control.controllers import PowerFormStabilizer
        >>> stabilizer = PowerFormStabilizer()
        >>> power = closed_loop(stabilizer, "power")
        >>> y = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        >>> power.derivative(power.arguments(1.0, y, np.zeros(22), power.gains(stabilizer))) + 0.0
        array([-1.,  0.,  0.,  0.,  0.,  0.])
        """
        return self._rhs(args)[..., 0]

    def inputs(self, args: np.ndarray) -> np.ndarray:
        """The chained inputs u at the given arguments.

        Parameters
        ----------
        args : (..., 1 + n + 22 + n_gains) array
            Arguments stacked by :meth:`arguments`.

        Examples
        --------
        The approximate linearization at scenario A's start on the sinusoid reference:

        >>> import numpy as np
        >>> from nonholonomic.control.controllers import ApproximateLinearization
        >>> from nonholonomic.control.trajectories import sinusoid
        >>> law = ApproximateLinearization()
        >>> tracking, x0 = closed_loop(law, "chained"), np.array([1.0, np.pi, 2.0, 0.0, 3.0, 0.0])
        >>> tracking.inputs(tracking.arguments(0.0, x0, sinusoid().signals(0.0), tracking.gains(law)))
        array([-1., -8., -8.,  0.])

        (``u1 = u_d1 - k1 (x1 - x_d1) = 1 - 2``.)
        """
        return self._inputs(args)[..., 0]

    def chained(self, args: np.ndarray) -> np.ndarray:
        """The chained state x at the given arguments.

        Parameters
        ----------
        args : (..., 1 + n + 22 + n_gains) array
            Arguments stacked by :meth:`arguments`.

        Examples
        --------
        On the original plant, ``x = Phi(q)``; the dynamic extension's compensator state follows ``q``:

        >>> import numpy as np
        >>> from nonholonomic.control.controllers import DynamicExtension
        >>> extension = DynamicExtension()
        >>> auv = closed_loop(extension, "original")
        >>> q_zeta = [1.0, 2.0, 3.0, 0.0, 0.0, 0.5, 1.0, 0.0]  # x, y, z, phi, theta, psi, zeta1, zeta2
        >>> auv.chained(auv.arguments(0.0, q_zeta, np.zeros(22), auv.gains(extension))).round(4) + 0.0
        array([1.    , 0.5463, 2.    , 0.    , 3.    , 0.    ])
        """
        return self._chained(args)[..., 0]

    def event_values(self, args: np.ndarray) -> np.ndarray | None:
        """The singular quantities of the plant and of the law at the arguments (None if there are none).

        Parameters
        ----------
        args : (..., 1 + n + 22 + n_gains) array
            Arguments stacked by :meth:`arguments`.

        Examples
        --------
        The approximate linearization divides by the reference's ``u_d1``, here 1 at t = 0:

        >>> import numpy as np
        >>> from nonholonomic.control.controllers import ApproximateLinearization
        >>> from nonholonomic.control.trajectories import sinusoid
        >>> law = ApproximateLinearization()
        >>> loop = closed_loop(law, "chained")
        >>> args = loop.arguments(0.0, np.zeros(6), sinusoid().signals(0.0), loop.gains(law))
        >>> [event.description for event in loop.events], loop.event_values(args)
        (['u_d1 = 0 (the scheduled gains k3/u_d1, k5/u_d1 blow up)'], array([1.]))
        """
        return None if self._events is None else self._events(args)[..., 0]


_COMPILED: dict[tuple, ClosedLoop] = {}


def closed_loop(controller: Controller, plant: Plant | str) -> ClosedLoop:
    """The numpy-compiled closed loop of ``controller`` on ``plant`` (the scipy reference path), cached.

    Controllers that differ only in their gains share one compiled closed loop.

    Parameters
    ----------
    controller : Controller
        The law; only its structure counts (not its gains).
    plant : Plant or {"chained", "original", "power"}
        The plant.

    Returns
    -------
    ClosedLoop

    Examples
    --------
    >>> from nonholonomic.control.controllers import ApproximateLinearization, DynamicExtension
    >>> loop = closed_loop(ApproximateLinearization(), "chained")
    >>> closed_loop(ApproximateLinearization(poles=[-1.0] * 6), "chained") is loop
    True
    >>> closed_loop(DynamicExtension(), "original").state_names  # plant states, then the compensator's
    ('x', 'y', 'z', 'phi', 'theta', 'psi', 'zeta1', 'zeta2')
    """
    plant = as_plant(plant)
    key = (*_controller_key(controller), plant.key)
    if key not in _COMPILED:
        _COMPILED[key] = ClosedLoop(controller, plant)
    return _COMPILED[key]


# ------------------------------------------------------------------------------------------ common setup
def check_run(where, controller, t_final, reference, reference_parameters, event_margin, rtol, atol, bound):
    """Every scalar and object argument of a run, checked; returns ``t_final`` as a float."""
    from ..core.validation import check_final_time, check_instance, check_tolerance

    check_instance(controller, "controller", where=where, types=Controller, expected="a Controller")
    t_final = check_final_time(t_final, where=where)
    check_tolerance(event_margin, "event_margin", where=where)
    check_tolerance(rtol, "rtol", where=where)
    check_tolerance(atol, "atol", where=where)
    check_tolerance(bound, "divergence_bound", where=where)
    if reference is not None:
        expected = "a FlatReference or None"
        check_instance(reference, "reference", where=where, types=FlatReference, expected=expected)
    if reference_parameters is not None and not isinstance(reference_parameters, Mapping):
        from ..core.errors import ArgumentTypeError

        expected = "a mapping of names to numbers"
        raise ArgumentTypeError(where, "reference_parameters", expected, reference_parameters)
    if controller.needs_reference and reference is None:
        from ..core.errors import ArgumentError

        raise ArgumentError(
            where, "reference", f"a FlatReference (the {controller.name} controller tracks a reference)", None
        )
    return t_final


def _output_times(timepts, t_final: float, where: str) -> np.ndarray:
    from ..core.validation import check_time_grid

    if timepts is None:
        return np.linspace(0.0, t_final, round(50 * t_final) + 1)
    return np.ascontiguousarray(check_time_grid(timepts, "timepts", where=where, start=0.0, stop=t_final))


def _use_compiled(solver, method, reference, where: str) -> bool:
    from ..core.errors import ArgumentError
    from ..core.validation import check_choice

    solver = check_choice(solver, "solver", where=where, choices=SOLVERS)
    if not isinstance(method, str):
        raise ArgumentError(where, "method", "the name of a solve_ivp method, e.g. 'DOP853'", method)
    possible = method == "DOP853" and (reference is None or reference.is_symbolic)
    if solver == "compiled" and not possible:
        why = "only DOP853 is compiled" if method != "DOP853" else "a reference given by callables"
        raise ArgumentError(where, "solver", f"'auto' or 'scipy' here ({why})", solver)
    return solver != "scipy" and possible


def checked_plant(plant, where: str) -> Plant:
    from ..core.errors import ArgumentError

    try:
        return as_plant(plant)
    except (ValueError, TypeError):
        expected = "one of 'chained', 'original', 'power' or a Plant"
        raise ArgumentError(where, "plant", expected, plant) from None


def _max_steps(value, where: str) -> int:
    from ..core.validation import check_integer
    from .closed_loop_run import DEFAULT_MAX_STEPS

    return DEFAULT_MAX_STEPS if value is None else check_integer(value, "max_steps", where=where, minimum=1)


def _plant_state(initial_state, n_plant: int, plant_key: str, names, where: str = "simulate_closed_loop"):
    from ..core.validation import check_array

    s0 = check_array(initial_state, "initial_state", where=where, shape=(n_plant,), labels=tuple(names))
    check_in_chained_domain(s0, plant_key, where=where, argument="initial_state")
    return s0


DOMAIN_LABELS = ("cos(psi)", "cos(theta)", "1 + trace(R)")


def check_in_chained_domain(states, plant_key: str, *, where: str, argument: str) -> None:
    """Refuse a start of the original plant outside the chained coordinates' domain.

    The original plant computes the law at ``x = Phi(q)``, which is defined on cos(psi) > 0,
    cos(theta) > 0 and 1 + trace(R) > 0 only; a start on the far side of that boundary would run on a
    mirrored branch of Phi and track the wrong pose, so it is refused (a start within the event margin
    of the boundary is refused later as singular).  The other plants' states are not checked.

    Parameters
    ----------
    states : numpy.ndarray
        One state (6,) or rows (N, 6) of the plant.
    plant_key : str
        The plant's key; only ``"original"`` is checked.
    where, argument : str
        The function and argument the error names.

    Raises
    ------
    ArgumentError
        If a state lies outside the domain.

    Examples
    --------
    >>> check_in_chained_domain([0, 0, 0, 0, 0, 0.5], "original", where="f", argument="initial_state")
    >>> check_in_chained_domain([0, 0, 0, 0, 0, 2.5], "original", where="f", argument="initial_state")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: f: initial_state must be inside the domain of the chained ...
    """
    if plant_key != "original":
        return
    from ..core.errors import ArgumentError
    from ..forms import auv_chained

    margins = np.atleast_2d(auv_chained().domain_margins(states))
    outside = margins < 0.0
    if not outside.any():
        return
    row, k = (int(i) for i in np.argwhere(outside)[0])
    at = f" in row {row}" if np.ndim(states) == 2 else ""
    raise ArgumentError(
        where,
        argument,
        "inside the domain of the chained coordinates (cos(psi) > 0, cos(theta) > 0, 1 + trace(R) > 0), "
        "where the law's x = Phi(q) is defined",
        received_text=f"{DOMAIN_LABELS[k]} = {float(margins[row, k]):.4g}{at}",
    )


def _with_compensator(s0, controller, n_compensator: int, initial_compensator, signals0,
                      where: str = "simulate_closed_loop") -> np.ndarray:  # fmt: skip
    from ..core.validation import check_array

    if not n_compensator:
        return s0
    if initial_compensator is None:
        initial_compensator = controller.initial_compensator(signals0)
    xi0 = check_array(initial_compensator, "initial_compensator", where=where, shape=(n_compensator,))
    return np.concatenate([s0, xi0])


# ------------------------------------------------------------------------------------- the scipy path
def _reference_signals(reference: FlatReference | None, parameters: Mapping | None):
    if reference is None:
        zero = np.zeros(len(SIGNAL_NAMES))
        return lambda t: zero if np.ndim(t) == 0 else np.zeros((*np.shape(t), len(SIGNAL_NAMES)))
    return reference.signal_function(parameters)


def _post_process(loop, controller, reference, parameters, time, states, gains, status, message, event_time):
    from ..forms import auv_chained

    signals = _reference_signals(reference, parameters)(time)
    args = loop.arguments(time, states, signals, gains)
    x = loop.chained(args)
    u = loop.inputs(args)
    transform = auv_chained()
    q = v = None
    if loop.plant == "original":
        q = states[:, :6]
    else:
        try:
            q = transform.from_chained(x)
        except SingularConfigurationError:
            q = None
    if q is not None:
        try:
            v = transform.inputs_from_chained(q, u)
        except SingularConfigurationError:
            v = None
    xd = ud = qd = vd = None
    if reference is not None:
        xd, ud = signal_block(signals, "xd"), signal_block(signals, "ud")
        try:
            qd = transform.from_chained(xd)
            vd = transform.inputs_from_chained(qd, ud)
        except SingularConfigurationError:
            qd = vd = None
    from .closed_loop_run import closed_loop_result

    return closed_loop_result(
        time=time, states=states, status=status, message=message, event_time=event_time,
        state_names=loop.state_names, plant_key=loop.plant, controller=controller, x=x, u=u, q=q, v=v,
        xd=xd, ud=ud, qd=qd, vd=vd, zd=signal_block(signals, "zd"), has_compensator=bool(loop.n_compensator),
        has_reference=reference is not None,
    )  # fmt: skip


def _check_start(loop, args0, margin):
    """Signs of the loop's singular quantities at the start (a row per run); refuse a start within margin."""
    conditions = [Condition(e.description, sp.sstr(e.expression)) for e in loop.events]
    sides = start_sides(loop.event_values(args0), conditions, margin, owner="closed loop", hint=_START_HINT)
    return None if sides is None else np.atleast_2d(sides)


def _simulate_scipy(
    controller, plant, initial_state, t_final, reference, reference_parameters, initial_compensator,
    timepts, rtol, atol, method, event_margin, divergence_bound,
) -> ClosedLoopResult:  # fmt: skip
    """The reference path of :func:`simulate_closed_loop`: the numpy closed loop on :func:`solve_ivp`."""
    loop = closed_loop(controller, plant)
    signals = _reference_signals(reference, reference_parameters)
    s0 = _plant_state(initial_state, loop.n_plant, loop.plant, loop.plant_states)
    s0 = _with_compensator(s0, controller, loop.n_compensator, initial_compensator, signals(0.0))
    gains = loop.gains(controller)
    sides = _check_start(loop, loop.arguments(0.0, s0, signals(0.0), gains), event_margin)

    def rhs(t, s):
        return loop.derivative(loop.arguments(t, s, signals(t), gains))

    events = _scipy_events(loop, signals, gains, sides, event_margin, divergence_bound)
    with np.errstate(over="ignore", invalid="ignore"):
        sol = solve_ivp(
            rhs, (0.0, t_final), s0, method=method, t_eval=timepts, rtol=rtol, atol=atol, events=events
        )
    time, states, status, message, event_time = _scipy_outcome(sol, loop, s0, t_final, divergence_bound)
    return _post_process(
        loop, controller, reference, reference_parameters, time, states, gains, status, message, event_time
    )


def _scipy_events(loop, signals, gains, sides, margin: float, bound: float) -> list:
    """Terminal events for :func:`solve_ivp`: each singular quantity reaching the margin on its side of the
    start (sharing one evaluation per state), then the divergence bound."""
    events = []
    if sides is not None:
        cache_: dict = {}

        def values(t, s):
            key = (t, s.tobytes())
            if key not in cache_:
                cache_.clear()
                cache_[key] = loop.event_values(loop.arguments(t, s, signals(t), gains))
            return cache_[key]

        for k, side in enumerate(sides[0]):

            def event(t, s, k=k, side=side):
                return values(t, s)[k] - side * margin

            event.terminal = True
            event.direction = -side  # only approaching the singular set stops the run
            events.append(event)

    def diverging(t, s):
        return bound - np.max(np.abs(s))

    diverging.terminal = True
    diverging.direction = -1
    events.append(diverging)
    return events


def _scipy_outcome(sol, loop, s0, t_final: float, bound: float) -> tuple:
    """``(time, states, status, message, event_time)`` of a :func:`solve_ivp` run with :func:`_scipy_events`
    (a stop ends the outputs with the stop's time and state)."""
    time, states = solution_arrays(sol, loop.n)
    status, message, event_time = Status.COMPLETED, f"completed the horizon of {t_final:g} s", None
    if not sol.success:  # the integrator gave up: finite-time escape or extreme stiffness
        status = Status.DIVERGED
        last = time[-1] if len(time) else 0.0
        message = f"diverged: the integrator gave up after t = {last:.5g} s ({sol.message})"
        if not len(time):  # it gave up before the first output time: the last state it had is the start
            time, states = np.zeros(1), np.asarray(s0, dtype=float)[None, :]
    elif sol.status == 1:
        k = next(i for i, te in enumerate(sol.t_events) if len(te))
        t_stop = float(sol.t_events[k][0])
        event_time = t_stop
        if k == len(sol.t_events) - 1:
            status = Status.DIVERGED
            message = f"diverged: |state| reached {bound:g} at t = {t_stop:.5g} s"
        else:
            description = loop.events[k].description
            status = Status.REFERENCE_STOPPED if description.startswith("u_d1 = 0") else Status.SINGULAR
            message = f"stopped at t = {t_stop:.5g} s: {description}"
        keep = time < t_stop
        time = np.append(time[keep], t_stop)
        states = np.vstack([states[keep], sol.y_events[k][0]])
    return time, states, status, message, event_time


#: References already checked on a horizon, by (structure, parameter values, horizon); bounded.
_HORIZONS_CHECKED: dict[tuple, bool] = {}


def _check_horizon_once(loop, reference, parameters, p: np.ndarray, t_final: float) -> None:
    """``reference.check_horizon`` with the compiled loop's own signal kernel, once per set of values."""
    from .closed_loop_run import reference_signals

    key = (id(loop), tuple(p[len(loop.gain_names) :].tolist()), t_final)
    if key in _HORIZONS_CHECKED:
        return
    reference.check_horizon(t_final, parameters=parameters, signals=reference_signals(loop, p))
    if len(_HORIZONS_CHECKED) > 4096:
        _HORIZONS_CHECKED.clear()
    _HORIZONS_CHECKED[key] = True


def _batch_scipy_outcome(sol, S0: np.ndarray, t_final: float, bound: float) -> tuple:
    """``(time, states (N, T, n), status, reason, message, stop_time)`` of the rows of a vectorized
    :func:`solve_ivp` run: completed, diverged where a row's state reached ``bound`` at an output time, or
    every row diverged if the integrator gave up."""
    N, n = S0.shape
    time, flat = solution_arrays(sol, N * n)
    status = np.full(N, Status.COMPLETED, dtype=object)
    reason = np.full(N, "", dtype=object)
    message = np.full(N, f"completed the horizon of {t_final:g} s", dtype=object)
    stop_time = np.full(N, np.nan)
    if not sol.success:  # the integrator gave up for the whole batch: every row is reported so
        last = float(time[-1]) if len(time) else 0.0
        if not len(time):
            time, flat = np.zeros(1), S0.reshape(1, N * n)
        status[:] = Status.DIVERGED
        reason[:] = "the integrator gave up"
        message[:] = f"diverged: the integrator gave up after t = {last:.5g} s ({sol.message})"
        stop_time[:] = last
    states = flat.reshape(len(time), N, n).transpose(1, 0, 2)
    big = np.max(np.abs(states), axis=-1) >= bound  # (N, T)
    for row in np.nonzero(big.any(axis=1) & (status == Status.COMPLETED))[0]:
        first = int(np.argmax(big[row]))
        status[row], stop_time[row] = Status.DIVERGED, time[first]
        reason[row] = f"|state| reached {bound:g}"
        message[row] = f"diverged: |state| reached {bound:g} at t = {time[first]:.5g} s"
    return time, states, status, reason, message, stop_time


def _mark_singular_rows(loop, time, states, sig, gains, sides, margin, status, reason, message, stop_time):
    """Rows whose singular quantities reach the margin at an output time (before they diverged) stop there
    as singular (``status`` and the others are updated in place)."""
    values = loop.event_values(loop.arguments(time[None, :], states, sig[None], gains))
    each = values * sides[:, None, :] <= margin * (1 + 1e-6)  # (N, T, events)
    crossed = np.any(each, axis=-1)
    for row in np.nonzero(crossed.any(axis=1))[0]:
        first = int(np.argmax(crossed[row]))
        if status[row] != Status.COMPLETED and not time[first] < stop_time[row]:
            continue  # it diverged first
        status[row] = Status.SINGULAR
        stop_time[row] = time[first]
        reason[row] = loop.events[int(np.argmax(each[row, first]))].description
        message[row] = f"stopped at t = {time[first]:.5g} s: {reason[row]}"


# ------------------------------------------------------------------------------------------ public API
def simulate_closed_loop(
    controller: Controller,
    plant: Plant | str,
    initial_state: Sequence[float],
    t_final: float,
    *,
    reference: FlatReference | None = None,
    reference_parameters: Mapping | None = None,
    initial_compensator: Sequence[float] | None = None,
    timepts: Sequence[float] | None = None,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    method: str = "DOP853",
    event_margin: float = DEFAULT_EVENT_MARGIN,
    divergence_bound: float = 1e6,
    solver: str = "auto",
    max_steps: int | None = None,
) -> ClosedLoopResult:
    """Simulate ``controller`` on ``plant`` from ``initial_state`` (in the plant's coordinates).

    Parameters
    ----------
    controller : Controller
    plant : Plant or {"chained", "original", "power"}
        See :mod:`nonholonomic.sim.plants`.
    initial_state : (6,) array
        x(0) for the chained plant, q(0) = (x, y, z, phi, theta, psi) for the original plant,
        (y1, y2, y3, y4, z1, z2) for the power plant.
    t_final : float
        Horizon in seconds.
    reference : FlatReference, optional
        Required by the tracking controllers; its horizon is checked (``x_d1' != 0``).
    reference_parameters : mapping, optional
        Values for the reference's parameters (for example ``{"a": 1.0, "omega": 3.14}``).
    initial_compensator : (k,) array, optional
        Compensator state at t = 0 (default: the controller's choice, e.g. seed (4.32)).
    timepts : array, optional
        Output times, strictly increasing in [0, t_final] (default 50 per second).
    rtol, atol : float
        Tolerances of the DOP853 step control (scipy's error norm).
    method : str
        ``"DOP853"`` (compiled), or any :func:`scipy.integrate.solve_ivp` method (scipy path).
    event_margin : float
        A run stops where a singular quantity reaches ``+-event_margin``.
    divergence_bound : float
        A run stops (status ``"diverged"``) when a state's magnitude reaches this bound.
    solver : {"auto", "compiled", "scipy"}
        See :data:`SOLVERS`; "auto" compiles whenever the reference is symbolic and method is DOP853.
    max_steps : int, optional
        Step-count limit of the compiled integrator (default 2,000,000); a run that reaches it stops with
        status ``"step limit"``.

    Returns
    -------
    ClosedLoopResult
        ``status`` is a :class:`~nonholonomic.sim.Status`: completed, singular (a singularity of the
        plant or of the law), reference stopped (u_d1 = 0), diverged, non-finite or step limit.

    Examples
    --------
    >>> import numpy as np
    >>> from nonholonomic.control.controllers import ApproximateLinearization
    >>> from nonholonomic.control.trajectories import sinusoid
    >>> run = simulate_closed_loop(ApproximateLinearization(), "chained", [1, np.pi, 2, 0, 3, 0], 10.0,
    ...                            reference=sinusoid())
    >>> run.status, bool(np.linalg.norm(run.chained_error[-1]) < 1e-5)
    (<Status.COMPLETED: 'completed'>, True)

    Bad input gets an error that names the argument:

    >>> simulate_closed_loop(ApproximateLinearization(), "chained", [1, np.pi, 2, 0, 3, 0], 1.0,
    ...                      reference=sinusoid(), reference_parameters={"a": np.nan})
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: simulate_closed_loop: reference_parameters['a'] must be a ...
    """
    where = "simulate_closed_loop"
    plant = checked_plant(plant, where)
    max_steps = _max_steps(max_steps, where)
    checked = (event_margin, rtol, atol, divergence_bound)
    t_final = check_run(where, controller, t_final, reference, reference_parameters, *checked)
    compiled = _use_compiled(solver, method, reference, where)
    if reference is not None and not compiled:
        reference.check_horizon(t_final, parameters=reference_parameters)
    times = _output_times(timepts, t_final, where)
    if compiled:
        result = _simulate_compiled(
            controller, plant, initial_state, t_final, reference, reference_parameters, initial_compensator,
            times, rtol=rtol, atol=atol, margin=event_margin, bound=divergence_bound, max_steps=max_steps,
        )  # fmt: skip
    else:
        result = _simulate_scipy(
            controller, plant, initial_state, t_final, reference, reference_parameters, initial_compensator,
            times, rtol, atol, method, event_margin, divergence_bound,
        )  # fmt: skip
    result.parameters = {
        "controller": repr(controller),
        "plant": plant.key,
        "initial_state": np.asarray(initial_state, dtype=float).tolist(),
        "initial_compensator": result.states[0, 6:].tolist(),
        "t_final": t_final,
        "rtol": rtol,
        "atol": atol,
        "method": method,
        "solver": "compiled" if compiled else "scipy",
        "reference": None if reference is None else repr(reference),
        "reference_parameters": dict(reference_parameters or {}),
    }
    return result


def _simulate_compiled(
    controller, plant, initial_state, t_final, reference, reference_parameters, initial_compensator, times,
    *, rtol, atol, margin, bound, max_steps,
) -> ClosedLoopResult:  # fmt: skip
    """One run on the generated kernels and the compiled DOP853 (:mod:`nonholonomic.sim`)."""
    from .closed_loop_kernels import compiled_closed_loop
    from .closed_loop_run import StepControl, initial_signals, run_one

    loop = compiled_closed_loop(controller, plant, reference)
    p = loop.parameter_vector(controller, reference, reference_parameters)
    if reference is not None and np.all(np.isfinite(p)):
        _check_horizon_once(loop, reference, reference_parameters, p, t_final)
    s0 = _plant_state(initial_state, loop.n_plant, plant.key, loop.state_names[: loop.n_plant])
    signals0 = initial_signals(loop, p[None, :])[0]
    s0 = _with_compensator(s0, controller, loop.n - loop.n_plant, initial_compensator, signals0)
    control = StepControl(float(rtol), float(atol), float(margin), float(bound), max_steps)
    return run_one(loop, controller, plant, s0, p, t_final, times, has_reference=reference is not None,
                   control=control)  # fmt: skip


def simulate_batch(
    controller: Controller | Sequence[Controller],
    plant: Plant | str,
    initial_states: np.ndarray,
    t_final: float,
    *,
    reference: FlatReference | None = None,
    reference_parameters: Mapping | None = None,
    initial_compensator: Sequence[float] | None = None,
    timepts: Sequence[float] | None = None,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    method: str = "DOP853",
    event_margin: float = DEFAULT_EVENT_MARGIN,
    divergence_bound: float = 1e6,
    solver: str = "auto",
    max_steps: int | None = None,
    outputs: bool = True,
    executor=None,
    chunks: int | None = None,
    lanes: int | None = None,
) -> BatchResult:
    """Simulate many runs of one closed-loop structure: initial conditions, gains, reference parameters.

    The rows run in parallel on all cores (compiled DOP853), in lockstep groups of ``lanes`` rows that
    share one step size, controlled by the largest of their error norms (so each row is integrated at least
    as accurately as the tolerances ask; see :mod:`nonholonomic.sim.dop853_lanes`).  A row that meets a
    singularity, diverges or meets a non-finite derivative is integrated again on its own and stops with
    its own status and message; the others are unaffected.

    Parameters
    ----------
    controller : Controller or sequence of Controller
        One controller, or one per row (same structure, different gains).
    plant : Plant or {"chained", "original", "power"}
        The plant (see :mod:`nonholonomic.sim.plants`).
    initial_states : (N, n) or (n,) array
        Plant states; one row is broadcast to every row of the other arguments.
    t_final : float
        Horizon in seconds.
    reference : FlatReference, optional
        Required by the tracking controllers.
    reference_parameters : mapping, optional
        A number or N numbers (one per row) for each parameter of the reference.
    initial_compensator : (k,) array, optional
        Compensator state at t = 0 for every row (default: the controller's choice).
    timepts : array, optional
        Output times common to all rows (default 50 per second).
    rtol, atol, method, event_margin, divergence_bound, solver, max_steps
        As for :func:`simulate_closed_loop`.
    outputs : bool
        Also compute ``chained_error`` and ``chained_inputs`` (N, T, ...) (default True).
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Run the rows in ``chunks`` chunks on this executor (see :mod:`nonholonomic.sim.executors`); the
        result equals the in-process one row by row.  Default: in this process.
    chunks : int, optional
        Number of chunks the rows are split into on ``executor`` (default
        :func:`nonholonomic.sim.executors.default_chunks`).
    lanes : int, optional
        Rows per lockstep group (default :data:`nonholonomic.sim.dop853_lanes.DEFAULT_LANES`, 16).
        ``lanes=1`` integrates every row alone, with the step sequence of :func:`simulate_closed_loop`
        (results equal to round-off); with more lanes rows agree with single runs to the order of the
        tolerances, and a batch is several times faster.

    Examples
    --------
    >>> import numpy as np
    >>> from nonholonomic.control.controllers import ApproximateLinearization
    >>> from nonholonomic.control.trajectories import sinusoid
    >>> x0 = np.array([[1, np.pi, 2, 0, 3, 0], [0.5, np.pi, 0.1, 0.2, 1.5, 0.1]])
    >>> batch = simulate_batch(ApproximateLinearization(), "chained", x0, 10.0, reference=sinusoid())
    >>> batch.states.shape, [str(s) for s in batch.status]
    ((2, 501, 6), ['completed', 'completed'])

    Gains per row, and a reference parameter per row:

    >>> ctrls = [ApproximateLinearization(poles=[p] * 6) for p in (-1.0, -2.0, -3.0)]
    >>> batch = simulate_batch(ctrls, "chained", x0[0], 5.0, reference=sinusoid(),
    ...                        reference_parameters={"a": [0.5, 1.0, 1.5]})
    >>> bool(np.all(batch.completed)), batch.states.shape[0]
    (True, 3)
    """
    where = "simulate_batch"
    if executor is not None:
        from .executors import batch_on_executor

        return batch_on_executor(
            controller, plant, initial_states, t_final, executor=executor, chunks=chunks,
            reference=reference, reference_parameters=reference_parameters,
            initial_compensator=initial_compensator, timepts=timepts, rtol=rtol, atol=atol, method=method,
            event_margin=event_margin, divergence_bound=divergence_bound, solver=solver, max_steps=max_steps,
            outputs=outputs, lanes=lanes,
        )  # fmt: skip
    if lanes is not None:
        from ..core.validation import check_integer

        lanes = check_integer(lanes, "lanes", where=where, minimum=1)
    plant = checked_plant(plant, where)
    controllers = _batch_controllers(controller, where)
    max_steps = _max_steps(max_steps, where)
    for c in controllers:
        check_run(where, c, t_final, reference, None, event_margin, rtol, atol, divergence_bound)
    t_final = float(t_final)
    compiled = _use_compiled(solver, method, reference, where)
    from ..core.validation import check_array, check_instance

    if reference_parameters is not None:
        expected = "a mapping of names to numbers"
        check_instance(
            reference_parameters, "reference_parameters", where=where, types=Mapping, expected=expected
        )
    times = _output_times(timepts, t_final, where)

    S = np.atleast_2d(check_array(initial_states, "initial_states", where=where, ndim=(1, 2)))
    if S.shape[-1] == 6:
        check_in_chained_domain(S, plant.key, where=where, argument="initial_states")
    if not compiled:
        scalar = all(np.ndim(v) == 0 for v in (reference_parameters or {}).values())
        if len(controllers) > 1 or not scalar:
            from ..core.errors import ArgumentError

            raise ArgumentError(where, "solver", "'auto' or 'compiled' (with DOP853) for per-row gains or "
                                "reference parameters", solver)  # fmt: skip
        return _batch_scipy(
            controllers[0], plant, S, t_final, reference, reference_parameters, initial_compensator, times,
            rtol, atol, method, event_margin, divergence_bound,
        )  # fmt: skip
    from .closed_loop_run import StepControl

    control = StepControl(float(rtol), float(atol), float(event_margin), float(divergence_bound), max_steps)
    return _batch_compiled(
        controllers, plant, S, t_final, reference, reference_parameters, initial_compensator, times, control,
        outputs=outputs, lanes=lanes, where=where, initial_states=initial_states,
    )  # fmt: skip


def _batch_controllers(controller, where: str) -> list:
    """One controller, or a non-empty sequence of them (one per row), as a list."""
    controllers = list(controller) if isinstance(controller, (list, tuple)) else [controller]
    if not controllers:
        from ..core.errors import ArgumentError

        raise ArgumentError(where, "controller", "a Controller or a non-empty sequence of them", controller)
    return controllers


def _batch_compiled(
    controllers, plant, S, t_final, reference, reference_parameters, initial_compensator, times, control, *,
    outputs, lanes, where, initial_states,
) -> BatchResult:  # fmt: skip
    """The default path of :func:`simulate_batch`: the rows' parameters and compensators, then
    :func:`~nonholonomic.sim.closed_loop_run.run_batch`."""
    from .closed_loop_kernels import compiled_closed_loop
    from .closed_loop_run import initial_signals, parameter_rows, run_batch

    loop = compiled_closed_loop(controllers[0], plant, reference)
    N = max(S.shape[0], len(controllers), *(np.size(v) for v in (reference_parameters or {}).values()))
    S = _broadcast_rows(S, loop, plant, N, where, shape=np.shape(initial_states))
    P = parameter_rows(loop, controllers, reference, reference_parameters, N)
    if reference is not None:
        rows = [r for r in (0, N - 1) if np.all(np.isfinite(P[r]))]  # a non-finite row fails on its own
        for row in sorted(set(rows)):
            values = dict(zip(loop.reference_parameter_names, P[row, len(loop.gain_names) :]))
            _check_horizon_once(loop, reference, values, P[row], t_final)
    n_compensator = loop.n - loop.n_plant
    if n_compensator:
        signals0 = initial_signals(loop, P)
        xi = np.array([
            _with_compensator(np.zeros(0), controllers[min(r, len(controllers) - 1)], n_compensator,
                              initial_compensator, signals0[r])
            for r in range(N)
        ])  # fmt: skip
        S = np.concatenate([S, xi], axis=1)
    return run_batch(loop, np.ascontiguousarray(S), P, t_final, times, has_reference=reference is not None,
                     control=control, outputs=outputs, lanes=lanes)  # fmt: skip


def _broadcast_rows(S: np.ndarray, loop, plant, N: int, where: str, shape: tuple) -> np.ndarray:
    """The plant states ``S`` (1 or N rows of the plant's width; given with ``shape``) as N rows."""
    from ..core.errors import ArgumentError

    if S.shape[1] != loop.n_plant:
        names = ", ".join(loop.state_names[: loop.n_plant])
        expected = f"states of the {plant.key} plant: rows of {loop.n_plant} ({names})"
        raise ArgumentError(where, "initial_states", expected, received_text=f"shape {shape}")
    if S.shape[0] not in (1, N):
        raise ArgumentError(where, "initial_states", f"1 or {N} rows (as many as the other arguments)",
                            received_text=f"{S.shape[0]} rows")  # fmt: skip
    return np.array(np.broadcast_to(S, (N, loop.n_plant)))


def _batch_scipy(
    controller, plant, S0, t_final, reference, reference_parameters, initial_compensator, timepts,
    rtol, atol, method, event_margin, divergence_bound=1e6,
) -> BatchResult:  # fmt: skip
    """The reference path: one vectorized system of N x (n + k) states on :func:`solve_ivp`."""
    loop = closed_loop(controller, plant)
    signals = _reference_signals(reference, reference_parameters)
    if reference is not None:
        reference.check_horizon(t_final, parameters=reference_parameters)
    if S0.shape[-1] != loop.n_plant:
        raise ValueError(f"the {loop.plant} plant has {loop.n_plant} states; got shape {S0.shape}")
    if loop.n_compensator:
        xi = _with_compensator(np.zeros(0), controller, loop.n_compensator, initial_compensator, signals(0.0))
        S0 = np.concatenate([S0, np.broadcast_to(xi, (S0.shape[0], loop.n_compensator))], axis=1)
    gains = loop.gains(controller)
    sides = _check_start(loop, loop.arguments(0.0, S0, signals(0.0), gains), event_margin)
    N, n = S0.shape

    def rhs(t, flat):
        S = flat.reshape(N, n)
        with np.errstate(all="ignore"):
            args = loop.arguments(t, S, signals(t), gains)
            dS = loop.derivative(args)
        frozen = np.max(np.abs(S), axis=-1) >= divergence_bound  # a diverged row stops where it is
        if sides is not None:
            frozen |= np.any(loop.event_values(args) * sides <= event_margin, axis=-1)
        return np.where(frozen[:, None], 0.0, dS).ravel()

    with np.errstate(all="ignore"):
        sol = solve_ivp(rhs, (0.0, t_final), S0.ravel(), method=method, t_eval=timepts, rtol=rtol, atol=atol)
    outcome = _batch_scipy_outcome(sol, S0, t_final, divergence_bound)
    time, states, status, reason, message, stop_time = outcome
    sig = signals(time)
    if sides is not None:
        _mark_singular_rows(loop, time, states, sig, gains, sides, event_margin, *outcome[2:])
    args = loop.arguments(time[None, :], states, sig[None], gains)
    x = loop.chained(args)
    xd = signal_block(sig[None], "xd") if reference is not None else 0.0
    u = loop.inputs(args)
    return BatchResult(
        time=time, states=states, status=status, stop_time=stop_time, chained_error=x - xd,
        state_names=loop.state_names, chained_inputs=u, stop_reason=reason, message=message, inputs=u,
        input_names=("u1", "u2", "u3", "u4"),
    )  # fmt: skip
