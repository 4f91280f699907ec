"""Simulation of driftless systems: open loop or with a state feedback, stopping at singularities.

:func:`simulate` integrates ``q' = G(q) v(t, q)`` with :func:`scipy.integrate.solve_ivp`.
Every singular factor d(q) of the model becomes a terminal event ``|d(q)| = margin``, so a run
that heads for a singular configuration stops there and its result says when and why; it
never returns NaN.  :func:`bracket_motion` realises the switching sequence whose net effect
is ``eps^2 [g_i, g_j]`` (the geometric meaning of a Lie bracket).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from .errors import ArgumentError, SingularConfigurationError
from .sim.result import Result, Status
from .system import DriftlessSystem

__all__ = ["SOLVERS", "SimulationResult", "bracket_motion", "flow", "simulate"]

#: See :func:`simulate`.
SOLVERS = ("auto", "compiled", "scipy")

#: Default distance to the singular set at which a simulation stops: ``|d(q)| = 1e-3``.
DEFAULT_EVENT_MARGIN = 1e-3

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
    """

    system: DriftlessSystem

    def to_response(self):
        """The result as :class:`control.TimeResponseData` (states as outputs)."""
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


def _input_law(inputs, m: int) -> InputLaw:
    from .validation import check_array

    if callable(inputs):
        return inputs
    constant = check_array(inputs, "inputs", where="simulate", shape=(m,))
    return lambda t, q: constant


class _Stop(Exception):
    def __init__(self, time: float, error: SingularConfigurationError):
        super().__init__(str(error))
        self.time = time
        self.error = error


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
        A constant input or a sympy column in ``t`` (:data:`nonholonomic.trajectories.TIME`), the states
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
    >>> from nonholonomic.trajectories import TIME
    >>> run = simulate(unicycle(), [0, 0, 0], 2.0, sp.Matrix([sp.sqrt(1 - TIME), 0]))
    >>> str(run.status), round(run.event_time, 3)
    ('non-finite', 1.0)
    """
    from .validation import check_choice, check_final_time, check_instance, check_scalar, check_time_grid
    from .validation import check_tolerance as _tolerance

    where = "simulate"
    check_instance(system, "system", where=where, types=DriftlessSystem, expected="a DriftlessSystem")
    solver = check_choice(solver, "solver", where=where, choices=SOLVERS)
    t_final = check_final_time(t_final, where=where)
    event_margin = _tolerance(event_margin, "event_margin", where=where)
    rtol = _tolerance(rtol, "rtol", where=where)
    atol = _tolerance(atol, "atol", where=where)
    max_step = check_scalar(max_step, "max_step", where=where, finite=False, positive=True)
    if max_steps is not None:
        from .validation import check_integer

        max_steps = check_integer(max_steps, "max_steps", where=where, minimum=1)
    from .validation import check_array

    names = system.state_names
    q0 = check_array(initial_state, "initial_state", where=where, shape=(system.n,), labels=names)
    q0 = system.check_configuration(q0, parameters=parameters)
    if timepts is None:
        timepts = np.linspace(0.0, t_final, 401)
    timepts = check_time_grid(timepts, "timepts", where=where, start=0.0, stop=t_final)
    symbolic = isinstance(inputs, sp.MatrixBase)
    if symbolic or not callable(inputs):
        if solver != "scipy":
            return _simulate_compiled(
                system, q0, t_final, inputs, timepts, rtol, atol, max_step, event_margin, parameters,
                max_steps,
            )
        if symbolic:
            inputs = _lambdified_inputs(system, inputs, parameters)
    elif solver == "compiled":
        expected = "'auto' or 'scipy' for inputs given by a Python callable"
        raise ArgumentError(where, "solver", expected, solver)
    law = _input_law(inputs, system.m)

    from .validation import check_returned

    def applied(t, q):
        """The law's value at (t, q), checked (cheaply when it is good): its argument is ``inputs``."""
        value = law(t, q)
        v = np.asarray(value)
        if v.shape == (system.m,) and v.dtype.kind in "fiu" and np.isfinite(v).all():
            return v.astype(float, copy=False)
        return check_returned(value, f"inputs(t = {t:.6g}, q)", where=where, shape=(system.m,))

    applied(0.0, q0)  # a law that returns nonsense is refused before any integration

    def velocity(t, q):
        try:
            return system.rhs(q, applied(t, q), parameters=parameters)
        except SingularConfigurationError as error:
            raise _Stop(t, error) from error

    events = []
    compiled = system._singular_compiled
    if compiled is not None:
        d0 = compiled(system._with_parameters(q0, parameters))[:, 0]
        close = np.abs(d0) <= event_margin
        if np.any(close):
            k = int(np.argmax(close))
            sing = system.singularities[k]
            raise SingularConfigurationError(
                f"{system.name}: the initial state is within the event margin {event_margin:g} of the "
                f"singular set {sing.description} ({sp.sstr(sing.expression)} = {d0[k]:.3g}); start further "
                "away or lower event_margin",
                states=sing.states,
                reason=sing.description,
            )
        for k, side in enumerate(np.sign(d0)):
            # d(q) keeps the sign it has at q0 until the run meets the singular set; a
            # signed threshold cannot be stepped over the way |d| - margin can.

            def event(t, q, k=k, side=side):
                d = compiled(system._with_parameters(np.asarray(q), parameters))[k, 0]
                return d - side * event_margin

            event.terminal = True
            event.direction = -side  # only approaching the singular set stops the run
            events.append(event)

    status, message = "completed", f"completed the horizon of {t_final:g} s"
    try:
        sol = solve_ivp(
            velocity,
            (0.0, t_final),
            q0,
            method="DOP853",
            t_eval=timepts,
            events=events or None,
            rtol=rtol,
            atol=atol,
            max_step=max_step,
            dense_output=True,
        )
    except _Stop as stop:  # a trial step reached the singular set before an event fired
        raise SingularConfigurationError(
            f"stopped near t = {stop.time:.5g} s: {stop.error}",
            states=stop.error.states,
            reason=stop.error.reason,
            time=stop.time,
        ) from stop.error
    if not sol.success:
        raise RuntimeError(f"{system.name}: integration failed: {sol.message}")
    time, states = sol.t, sol.y.T
    if sol.status == 1:
        k = next(i for i, te in enumerate(sol.t_events) if len(te))
        t_stop = float(sol.t_events[k][0])
        sing = system.singularities[k]
        status = "singular"
        message = (
            f"stopped at t = {t_stop:.5g} s: the vector fields are undefined where "
            f"{sing.description} (|{sp.sstr(sing.expression)}| reached {event_margin:g})"
        )
        time = np.append(time[time < t_stop], t_stop)
        states = np.vstack([states[: len(time) - 1], sol.y_events[k][0]])
    controls = np.array([applied(t, q) for t, q in zip(time, states)], dtype=float)
    controls = controls.reshape(len(time), system.m)
    return SimulationResult(
        time=time,
        states=states,
        inputs=controls,
        status=Status(status),
        message=message,
        event_time=float(time[-1]) if status != "completed" else None,
        state_names=system.state_names,
        input_names=tuple(system.inputs),
        system=system,
    )


def _lambdified_inputs(system: DriftlessSystem, inputs: sp.MatrixBase, parameters: Mapping | None):
    from .sim.open_loop import compiled_open_loop
    from .trajectories import TIME

    compiled_open_loop(system, inputs)  # validates the column
    values = system.parameter_vector(parameters, where="simulate")
    f = sp.lambdify((TIME, *system.states, *system.parameters), list(inputs), modules="numpy")
    return lambda t, q: np.array(f(t, *q, *values), dtype=float)


def _simulate_compiled(
    system, q0, t_final, inputs, timepts, rtol, atol, max_step, event_margin, parameters, max_steps
) -> SimulationResult:
    from .sim import dop853
    from .sim.closed_loop_run import DEFAULT_MAX_STEPS
    from .sim.open_loop import compiled_open_loop

    symbolic = isinstance(inputs, sp.MatrixBase)
    loop = compiled_open_loop(system, inputs if symbolic else None)
    values = system.parameter_vector(parameters, where="simulate")
    if symbolic:
        p = values
    else:
        from .validation import check_array

        v = check_array(inputs, "inputs", where="simulate", shape=(system.m,), labels=tuple(system.inputs))
        p = np.concatenate([v, values])
    p = np.ascontiguousarray(p, dtype=float)
    max_steps = DEFAULT_MAX_STEPS if max_steps is None else int(max_steps)
    sides = np.ones(max(loop.n_events, 1))
    if loop.n_events:
        d0 = np.empty(loop.n_events)
        loop.events(0.0, q0, p, d0)
        close = ~(np.abs(d0) > event_margin)
        if np.any(close):
            k = int(np.argmax(close))
            sing = system.singularities[k]
            raise SingularConfigurationError(
                f"{system.name}: the initial state is within the event margin {event_margin:g} of the "
                f"singular set {sing.description} ({loop.event_expressions[k]} = {d0[k]:.3g}); start further "
                "away or lower event_margin",
                states=sing.states,
                reason=sing.description,
            )
        sides = np.sign(d0)
    y_out = np.empty((len(timepts), system.n))
    y_stop = np.empty(system.n)
    q0 = np.ascontiguousarray(q0, dtype=float)
    code, n_out, t_stop, event, _ = dop853.integrate(
        loop.rhs, loop.events, loop.n_events, q0, p, 0.0, t_final, np.ascontiguousarray(timepts), float(rtol),
        float(atol), float(max_step), 0.0, np.ascontiguousarray(sides, dtype=float), float(event_margin),
        np.inf, max_steps, y_out, y_stop,
    )  # fmt: skip
    time, states = timepts[:n_out], y_out[:n_out]
    if code != dop853.COMPLETED and (n_out == 0 or t_stop > time[-1]):
        time = np.append(time, t_stop)
        states = np.vstack([states, y_stop])
    state = ", ".join(f"{n} = {x:.6g}" for n, x in zip(system.state_names, y_stop))
    if code == dop853.COMPLETED:
        status, message = Status.COMPLETED, f"completed the horizon of {t_final:g} s"
    elif code == dop853.EVENT:
        status = Status.SINGULAR
        message = (
            f"stopped at t = {t_stop:.5g} s: the vector fields are undefined where "
            f"{loop.event_descriptions[event]} (|{loop.event_expressions[event]}| reached {event_margin:g})"
        )
    elif code == dop853.NONFINITE:
        status = Status.NONFINITE
        message = f"stopped at t = {t_stop:.5g} s: the derivative is not finite (NaN or inf) near ({state})"
    elif code == dop853.STEP_LIMIT:
        status = Status.STEP_LIMIT
        message = f"stopped at t = {t_stop:.5g} s after {max_steps} steps (the step limit)"
    else:
        status = Status.DIVERGED
        message = f"diverged: the step size fell below round-off at t = {t_stop:.5g} s near ({state})"
    controls = np.empty((len(time), system.m))
    if len(time) and np.all(np.isfinite(states)):
        time, states = np.ascontiguousarray(time), np.ascontiguousarray(states)
        dop853.evaluate_along(loop.observe, time, states, p, controls)
    else:
        controls[:] = np.nan
    return SimulationResult(
        time=time,
        states=states,
        inputs=controls,
        status=status,
        message=message,
        event_time=None if code == dop853.COMPLETED else float(t_stop),
        state_names=system.state_names,
        input_names=tuple(system.inputs),
        system=system,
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

    ``duration`` may be negative (flow backwards).

    Examples
    --------
    >>> import numpy as np
    >>> from nonholonomic.models import unicycle
    >>> flow(unicycle(), [0.0, 0.0, 0.0], [1.0, 0.0], 2.0)
    array([2., 0., 0.])
    """
    from .validation import check_array, check_instance, check_scalar, check_tolerance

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
    convention of seed eq. (2.10).  ``i`` and ``j`` are 0-based field indices.

    Examples
    --------
    >>> import numpy as np
    >>> from nonholonomic.models import unicycle
    >>> d = bracket_motion(unicycle(), 0, 1, 1e-2, [0.0, 0.0, 0.0])
    >>> np.round(d / 1e-4, 3)  # close to [g1, g2](0) = (0, -1, 0)
    array([ 0.005, -1.   ,  0.   ])
    """
    from .errors import ArgumentIndexError
    from .validation import check_bool, check_instance, check_integer, check_scalar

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
