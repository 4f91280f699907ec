"""Simulation of driftless systems: open loop or with a state feedback, stopping at singularities.

:func:`simulate` integrates ``q' = G(q) v(t, q)`` with :func:`scipy.integrate.solve_ivp`.
Every singular factor d(q) of the model becomes a terminal event ``|d(q)| = margin``, so a run
that heads for a singular configuration stops there and its result says when and why; it
never returns NaN.  :func:`bracket_motion` realises the switching sequence whose net effect
is ``eps^2 [g_i, g_j]`` (the geometric meaning of a Lie bracket).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from ..core.errors import ArgumentError, SingularConfigurationError
from ..core.singularity import DEFAULT_EVENT_MARGIN, start_sides
from ..core.system import DriftlessSystem
from ..core.validation import (
    check_array,
    check_choice,
    check_final_time,
    check_instance,
    check_integer,
    check_returned,
    check_scalar,
    check_time_grid,
    check_tolerance,
)
from .result import Result, Status, solution_arrays

__all__ = ["DEFAULT_EVENT_MARGIN", "SOLVERS", "SimulationResult", "bracket_motion", "flow", "simulate"]

#: See :func:`simulate`.
SOLVERS = ("auto", "compiled", "scipy")

InputLaw = Callable[[float, np.ndarray], np.ndarray]


@dataclass(kw_only=True)
class SimulationResult(Result):
    """Result of :func:`simulate`: a :class:`~nonholonomic.sim.Result` that knows its system.

    Attributes
    ----------
    system : DriftlessSystem
    time : ndarray, shape (T,)
    states : ndarray, shape (T, n)
    inputs : ndarray, shape (T, m)
    status : Status
        ``"completed"``, ``"singular"`` (stopped by a singularity event), ``"diverged"``, ``"non-finite"`` or
        ``"step limit"``.
    message : str
        What happened, naming the time and the cause when the run stopped early.
    event_time : float or None
        When the run stopped early (None when it completed).
    state_names, input_names : tuple of str
        The system's names.

    Examples
    --------
    >>> from nonholonomic.models import unicycle
    >>> run = simulate(unicycle(), [0, 0, 0], 1.0, [1.0, 0.0])
    >>> str(run.status), run.system.name, run.states.shape[1]
    ('completed', 'unicycle', 3)
    """

    system: DriftlessSystem

    def to_response(self):
        """The result as :class:`control.TimeResponseData` (states as outputs).

        Returns
        -------
        control.TimeResponseData

        Examples
        --------
        >>> from nonholonomic.models import unicycle
        >>> response = simulate(unicycle(), [0, 0, 0], 1.0, [1.0, 0.0]).to_response()
        >>> response.output_labels
        ['x', 'y', 'theta']
        """
        import control

        return control.TimeResponseData(
            self.time,
            self.states.T,
            self.states.T,
            self.inputs.T,
            output_labels=list(self.system.state_names),
            state_labels=list(self.system.state_names),
            input_labels=list(self.system.inputs),
            title=f"{self.system.name}: {self.message}",
        )


class _Stop(Exception):
    def __init__(self, time: float, error: SingularConfigurationError):
        super().__init__(str(error))
        self.time = time
        self.error = error


@dataclass(frozen=True)
class _Run:
    """The checked arguments of one :func:`simulate` call."""

    system: DriftlessSystem
    q0: np.ndarray
    t_final: float
    timepts: np.ndarray
    rtol: float
    atol: float
    max_step: float
    event_margin: float
    parameters: Mapping | None
    max_steps: int | None

    def singular_message(self, t_stop: float, description: str, quantity: str) -> str:
        return (
            f"stopped at t = {t_stop:.5g} s: the vector fields are undefined where "
            f"{description} (|{quantity}| reached {self.event_margin:g})"
        )

    def result(self, time, states, inputs, status, message, event_time=None) -> SimulationResult:
        system = self.system
        return SimulationResult(
            time=time,
            states=states,
            inputs=inputs,
            status=Status(status),
            message=message,
            event_time=event_time
            if event_time is not None or status == Status.COMPLETED
            else float(time[-1]),
            state_names=system.state_names,
            input_names=tuple(system.inputs),
            system=system,
        )


def simulate(
    system: DriftlessSystem,
    initial_state: Sequence[float],
    t_final: float,
    inputs: InputLaw | Sequence[float],
    *,
    timepts: Sequence[float] | None = None,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    max_step: float = np.inf,
    event_margin: float = DEFAULT_EVENT_MARGIN,
    parameters: Mapping | None = None,
    solver: str = "auto",
    max_steps: int | None = None,
) -> SimulationResult:
    """Integrate ``q' = G(q) v`` from ``initial_state`` over ``[0, t_final]``.

    Parameters
    ----------
    system : DriftlessSystem
    initial_state : array_like, shape (n,)
    t_final : float
        Horizon in seconds (positive).
    inputs : array_like of shape (m,), sympy column, or callable ``(t, q) -> v``
        A constant input or a sympy column in ``t`` (:data:`nonholonomic.control.trajectories.TIME`), the
        states
        and the parameters (both compiled), or any Python input law (open loop or feedback; integrated by
        scipy).
    timepts : array_like, optional
        Output times (default: 401 points on ``[0, t_final]``).
    rtol, atol, max_step : float
        Integrator tolerances and largest step (:func:`scipy.integrate.solve_ivp`, DOP853).
    event_margin : float
        The run stops when a singular factor satisfies ``|d(q)| = event_margin``.
    parameters : mapping, optional
        Parameter values overriding the system's defaults.
    solver : {"auto", "compiled", "scipy"}
        "auto" compiles constant and symbolic inputs (generated numba kernels on the compiled DOP853 of
        :mod:`nonholonomic.sim.dop853`) and integrates a Python callable with scipy; "scipy" is the
        reference path (:func:`scipy.integrate.solve_ivp`, DOP853).
    max_steps : int, optional
        Step-count limit of the compiled integrator (default 2,000,000).

    Returns
    -------
    SimulationResult

    Examples
    --------
    Pitching a vehicle up at constant rate runs into gimbal lock (theta = pi/2) at
    t = (pi/2 - asin(margin)) / rate:

    >>> import numpy as np
    >>> from nonholonomic.models import auv
    >>> result = simulate(auv(), np.zeros(6), 5.0, [1.0, 0.0, 1.0, 0.0])
    >>> str(result.status)
    'singular'
    >>> print(result.message)
    stopped at t = 1.5698 s: the vector fields are undefined where cos(theta) = 0 (|cos(theta)| reached 0.001)

    Symbolic inputs are compiled; one that stops being a real number stops the run (status non-finite):

    >>> import sympy as sp
    >>> from nonholonomic.models import unicycle
    >>> from nonholonomic.control.trajectories import TIME
    >>> run = simulate(unicycle(), [0, 0, 0], 2.0, sp.Matrix([sp.sqrt(1 - TIME), 0]))
    >>> str(run.status), round(run.event_time, 3)
    ('non-finite', 1.0)
    """
    where = "simulate"
    check_instance(system, "system", where=where, types=DriftlessSystem, expected="a DriftlessSystem")
    solver = check_choice(solver, "solver", where=where, choices=SOLVERS)
    t_final = check_final_time(t_final, where=where)
    q0 = check_array(
        initial_state, "initial_state", where=where, shape=(system.n,), labels=system.state_names
    )
    run = _Run(
        system=system,
        q0=system.check_configuration(q0, parameters=parameters),
        t_final=t_final,
        timepts=check_time_grid(
            np.linspace(0.0, t_final, 401) if timepts is None else timepts,
            "timepts",
            where=where,
            start=0.0,
            stop=t_final,
        ),
        rtol=check_tolerance(rtol, "rtol", where=where),
        atol=check_tolerance(atol, "atol", where=where),
        max_step=check_scalar(max_step, "max_step", where=where, finite=False, positive=True),
        event_margin=check_tolerance(event_margin, "event_margin", where=where),
        parameters=parameters,
        max_steps=None
        if max_steps is None
        else check_integer(max_steps, "max_steps", where=where, minimum=1),
    )
    symbolic = isinstance(inputs, sp.MatrixBase)
    if not callable(inputs) or symbolic:
        if solver != "scipy":
            return _simulate_compiled(run, inputs)
        return _simulate_scipy(run, _lambdified_inputs(run, inputs) if symbolic else _constant(run, inputs))
    if solver == "compiled":
        expected = "'auto' or 'scipy' for inputs given by a Python callable"
        raise ArgumentError(where, "solver", expected, solver)
    return _simulate_scipy(run, inputs)


# ---------------------------------------------------------------------- the scipy reference path
def _constant(run: _Run, inputs) -> InputLaw:
    constant = check_array(inputs, "inputs", where="simulate", shape=(run.system.m,))
    return lambda t, q: constant


def _lambdified_inputs(run: _Run, inputs: sp.MatrixBase) -> InputLaw:
    from ..control.trajectories import TIME
    from .open_loop import compiled_open_loop

    system = run.system
    compiled_open_loop(system, inputs)  # validates the column
    values = system.parameter_vector(run.parameters, where="simulate")
    f = sp.lambdify((TIME, *system.states, *system.parameters), list(inputs), modules="numpy")
    return lambda t, q: np.array(f(t, *q, *values), dtype=float)


def _checked_law(run: _Run, law: InputLaw) -> InputLaw:
    """``law`` with its values checked (cheaply when they are good); refused now if it returns nonsense."""
    m = run.system.m

    def applied(t, q):
        value = law(t, q)
        v = np.asarray(value)
        if v.shape == (m,) and v.dtype.kind in "fiu" and np.isfinite(v).all():
            return v.astype(float, copy=False)
        return check_returned(value, f"inputs(t = {t:.6g}, q)", where="simulate", shape=(m,))

    applied(0.0, run.q0)
    return applied


def _scipy_events(run: _Run) -> list[Callable]:
    """One signed terminal event per singular quantity: ``d(q) = side * margin``, approached only."""
    system = run.system
    numerics = system.numerics

    def values(q):
        return numerics.singular_values(numerics.arguments(np.asarray(q), run.parameters))

    sides = start_sides(values(run.q0), system.singularities, run.event_margin, owner=system.name)
    events = []
    for k, side in enumerate(() if sides is None else sides):

        def event(t, q, k=k, side=side):
            return values(q)[k] - side * run.event_margin

        event.terminal = True
        event.direction = -side  # only approaching the singular set stops the run
        events.append(event)
    return events


def _simulate_scipy(run: _Run, law: InputLaw) -> SimulationResult:
    system = run.system
    applied = _checked_law(run, law)

    def velocity(t, q):
        try:
            return system.rhs(q, applied(t, q), parameters=run.parameters)
        except SingularConfigurationError as error:
            raise _Stop(t, error) from error

    events = _scipy_events(run)
    try:
        sol = solve_ivp(
            velocity, (0.0, run.t_final), run.q0, method="DOP853", t_eval=run.timepts, events=events or None,
            rtol=run.rtol, atol=run.atol, max_step=run.max_step, dense_output=True,
        )  # fmt: skip
    except _Stop as stop:  # a trial step reached the singular set before an event fired
        raise SingularConfigurationError(
            f"stopped near t = {stop.time:.5g} s: {stop.error}",
            states=stop.error.states, reason=stop.error.reason, time=stop.time,
        ) from stop.error  # fmt: skip
    time, states = solution_arrays(sol, system.n)
    status, message = Status.COMPLETED, f"completed the horizon of {run.t_final:g} s"
    if not sol.success:  # the integrator gave up (finite-time escape, extreme stiffness): said, not raised
        last = float(time[-1]) if len(time) else 0.0
        status, message = (
            Status.DIVERGED,
            f"diverged: the integrator gave up after t = {last:.5g} s ({sol.message})",
        )
        if not len(time):
            time, states = np.zeros(1), np.asarray(run.q0, dtype=float)[None, :]
    elif sol.status == 1:
        k = next(i for i, te in enumerate(sol.t_events) if len(te))
        t_stop = float(sol.t_events[k][0])
        sing = system.singularities[k]
        status, message = Status.SINGULAR, run.singular_message(t_stop, sing.description, sing.quantity)
        time = np.append(time[time < t_stop], t_stop)
        states = np.vstack([states[: len(time) - 1], sol.y_events[k][0]])
    controls = np.array([applied(t, q) for t, q in zip(time, states)], dtype=float).reshape(
        len(time), system.m
    )
    return run.result(time, states, controls, status, message)


# ---------------------------------------------------------------------- the compiled path
def _compiled_status(run: _Run, loop, code: int, t_stop: float, event: int, y_stop) -> tuple[Status, str]:
    from . import dop853

    state = ", ".join(f"{n} = {x:.6g}" for n, x in zip(run.system.state_names, y_stop))
    if code == dop853.COMPLETED:
        return Status.COMPLETED, f"completed the horizon of {run.t_final:g} s"
    if code == dop853.EVENT:
        message = run.singular_message(t_stop, loop.event_descriptions[event], loop.event_expressions[event])
        return Status.SINGULAR, message
    if code == dop853.NONFINITE:
        return (
            Status.NONFINITE,
            f"stopped at t = {t_stop:.5g} s: the derivative is not finite (NaN or inf) near ({state})",
        )
    if code == dop853.STEP_LIMIT:
        return (
            Status.STEP_LIMIT,
            f"stopped at t = {t_stop:.5g} s after {run.max_steps} steps (the step limit)",
        )
    return (
        Status.DIVERGED,
        f"diverged: the step size fell below round-off at t = {t_stop:.5g} s near ({state})",
    )


def _simulate_compiled(run: _Run, inputs) -> SimulationResult:
    from . import dop853
    from .closed_loop_run import DEFAULT_MAX_STEPS
    from .open_loop import compiled_open_loop

    system = run.system
    symbolic = isinstance(inputs, sp.MatrixBase)
    loop = compiled_open_loop(system, inputs if symbolic else None)
    p = system.parameter_vector(run.parameters, where="simulate")
    if not symbolic:
        v = check_array(inputs, "inputs", where="simulate", shape=(system.m,), labels=tuple(system.inputs))
        p = np.concatenate([v, p])
    p = np.ascontiguousarray(p, dtype=float)
    run = replace(run, max_steps=DEFAULT_MAX_STEPS if run.max_steps is None else run.max_steps)
    sides = np.ones(1)
    if loop.n_events:
        d0 = np.empty(loop.n_events)
        loop.events(0.0, run.q0, p, d0)
        sides = start_sides(d0, system.singularities, run.event_margin, owner=system.name)
    y_out, y_stop = np.empty((len(run.timepts), system.n)), np.empty(system.n)
    q0, timepts, sides = (np.ascontiguousarray(a, dtype=float) for a in (run.q0, run.timepts, sides))
    code, n_out, t_stop, event, _ = dop853.integrate(
        loop.rhs, loop.events, loop.n_events, q0, p, 0.0, run.t_final, timepts, float(run.rtol),
        float(run.atol), float(run.max_step), 0.0, sides, float(run.event_margin), np.inf, run.max_steps,
        y_out, y_stop,
    )  # fmt: skip
    time, states = run.timepts[:n_out], y_out[:n_out]
    if code != dop853.COMPLETED and (n_out == 0 or t_stop > time[-1]):
        time, states = np.append(time, t_stop), np.vstack([states, y_stop])
    status, message = _compiled_status(run, loop, code, t_stop, event, y_stop)
    controls = np.full((len(time), system.m), np.nan)
    if len(time) and np.all(np.isfinite(states)):
        time, states = np.ascontiguousarray(time), np.ascontiguousarray(states)
        dop853.evaluate_along(loop.observe, time, states, p, controls)
    return run.result(
        time, states, controls, status, message, None if code == dop853.COMPLETED else float(t_stop)
    )


def flow(
    system: DriftlessSystem,
    initial_state: Sequence[float],
    input_vector: Sequence[float],
    duration: float,
    *,
    rtol: float = 1e-12,
    atol: float = 1e-14,
) -> np.ndarray:
    """The state reached by holding the constant input ``input_vector`` for ``duration``.

    Parameters
    ----------
    system : DriftlessSystem
        The system.
    initial_state : array_like, shape (n,)
        Where the flow starts.
    input_vector : array_like, shape (m,)
        The constant input.
    duration : float
        How long; negative flows backwards.
    rtol, atol : float, optional
        Tolerances of :func:`scipy.integrate.solve_ivp` (DOP853).

    Returns
    -------
    numpy.ndarray
        The state reached.

    Examples
    --------
    >>> import numpy as np
    >>> from nonholonomic.models import unicycle
    >>> flow(unicycle(), [0.0, 0.0, 0.0], [1.0, 0.0], 2.0)
    array([2., 0., 0.])
    """
    where = "flow"
    check_instance(system, "system", where=where, types=DriftlessSystem, expected="a DriftlessSystem")
    q0 = system.check_configuration(initial_state)
    if q0.ndim != 1:
        expected = f"one state of shape ({system.n},)"
        raise ArgumentError(where, "initial_state", expected, received_text=f"shape {q0.shape}")
    v = check_array(input_vector, "input_vector", where=where, shape=(system.m,), labels=tuple(system.inputs))
    duration = check_scalar(duration, "duration", where=where)
    rtol = check_tolerance(rtol, "rtol", where=where)
    atol = check_tolerance(atol, "atol", where=where)
    if duration == 0:
        return q0.copy()
    sol = solve_ivp(lambda t, q: system.rhs(q, v), (0.0, duration), q0, method="DOP853", rtol=rtol, atol=atol)
    if not sol.success:  # pragma: no cover
        raise RuntimeError(sol.message)
    return sol.y[:, -1]


def bracket_motion(
    system: DriftlessSystem,
    i: int,
    j: int,
    eps: float,
    initial_state: Sequence[float],
    *,
    return_path: bool = False,
):
    """Net displacement of the loop g_i, g_j, -g_i, -g_j, each for time ``eps``.

    For small eps the displacement is ``eps^2 [g_i, g_j](q0) + O(eps^3)`` with the bracket
    convention of seed eq. (2.10).

    Parameters
    ----------
    system : DriftlessSystem
        The system.
    i, j : int
        The two fields (0-based indices, different).
    eps : float
        How long each leg lasts (positive).
    initial_state : array_like, shape (n,)
        Where the loop starts.
    return_path : bool, optional
        Also return the five corners of the loop.

    Returns
    -------
    numpy.ndarray or tuple
        The net displacement, and the corners ``(5, n)`` when ``return_path``.

    Examples
    --------
    >>> import numpy as np
    >>> from nonholonomic.models import unicycle
    >>> d = bracket_motion(unicycle(), 0, 1, 1e-2, [0.0, 0.0, 0.0])
    >>> np.round(d / 1e-4, 3)  # close to [g1, g2](0) = (0, -1, 0)
    array([ 0.005, -1.   ,  0.   ])
    """
    from ..core.errors import ArgumentIndexError
    from ..core.validation import check_bool

    where = "bracket_motion"
    check_instance(system, "system", where=where, types=DriftlessSystem, expected="a DriftlessSystem")
    i = check_integer(i, "i", where=where)
    j = check_integer(j, "j", where=where)
    for name, k in (("i", i), ("j", j)):
        if not 0 <= k < system.m:
            raise ArgumentIndexError(where, name, f"a field index in 0..{system.m - 1} of {system.name}", k)
    if i == j:
        raise ArgumentError(where, "j", f"a field other than i = {i} (a bracket motion needs two fields)", j)
    eps = check_scalar(eps, "eps", where=where, positive=True)
    return_path = check_bool(return_path, "return_path", where=where)
    q0 = system.check_configuration(initial_state)
    if q0.ndim != 1:
        expected = f"one state of shape ({system.n},)"
        raise ArgumentError(where, "initial_state", expected, received_text=f"shape {q0.shape}")
    e = np.eye(system.m)
    corners = [q0]
    for index, sign in ((i, 1.0), (j, 1.0), (i, -1.0), (j, -1.0)):
        corners.append(flow(system, corners[-1], sign * e[index], eps))
    displacement = corners[-1] - q0
    return (displacement, np.array(corners)) if return_path else displacement
