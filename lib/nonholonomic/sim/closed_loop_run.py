"""Running compiled closed loops: one run or a batch, and turning the integrator's output into results."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..control.trajectories import signal_block
from ..core.singularity import START_HINT as _START_HINT
from ..core.singularity import Condition, start_sides
from .closed_loop_kernels import N_OBSERVATIONS, OBSERVATION_SLICES, CompiledClosedLoop
from .result import BatchResult, ClosedLoopResult, Status

__all__ = ["DEFAULT_MAX_STEPS", "StepControl", "run_batch", "run_one", "status_and_message"]

#: Accepted plus rejected steps after which a run is stopped as a runaway.
DEFAULT_MAX_STEPS = 2_000_000
#: Margins (cos psi, cos theta, 1 + trace R) below this make q or v unavailable in a result.
_DOMAIN_TOLERANCE = 1e-6


@dataclass(frozen=True)
class StepControl:
    """How the compiled DOP853 runs: tolerances, event margin, divergence bound and step limits.

    Parameters
    ----------
    rtol, atol : float
        Relative and absolute error tolerances.
    margin : float
        The event margin: a run stops where a singular quantity comes this close to zero.
    bound : float
        A run whose state exceeds this in magnitude is stopped as diverged.
    max_steps : int
        Accepted plus rejected steps after which a run is stopped as a runaway.
    max_step : float, optional
        The longest step (default no limit).

    Examples
    --------
    >>> StepControl(rtol=1e-8, atol=1e-10, margin=1e-3, bound=1e6, max_steps=1000).max_step
    inf
    """

    rtol: float
    atol: float
    margin: float
    bound: float
    max_steps: int
    max_step: float = np.inf


def wrap_angles(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-pi, pi].

    Parameters
    ----------
    a : array_like
        Angles in radians.

    Returns
    -------
    numpy.ndarray
        Shaped like ``a``; ``-pi`` becomes ``pi``.

    Examples
    --------
    >>> import numpy as np
    >>> wrap_angles(np.array([np.pi, -np.pi, 3 * np.pi / 2])).round(6)
    array([ 3.141593,  3.141593, -1.570796])
    """
    wrapped = np.mod(np.asarray(a, dtype=float) + np.pi, 2 * np.pi) - np.pi
    return np.where(wrapped == -np.pi, np.pi, wrapped)


def status_and_message(
    code: int,
    t_stop: float,
    event: int,
    loop: CompiledClosedLoop,
    t_final: float,
    *,
    bound: float,
    max_steps: int,
    y_stop: np.ndarray,
) -> tuple[Status, str]:
    """The :class:`Status` and message of an integrator return code.

    Parameters
    ----------
    code : int
        The integrator's return code (``dop853.COMPLETED``, ``EVENT``, ``DIVERGED``, ``NONFINITE``,
        ``STEP_LIMIT`` or ``TOO_SMALL``).
    t_stop : float
        When the integration ended.
    event : int
        Which event stopped it (for ``EVENT``).
    loop : CompiledClosedLoop
        Gives the events' descriptions and kinds and the state names.
    t_final : float
        The horizon.
    bound : float
        The divergence bound, for the message.
    max_steps : int
        The step limit, for the message.
    y_stop : (n,) array
        The state where it ended, quoted for a non-finite derivative or a vanishing step.

    Examples
    --------
    >>> import nonholonomic as nh
    >>> from nonholonomic.sim import dop853
    >>> from nonholonomic.sim.closed_loop_kernels import compiled_closed_loop
    >>> loop = compiled_closed_loop(nh.controllers.DynamicExtension(), nh.sim.ORIGINAL, None)
    >>> y = [1.0, 2.0, 3.0, 0.0, 0.0, 0.5, 1.0, 0.0]  # q, then the compensator (zeta1, zeta2)
    >>> status_and_message(dop853.COMPLETED, 1.0, -1, loop, 1.0, bound=1e6, max_steps=10, y_stop=y)
    (<Status.COMPLETED: 'completed'>, 'completed the horizon of 1 s')
    >>> status_and_message(dop853.EVENT, 0.25, 3, loop, 1.0, bound=1e6, max_steps=10, y_stop=y)[1]
    'stopped at t = 0.25 s: zeta1 = 0 (the decoupling matrix is singular)'
    >>> status_and_message(dop853.DIVERGED, 0.25, -1, loop, 1.0, bound=1e6, max_steps=10, y_stop=y)
    (<Status.DIVERGED: 'diverged'>, 'diverged: |state| reached 1e+06 at t = 0.25 s')
    """
    from . import dop853

    if code == dop853.COMPLETED:
        return Status.COMPLETED, f"completed the horizon of {t_final:g} s"
    if code == dop853.EVENT:
        kind = loop.event_kinds[event]
        status = Status.REFERENCE_STOPPED if kind == "reference" else Status.SINGULAR
        return status, f"stopped at t = {t_stop:.5g} s: {loop.event_descriptions[event]}"
    if code == dop853.DIVERGED:
        return Status.DIVERGED, f"diverged: |state| reached {bound:g} at t = {t_stop:.5g} s"
    state = ", ".join(f"{n} = {v:.6g}" for n, v in zip(loop.state_names, y_stop))
    if code == dop853.NONFINITE:
        return Status.NONFINITE, (
            f"stopped at t = {t_stop:.5g} s: the closed-loop derivative is not finite (NaN or inf) "
            f"at or just after the state ({state}); check the parameters and gains"
        )
    if code == dop853.STEP_LIMIT:
        return Status.STEP_LIMIT, (
            f"stopped at t = {t_stop:.5g} s after {max_steps} steps (the step limit; raise max_steps "
            "if the run is meant to be this long)"
        )
    return Status.DIVERGED, (
        f"diverged: the step size fell below round-off at t = {t_stop:.5g} s (finite-time escape or "
        f"extreme stiffness) at the state ({state})"
    )


def _evaluate_rows(kernel, Y: np.ndarray, P: np.ndarray, out: np.ndarray) -> None:
    """``out[r] = kernel(0, Y[r], P[r])``: directly for a few rows (a thread pool costs milliseconds).

    The kernels take C-contiguous rows, whatever order the caller's arrays are in.
    """
    Y, P = np.ascontiguousarray(Y), np.ascontiguousarray(P)
    if Y.shape[0] <= 256:
        for r in range(Y.shape[0]):
            kernel(0.0, Y[r], P[r], out[r])
        return
    from . import dop853_batch

    dop853_batch.evaluate_rows(kernel, 0.0, Y, P, out)


def _sides(loop: CompiledClosedLoop, s0: np.ndarray, P: np.ndarray, margin: float) -> np.ndarray:
    """Signs of the singular quantities at the start; refuse a start within the margin."""
    N = s0.shape[0]
    if loop.n_events == 0:
        return np.ones((N, 1))
    values = np.empty((N, loop.n_events))
    _evaluate_rows(loop.events, s0, P, values)
    conditions = [Condition(d, d.split(" = ")[0]) for d in loop.event_descriptions]
    sides = start_sides(
        values if N > 1 else values[0], conditions, margin, owner="closed loop", hint=_START_HINT
    )
    return np.ascontiguousarray(np.atleast_2d(sides))


def initial_signals(loop: CompiledClosedLoop, P: np.ndarray) -> np.ndarray:
    """The 22 reference signals at t = 0 for each row of P (for the compensators' initial states)."""
    N = P.shape[0]
    out = np.empty((N, OBSERVATION_SLICES["signals"].stop - OBSERVATION_SLICES["signals"].start))
    _evaluate_rows(loop.signals, np.zeros((N, loop.n)), P, out)
    return out


def reference_signals(loop: CompiledClosedLoop, p: np.ndarray):
    """``t -> (len(t), 22)``: the reference signals of the compiled loop's observe kernel (no sympy)."""
    from . import dop853

    p = np.ascontiguousarray(p, dtype=float)
    width = OBSERVATION_SLICES["signals"].stop - OBSERVATION_SLICES["signals"].start

    def evaluate(t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty((t.size, width))
        dop853.evaluate_along(loop.signals, np.ascontiguousarray(t), np.zeros((t.size, loop.n)), p, out)
        return out

    return evaluate


def _observations(loop: CompiledClosedLoop, time: np.ndarray, states: np.ndarray, p: np.ndarray) -> dict:
    from . import dop853

    out = np.empty((len(time), N_OBSERVATIONS))
    dop853.evaluate_along(
        loop.observe, np.ascontiguousarray(time), np.ascontiguousarray(states), np.ascontiguousarray(p), out
    )
    return {name: out[:, s] for name, s in OBSERVATION_SLICES.items()}


def run_one(
    loop: CompiledClosedLoop,
    controller,
    plant,
    s0: np.ndarray,
    p: np.ndarray,
    t_final: float,
    timepts: np.ndarray,
    *,
    has_reference: bool,
    control: StepControl,
) -> ClosedLoopResult:
    """Integrate one closed-loop run with the compiled DOP853 and assemble its result.

    Parameters
    ----------
    loop : CompiledClosedLoop
        The compiled closed loop.
    controller : Controller
        The law (kept in the result).
    plant : Plant
        The plant the loop was compiled for.
    s0 : (n,) array
        The initial closed-loop state (plant, then compensator).
    p : (n_p,) array
        The kernels' parameters (:meth:`CompiledClosedLoop.parameter_vector`).
    t_final : float
        The horizon in seconds.
    timepts : (T,) array
        Increasing output times in ``[0, t_final]``.
    has_reference : bool
        Whether the loop tracks a reference (else errors are taken from the origin).
    control : StepControl
        The integrator's tolerances, event margin (a start within it is refused), divergence bound and
        step limits.

    Returns
    -------
    ClosedLoopResult
        A run that stops early ends with the stop time and state.

    Examples
    --------
    Scenario A on the chained plant, as :func:`~nonholonomic.sim.closed_loop.simulate_closed_loop` runs it:

    >>> import numpy as np
    >>> import nonholonomic as nh
    >>> from nonholonomic.sim.closed_loop_kernels import compiled_closed_loop
    >>> a = nh.scenarios.scenario_a()
    >>> loop = compiled_closed_loop(a.controller, nh.sim.CHAINED, a.reference)
    >>> p = loop.parameter_vector(a.controller, a.reference, a.reference_parameters)
    >>> control = StepControl(rtol=1e-8, atol=1e-10, margin=1e-6, bound=1e6, max_steps=DEFAULT_MAX_STEPS)
    >>> run = run_one(loop, a.controller, nh.sim.CHAINED, np.array(a.initial_state), p, 1.0,
    ...               np.array([0.0, 0.5, 1.0]), has_reference=True, control=control)
    >>> run.message, np.linalg.norm(run.chained_error, axis=1).round(3)
    ('completed the horizon of 1 s', array([3.   , 2.93 , 2.624]))
    """
    from . import dop853

    s0 = np.ascontiguousarray(s0, dtype=float)
    c = control
    sides = _sides(loop, s0[None, :], p[None, :], c.margin)[0]
    y_out = np.empty((len(timepts), loop.n))
    y_stop = np.empty(loop.n)
    code, n_out, t_stop, event, _ = dop853.integrate(
        loop.rhs,
        loop.events,
        loop.n_events,
        s0,
        p,
        0.0,
        float(t_final),
        timepts,
        c.rtol,
        c.atol,
        c.max_step,
        0.0,
        np.ascontiguousarray(sides, dtype=float),
        c.margin,
        c.bound,
        c.max_steps,
        y_out,
        y_stop,
    )
    time, states = timepts[:n_out], y_out[:n_out]
    if code != dop853.COMPLETED and (n_out == 0 or t_stop > time[-1]):
        time = np.append(time, t_stop)
        states = np.vstack([states, y_stop])
    status, message = status_and_message(
        code, t_stop, event, loop, t_final, bound=c.bound, max_steps=c.max_steps, y_stop=y_stop
    )
    return assemble(loop, controller, plant, time, states, p, status, message, has_reference=has_reference,
                    event_time=None if code == dop853.COMPLETED else float(t_stop))


def assemble(
    loop: CompiledClosedLoop,
    controller,
    plant,
    time: np.ndarray,
    states: np.ndarray,
    p: np.ndarray,
    status: Status,
    message: str,
    *,
    has_reference: bool,
    event_time: float | None,
) -> ClosedLoopResult:
    """A :class:`ClosedLoopResult` from output times and states (all outputs from the observe kernel)."""
    finite = np.all(np.isfinite(states))
    if finite and len(time):
        obs = _observations(loop, time, states, p)
    else:  # keep NaN out of the kernels; report what is known
        obs = {name: np.full((len(time), s.stop - s.start), np.nan) for name, s in OBSERVATION_SLICES.items()}
    x, u, signals = obs["chained_state"], obs["chained_input"], obs["signals"]
    inside = bool(np.all(obs["domain"] > _DOMAIN_TOLERANCE))
    q = v = None
    if plant.key == "original":
        q = states[:, :6].copy()
        v = obs["original_input"] if inside else None
    elif inside:
        q = obs["original_state"].copy()
        q[:, 3] = wrap_angles(q[:, 3])
        v = obs["original_input"]
    xd = ud = qd = vd = None
    if has_reference:
        xd, ud = signal_block(signals, "xd"), signal_block(signals, "ud")
        if bool(np.all(obs["reference_domain"] > _DOMAIN_TOLERANCE)):
            qd = obs["reference_original_state"].copy()
            qd[:, 3] = wrap_angles(qd[:, 3])
            vd = obs["reference_original_input"]
    return closed_loop_result(
        time=time, states=states, status=status, message=message, event_time=event_time,
        state_names=loop.state_names, plant_key=plant.key, controller=controller, x=x, u=u, q=q, v=v,
        xd=xd, ud=ud, qd=qd, vd=vd, zd=signal_block(signals, "zd"), has_compensator=loop.n > loop.n_plant,
        has_reference=has_reference,
    )  # fmt: skip


def closed_loop_result(
    *, time, states, status, message, event_time, state_names, plant_key, controller, x, u, q, v, xd, ud, qd,
    vd, zd, has_compensator: bool, has_reference: bool,
) -> ClosedLoopResult:  # fmt: skip
    """One :class:`ClosedLoopResult` from the signals of a run, whichever path integrated it.

    The errors are formed here once: ``x - x_d`` (chained), ``q - q_d`` with the angles wrapped (original,
    when both are known; ``q`` itself without a reference) and ``z - z_d`` (outputs, for a compensator).

    Parameters
    ----------
    time, states : numpy.ndarray
        Output times and closed-loop states.
    status, message, event_time
        How the run ended.
    state_names : tuple of str
        The closed loop's states.
    plant_key : str
        ``"chained"``, ``"original"`` or ``"power"``.
    controller : Controller
        The law.
    x, u : numpy.ndarray
        Chained state and input along the run.
    q, v : numpy.ndarray or None
        Original state and input (None where unknown).
    xd, ud, qd, vd : numpy.ndarray or None
        The reference in both coordinates (None without one, or where unknown).
    zd : numpy.ndarray
        The reference outputs (used with a compensator).
    has_compensator, has_reference : bool
        Whether the law has a compensator state, and whether the run tracks a reference.

    Returns
    -------
    ClosedLoopResult

    Examples
    --------
    >>> import numpy as np
    >>> x = np.ones((2, 6)); u = np.zeros((2, 4))
    >>> r = closed_loop_result(time=np.arange(2.0), states=x, status=Status.COMPLETED, message="",
    ...     event_time=None, state_names=tuple("abcdef"), plant_key="chained", controller=None, x=x, u=u,
    ...     q=None, v=None, xd=None, ud=None, qd=None, vd=None, zd=np.zeros((2, 4)), has_compensator=False,
    ...     has_reference=False)
    >>> r.chained_error[0].tolist(), r.original_error
    ([1.0, 1.0, 1.0, 1.0, 1.0, 1.0], None)
    """
    chained_error = x - (xd if xd is not None else 0.0)
    original_error = None
    if q is not None and (qd is not None or not has_reference):
        original_error = q - (qd if qd is not None else 0.0)
        original_error[:, 3:] = wrap_angles(original_error[:, 3:])
    output_error = x[:, [0, 2, 4, 5]] - zd if has_compensator and has_reference else None
    original = plant_key == "original"
    return ClosedLoopResult(
        time=time, states=states, inputs=v if original and v is not None else u, status=status,
        message=message, event_time=event_time, state_names=state_names,
        input_names=("v", "wx", "wy", "wz") if original else ("u1", "u2", "u3", "u4"),
        controller=controller, plant=plant_key, chained_states=x, chained_inputs=u, original_states=q,
        original_inputs=v, reference_chained_states=xd, reference_chained_inputs=ud,
        reference_original_states=qd, reference_original_inputs=vd, chained_error=chained_error,
        original_error=original_error, output_error=output_error,
    )  # fmt: skip


def run_batch(
    loop: CompiledClosedLoop,
    S0: np.ndarray,
    P: np.ndarray,
    t_final: float,
    timepts: np.ndarray,
    *,
    has_reference: bool,
    control: StepControl,
    outputs: bool = True,
    lanes: int | None = None,
) -> BatchResult:
    """Integrate every row of ``S0`` (parameters ``P[row]``) in parallel; one row's failure is its own.

    With ``lanes > 1`` rows are advanced in lockstep groups of that many (:mod:`.dop853_lanes`); rows that
    stop early (events, divergence, non-finite, step limit) are integrated again alone, so their status,
    message and stop time are exactly the one-row integrator's.  ``lanes=1`` integrates every row alone.

    Parameters
    ----------
    loop : CompiledClosedLoop
        The compiled closed loop.
    S0 : (N, n) array
        One initial closed-loop state per row.
    P : (N, n_p) array
        One parameter vector per row (gains and reference parameters may differ).
    t_final : float
        The horizon in seconds.
    timepts : (T,) array
        Output times common to all rows.
    has_reference : bool
        Whether the loop tracks a reference.
    control : StepControl
        As for :func:`run_one`.
    outputs : bool, default True
        Also compute the chained error and inputs at the output times.
    lanes : int, optional
        Rows per lockstep group (default ``dop853_lanes.DEFAULT_LANES``; 1: every row alone).

    Returns
    -------
    BatchResult

    Examples
    --------
    A bound of 3.5 stops the first row (it starts 3 away from the reference); the second, started on the
    reference, completes:

    >>> import numpy as np
    >>> import nonholonomic as nh
    >>> from nonholonomic.sim.closed_loop_kernels import compiled_closed_loop
    >>> a = nh.scenarios.scenario_a()
    >>> loop = compiled_closed_loop(a.controller, nh.sim.CHAINED, a.reference)
    >>> P = np.tile(loop.parameter_vector(a.controller, a.reference, None), (2, 1))  # one row per run
    >>> S0 = np.array([a.initial_state, [0.0, np.pi, 0.0, 0.0, 1.0, 0.0]])
    >>> control = StepControl(rtol=1e-8, atol=1e-10, margin=1e-6, bound=3.5, max_steps=DEFAULT_MAX_STEPS)
    >>> batch = run_batch(loop, S0, P, 1.0, np.array([0.0, 0.5, 1.0]), has_reference=True, control=control)
    >>> [str(s) for s in batch.status], batch.stop_reason[0]
    (['diverged', 'completed'], '|state| reached 3.5 at t = 0.84769 s')
    """
    from . import dop853_lanes

    lanes = dop853_lanes.DEFAULT_LANES if lanes is None else int(lanes)
    S0 = np.ascontiguousarray(S0, dtype=float)
    P = np.ascontiguousarray(P, dtype=float)
    sides = _sides(loop, S0, P, control.margin)
    out = _RowOutputs.empty(*S0.shape, len(timepts))
    rows = np.arange(S0.shape[0])
    if lanes > 1 and rows.size > 1:
        rows = _integrate_lanes(loop, S0, P, sides, float(t_final), timepts, control, lanes, out)
    if rows.size:
        _integrate_alone(loop, S0, P, sides, float(t_final), timepts, control, rows, out)
    status, message, reason, stop_time = _row_statuses(loop, out, t_final, control)
    error = inputs = None
    if outputs:
        error, inputs = _batch_observations(loop, out.Y, P, timepts, has_reference)
    return BatchResult(
        time=timepts,
        states=out.Y,
        status=status,
        stop_time=stop_time,
        chained_error=error,
        state_names=loop.state_names,
        chained_inputs=inputs,
        stop_reason=reason,
        message=message,
        inputs=inputs,
        input_names=("u1", "u2", "u3", "u4"),
        extras={"steps": out.steps},
    )


@dataclass
class _RowOutputs:
    """What the batch integrators write per row, in their argument order."""

    Y: np.ndarray  # (N, T, n) states at the output times
    Y_stop: np.ndarray  # (N, n) the state where the row ended
    code: np.ndarray  # (N,) status codes of dop853
    n_out: np.ndarray  # (N,) output times reached
    t_stop: np.ndarray  # (N,) when the row ended
    event: np.ndarray  # (N,) the event that stopped it (-1: none)
    steps: np.ndarray  # (N,) attempted steps

    @classmethod
    def empty(cls, N: int, n: int, T: int) -> _RowOutputs:
        """Unset arrays for N rows of n states and T output times."""
        integers = (np.empty(N, dtype=np.int64) for _ in range(4))
        code, n_out, event, steps = integers
        return cls(np.empty((N, T, n)), np.empty((N, n)), code, n_out, np.empty(N), event, steps)

    def arrays(self) -> tuple:
        """The arrays, in the integrators' order."""
        return self.Y, self.Y_stop, self.code, self.n_out, self.t_stop, self.event, self.steps


def _integrate_lanes(loop, S0, P, sides, t_final, timepts, c: StepControl, lanes: int, out) -> np.ndarray:
    """All rows in lockstep groups of ``lanes``; returns the rows left to the one-row integrator."""
    from . import dop853_lanes

    redo = np.zeros(S0.shape[0], dtype=np.bool_)
    shared = bool(np.all(P == P[0]))
    dop853_lanes.integrate_lanes(
        loop.rhs_lanes, loop.rhs, loop.events, loop.n_events, S0, P, shared, lanes, 0.0, t_final, timepts,
        c.rtol, c.atol, c.max_step, 0.0, sides, c.margin, c.bound, c.max_steps, *out.arrays(), redo,
    )  # fmt: skip
    return np.flatnonzero(redo)


def _integrate_alone(loop, S0, P, sides, t_final, timepts, c: StepControl, rows, out: _RowOutputs) -> None:
    """``rows`` integrated each on its own (:func:`~nonholonomic.sim.dop853_batch.integrate_batch`)."""
    from . import dop853_batch

    part = _RowOutputs.empty(rows.size, S0.shape[1], len(timepts))
    S0_r, P_r, sides_r = (np.ascontiguousarray(a[rows]) for a in (S0, P, sides))
    dop853_batch.integrate_batch(
        loop.rhs, loop.events, loop.n_events, S0_r, P_r, 0.0, t_final, timepts, c.rtol, c.atol, c.max_step,
        0.0, sides_r, c.margin, c.bound, c.max_steps, *part.arrays(),
    )  # fmt: skip
    for whole, piece in zip(out.arrays(), part.arrays()):
        whole[rows] = piece


def _row_statuses(loop, out: _RowOutputs, t_final: float, c: StepControl) -> tuple:
    """``(status, message, reason, stop_time)`` per row; a row that stopped early keeps its last state at
    the output times after its stop."""
    from . import dop853

    N, T = out.Y.shape[:2]
    status, message, reason = (np.empty(N, dtype=object) for _ in range(3))
    stop_time = np.full(N, np.nan)
    completed = out.code == dop853.COMPLETED
    if completed.any():  # one status and message for all completed rows
        first = int(np.flatnonzero(completed)[0])
        done = status_and_message(
            dop853.COMPLETED, float(out.t_stop[first]), -1, loop, t_final,
            bound=c.bound, max_steps=c.max_steps, y_stop=out.Y_stop[first],
        )  # fmt: skip
        for row in np.flatnonzero(completed):
            status[row], message[row], reason[row] = done[0], done[1], ""
    for row in np.flatnonzero(~completed):
        if out.n_out[row] < T:  # frozen at the state where the run ended
            out.Y[row, out.n_out[row] :] = out.Y_stop[row]
        status[row], message[row] = status_and_message(
            int(out.code[row]), float(out.t_stop[row]), int(out.event[row]), loop, t_final,
            bound=c.bound, max_steps=c.max_steps, y_stop=out.Y_stop[row],
        )  # fmt: skip
        stop_time[row] = out.t_stop[row]  # only rows that stopped early come here
        is_event = out.code[row] == dop853.EVENT
        reason[row] = loop.event_descriptions[out.event[row]] if is_event else message[row].split(": ", 1)[-1]
    return status, message, reason, stop_time


def _batch_observations(loop, Y, P, timepts, has_reference: bool) -> tuple:
    """``(chained_error, chained_inputs)`` of every row at the output times (NaN for a non-finite row)."""
    from . import dop853_batch

    N, T = Y.shape[:2]
    columns = np.arange(16, dtype=np.int64)  # batch_outputs: chained state, chained input, x_d
    values = np.empty((N, T, len(columns)))
    finite_rows = np.all(np.isfinite(Y.reshape(N, -1)), axis=1)
    Yf = Y if finite_rows.all() else np.ascontiguousarray(np.where(finite_rows[:, None, None], Y, 0.0))
    dop853_batch.observe_rows(loop.batch_outputs, len(columns), timepts, Yf, P, columns, values)
    values[~finite_rows] = np.nan
    x, inputs, xd = values[..., 0:6], values[..., 6:10], values[..., 10:16]
    return (x - xd if has_reference else x), inputs


def parameter_rows(
    loop: CompiledClosedLoop,
    controllers: Sequence,
    reference,
    reference_parameters: Mapping | None,
    N: int,
) -> np.ndarray:
    """``P`` (N, n_p): per-row gains (one controller, or one per row) and reference parameters.

    ``reference_parameters`` maps names to a number or to N numbers (one per row).
    """
    if len(controllers) not in (1, N):
        raise ValueError(f"give one controller or one per row ({N}); got {len(controllers)}")
    keys = {repr(c.structure_key) for c in controllers}
    if len(keys) > 1:
        raise ValueError(
            "every controller of a batch must have the same structure (only gains may differ); got "
            + ", ".join(sorted(keys))
        )
    scalars = {}
    arrays = {}
    from ..core.validation import check_array

    for name, value in (reference_parameters or {}).items():
        a = check_array(value, f"reference_parameters[{name!r}]", where="simulate_batch", finite=False)
        if a.ndim == 0:
            scalars[name] = float(a)
        elif a.shape == (N,):
            arrays[name] = a
        else:
            from ..core.errors import ArgumentError

            raise ArgumentError(
                "simulate_batch", f"reference_parameters[{name!r}]", f"a number or {N} numbers (one per row)",
                received_text=f"shape {a.shape}",
            )  # fmt: skip
    where = "simulate_batch"
    base = [loop.parameter_vector(c, reference, scalars, where=where, finite=False) for c in controllers]
    P = np.array(base if len(base) == N else base * N, dtype=float)
    for name, values in arrays.items():
        loop.parameter_vector(controllers[0], reference, {name: 0.0, **scalars}, where="simulate_batch")
        j = loop.parameter_names.index(name)
        P[:, j] = values
    return np.ascontiguousarray(P)
