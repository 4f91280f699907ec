"""Seeded Monte-Carlo batches of a sampled-data closed loop under a :class:`Perturbation`.

:func:`monte_carlo` runs ``runs`` copies of one controller on one plant (each with its own noise sequence
and, if asked, its own random actuator gains), all compiled (:mod:`nonholonomic.sim.sampled`), on all
cores, or in chunks on any executor; it returns a :class:`SampledRuns` with the states and applied inputs
at the sample instants, the error norm, a status per run and the measures of
:mod:`nonholonomic.robustness.metrics`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..control.controllers.base import Controller
from ..sim.result import Status
from .metrics import METRICS, metrics
from .perturbation import NOMINAL, Perturbation

__all__ = ["ERRORS", "SampledRuns", "monte_carlo"]

#: What the error norm measures: the chained error ``x - x_d``; the AUV's error ``q - q_d`` (angles
#: wrapped; m and rad together); the position error ``|p - p_d|`` (m).
ERRORS = ("chained", "original", "position")

_WHERE = "monte_carlo"
#: Sampled states of one batch above this many numbers are refused (about 1.6 GB).
_MAX_NUMBERS = 200_000_000


@dataclass
class SampledRuns:
    """The runs of one Monte-Carlo batch, at the sample instants ``t_k = k h``.

    Attributes
    ----------
    time : (K + 1,) array
    states : (N, K + 1, n) array
        Plant then compensator states (frozen after a run stops).
    inputs : (N, K, 4) array
        The inputs applied over each interval (after gain error and saturation; zero after a stop).
    error : (N, K + 1) array
        The error norm (see :data:`ERRORS`).
    chained_error, original_error : (N, K + 1, 6) arrays
        ``x - x_d`` and ``q - q_d`` (angles wrapped).
    status : (N,) object array of Status
    message : (N,) object array of str
    stop_time : (N,) array
        NaN for completed runs.
    reference_original_states : (K + 1, 6) array
        The AUV's reference ``q_d`` at the samples (the origin for a point stabilizer).
    gains : (N, 4) array
        The actuator gains of each run.
    metrics : dict of (N,) arrays
        The measures of :data:`~nonholonomic.robustness.metrics.METRICS`; ``ultimate_bound``,
        ``time_to_epsilon`` and ``decay_rate`` are ``inf``, ``inf`` and NaN for runs that did not complete.
    perturbation : Perturbation
    error_kind : str
        What ``error`` measures (see :data:`ERRORS`).
    eps : float
        The level of ``time_to_epsilon``.
    state_names, input_names : tuple of str
    parameters : dict
        What was run (controller, plant, horizon, reference, perturbation), for reports.

    Examples
    --------
    >>> from nonholonomic.robustness import book_cases
    >>> runs = book_cases(["A"])["A"].run(runs=2, t_final=2.0)
    >>> runs.states.shape, runs.inputs.shape, runs.input_names
    ((2, 1001, 6), (2, 1000, 4), ('v', 'wx', 'wy', 'wz'))
    """

    time: np.ndarray
    states: np.ndarray
    inputs: np.ndarray
    error: np.ndarray
    chained_error: np.ndarray
    original_error: np.ndarray
    status: np.ndarray
    message: np.ndarray
    stop_time: np.ndarray
    gains: np.ndarray
    metrics: dict
    perturbation: Perturbation
    error_kind: str
    reference_original_states: np.ndarray | None
    eps: float
    state_names: tuple[str, ...] = ()
    input_names: tuple[str, ...] = ()
    parameters: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return self.states.shape[0]

    @property
    def completed(self) -> np.ndarray:
        return np.array([s == Status.COMPLETED for s in self.status], dtype=bool)

    def summary(self) -> dict:
        """Means over the completed runs of every measure, the completed fraction (JSON-ready: no inf).

        ``stop_reasons`` lists why the other runs stopped (the singular condition, divergence...).

        Examples
        --------
        >>> from nonholonomic.robustness import book_cases
        >>> s = book_cases(["A"])["A"].run(runs=2, t_final=2.0).summary()
        >>> s["runs"], s["completed_fraction"], s["stop_reasons"]
        (2, 1.0, [])

        A measure that is infinite for some completed run (``time_to_epsilon`` of a run that never gets
        within ``eps``) is reported as None, as is every measure when no run completed.
        """
        ok = self.completed
        out: dict = {"runs": len(self), "completed_fraction": float(np.mean(ok))}
        for name in METRICS:
            values = self.metrics[name][ok]
            finite = values[np.isfinite(values)]
            if name == "decay_rate":
                out[name] = float(np.mean(finite)) if finite.size else None
            else:
                out[name] = float(np.mean(values)) if values.size and finite.size == values.size else None
        out["ultimate_bound_max"] = float(np.max(self.metrics["ultimate_bound"][ok])) if ok.any() else None
        reasons = {str(m).split(": ", 1)[-1] for m, done in zip(self.message, ok) if not done}
        out["stop_reasons"] = sorted(reasons)
        return out


def _plant_rows(value, n_plant, names, runs):
    from ..core.errors import ArgumentError
    from ..core.validation import check_array

    S = np.atleast_2d(check_array(value, "initial_state", where=_WHERE, ndim=(1, 2)))
    if S.shape[1] != n_plant:
        expected = f"{n_plant} plant states ({', '.join(names)}), or rows of them"
        raise ArgumentError(_WHERE, "initial_state", expected, received_text=f"shape {np.shape(value)}")
    if S.shape[0] not in (1, runs) and runs != 1:
        raise ArgumentError(
            _WHERE, "initial_state", f"1 or runs = {runs} rows", received_text=f"{S.shape[0]} rows"
        )
    N = max(S.shape[0], runs)
    return np.array(np.broadcast_to(S, (N, n_plant)))


def _sides(loop, S: np.ndarray, margin: float) -> np.ndarray:
    """Signs of the plant's singular quantities at the start of each row; refuse a start within the margin."""
    from ..core.singularity import START_HINT as _START_HINT
    from ..core.singularity import Condition, start_sides

    N = S.shape[0]
    n_events = len(loop.plant_event_descriptions)
    if not n_events:
        return np.ones((N, 1))
    values = np.empty((N, n_events))
    pp = np.zeros(7)
    for r in range(N):
        loop.plant_events(0.0, np.ascontiguousarray(S[r]), pp, values[r])
    conditions = [Condition(d, d.split(" = ")[0]) for d in loop.plant_event_descriptions]
    sides = start_sides(values, conditions, margin, owner="the plant", hint=_START_HINT)
    return np.ascontiguousarray(sides)


def _run_rows(
    controller,
    plant,
    reference,
    S0,
    P,
    current,
    noise,
    gain,
    level,
    sides,
    h,
    delay,
    rtol,
    atol,
    margin,
    bound,
    max_steps,
) -> dict:
    """Integrate rows of a sampled batch (a module-level function: executors pickle it by name)."""
    from ..sim.plants import as_plant
    from ..sim.sampled import sampled_batch
    from ..sim.sampled_kernels import compiled_sampled_loop

    loop = compiled_sampled_loop(controller, as_plant(plant), reference)
    N, n = S0.shape
    K = noise.shape[1]
    out = {
        "Y": np.empty((N, K + 1, n)),
        "W": np.empty((N, K, 4)),
        "code": np.empty(N, dtype=np.int64),
        "done": np.empty(N, dtype=np.int64),
        "t_stop": np.empty(N),
        "event": np.empty(N, dtype=np.int64),
    }
    kernels = (
        loop.law, loop.law_events, len(loop.law_event_descriptions),
        loop.plant, loop.plant_events, len(loop.plant_event_descriptions), loop.n_plant, loop.n_plant,
    )  # fmt: skip
    held = np.concatenate([np.zeros((N, 4)), current], axis=1)  # the held input, then the current
    inputs = (_writeable(S0), _writeable(P), _writeable(held), 0, _writeable(noise), _writeable(gain))
    settings = (_writeable(level), float(h), int(delay), float(rtol), float(atol), _writeable(sides))
    limits = (float(margin), float(bound), int(max_steps))
    sampled_batch(*kernels, *inputs, *settings, *limits, *out.values())
    return out


def _writeable(a) -> np.ndarray:
    """``a`` as a C-contiguous, writeable float array (chunks of broadcast rows are read-only views)."""
    return np.require(a, dtype=float, requirements=["C", "W"])


def _status(loop, code: int, event: int, t_stop: float, t_final: float, bound: float, max_steps: int):
    from ..sim import dop853
    from ..sim.sampled import LAW_EVENT, LAW_NONFINITE

    if code == dop853.COMPLETED:
        return Status.COMPLETED, f"completed the horizon of {t_final:g} s"
    at = f"stopped at t = {t_stop:.5g} s"
    if code == LAW_EVENT:
        kind = loop.law_event_kinds[event]
        status = Status.REFERENCE_STOPPED if kind == "reference" else Status.SINGULAR
        return status, f"{at}: the law at the measurement: {loop.law_event_descriptions[event]}"
    if code == LAW_NONFINITE:
        return Status.NONFINITE, f"{at}: the law's input at the measurement is not finite"
    if code == dop853.EVENT:
        return Status.SINGULAR, f"{at}: {loop.plant_event_descriptions[event]}"
    if code == dop853.DIVERGED:
        return Status.DIVERGED, f"diverged: |state| reached {bound:g} at t = {t_stop:.5g} s"
    if code == dop853.NONFINITE:
        return Status.NONFINITE, f"{at}: the plant's derivative is not finite"
    if code == dop853.STEP_LIMIT:
        return Status.STEP_LIMIT, f"{at} after {max_steps} steps within one sample interval"
    return Status.DIVERGED, f"diverged: the step size fell below round-off at t = {t_stop:.5g} s"


def _wrap(a):
    wrapped = np.mod(a + np.pi, 2 * np.pi) - np.pi
    return np.where(wrapped == -np.pi, np.pi, wrapped)


def monte_carlo(
    controller: Controller,
    plant,
    initial_state: Sequence[float] | np.ndarray,
    t_final: float,
    *,
    perturbation: Perturbation = NOMINAL,
    runs: int = 1,
    seed: int = 0,
    reference=None,
    reference_parameters: Mapping | None = None,
    initial_compensator: Sequence[float] | None = None,
    error: str = "chained",
    eps: float = 1e-2,
    tail: float = 0.25,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    event_margin: float = 1e-3,
    divergence_bound: float = 1e6,
    max_steps: int = 100_000,
    executor=None,
    chunks: int | None = None,
) -> SampledRuns:
    """``runs`` seeded sampled-data runs of ``controller`` on ``plant`` under ``perturbation``.

    Parameters
    ----------
    controller : Controller
        Any controller of :mod:`nonholonomic.control.controllers`.
    plant : Plant or {"chained", "original", "power"}
    initial_state : (n,) or (N, n) array
        Plant state(s) at t = 0; one row is shared by every run.
    t_final : float
        Horizon (s), rounded to a whole number of sample periods ``K = round(t_final / h)``.
    perturbation : Perturbation
        Noise, saturation, current, gain errors, sample period and delay.
    runs : int
        Number of runs (noise sequences); with N initial states, 1 or N.
    seed : int
        Seed of the noise and of the random gains: the same seed gives the same runs, bit for bit, and
        the same *standard* noise sequences at every noise level (common random numbers).
    error : {"chained", "original", "position"}
        What the error norm and the measures use (see :data:`ERRORS`).
    eps, tail : float
        The level of ``time_to_epsilon`` and the final fraction of the horizon of the ultimate bound.
    reference : FlatReference, optional
        Required by the trackers.
    reference_parameters : mapping, optional
        Values of the reference's parameters.
    initial_compensator : array, optional
        The compensator's initial state (default: the controller's choice).
    rtol, atol : float
        Tolerances of the DOP853 between samples.
    event_margin : float
        A run stops where a singular quantity of the plant (or of the law, at the measurement) reaches it.
    divergence_bound : float
        A run stops as diverged where a state reaches this magnitude.
    max_steps : int
        Step limit of the integrator within one sample interval.
    executor : Executor or dask Client, optional
        Run the rows in chunks there (see :mod:`nonholonomic.sim.executors`); the results equal the
        in-process ones exactly.
    chunks : int, optional
        Number of chunks on the executor (default :func:`~nonholonomic.sim.executors.default_chunks`).

    Examples
    --------
    >>> from nonholonomic.book.scenarios import scenario_a
    >>> a = scenario_a(t_final=10.0)
    >>> noisy = monte_carlo(a.controller, "original", a.initial_state_for("original"), 10.0,
    ...                     reference=a.reference, reference_parameters=a.reference_parameters,
    ...                     perturbation=Perturbation(noise=0.01, period=0.02), runs=4, seed=1)
    >>> [str(s) for s in noisy.status]
    ['completed', 'completed', 'completed', 'completed']
    >>> ideal = monte_carlo(a.controller, "original", a.initial_state_for("original"), 10.0,
    ...                     reference=a.reference, reference_parameters=a.reference_parameters,
    ...                     perturbation=Perturbation(period=0.02))
    >>> bool(np.all(noisy.metrics["ultimate_bound"] > ideal.metrics["ultimate_bound"]))
    True
    """
    from ..core.validation import check_choice, check_instance, check_integer, check_scalar
    from ..sim.closed_loop import check_run, checked_plant
    from ..sim.executors import run_chunks

    plant = checked_plant(plant, _WHERE)
    t_final = check_run(
        _WHERE,
        controller,
        t_final,
        reference,
        reference_parameters,
        event_margin,
        rtol,
        atol,
        divergence_bound,
    )
    check_instance(perturbation, "perturbation", where=_WHERE, types=Perturbation)
    runs = check_integer(runs, "runs", where=_WHERE, minimum=1)
    seed = check_integer(seed, "seed", where=_WHERE, minimum=0)
    error = check_choice(error, "error", where=_WHERE, choices=ERRORS)
    eps = check_scalar(eps, "eps", where=_WHERE, positive=True)
    tail = check_scalar(tail, "tail", where=_WHERE, positive=True, high=1.0)
    max_steps = check_integer(max_steps, "max_steps", where=_WHERE, minimum=1)
    h, K = _samples(perturbation, t_final, plant)
    batch = _Batch(controller, plant, reference)
    S, P = batch.initial_rows(initial_state, runs, K, reference_parameters, initial_compensator, t_final)
    rows = {"S0": S, "P": P, **_random_rows(perturbation, seed, S.shape[0], K, batch.loop.n_plant)}
    rows["sides"] = _sides(batch.loop, S[:, : batch.loop.n_plant], event_margin)
    shared = {
        "controller": controller,
        "plant": plant.key,
        "reference": reference,
        "h": h,
        "delay": perturbation.delay,
        "rtol": float(rtol),
        "atol": float(atol),
        "margin": float(event_margin),
        "bound": float(divergence_bound),
        "max_steps": max_steps,
    }
    parts = run_chunks(_run_rows, S.shape[0], rows=rows, shared=shared, executor=executor, chunks=chunks,
                       where=_WHERE)  # fmt: skip
    raw = {k: np.concatenate([part[k] for part in parts], axis=0) for k in parts[0]}
    return batch.result(raw, P, rows["gain"], K * h, h, perturbation, error, (eps, tail),
                        float(divergence_bound), max_steps)  # fmt: skip


def _samples(perturbation: Perturbation, t_final: float, plant) -> tuple[float, int]:
    """The sample period and the number of samples ``K = round(t_final / h)`` (refused if none fit)."""
    from ..core.errors import ArgumentError

    h = perturbation.period
    K = perturbation.samples(t_final, where=_WHERE)
    if np.any(perturbation.current_vector()) and plant.key != "original":
        raise ArgumentError(
            _WHERE,
            "perturbation",
            "without a current on the chained and power plants "
            "(a current is a world-frame velocity of the original AUV)",
            received_text=f"current {perturbation.current} on the {plant.key} plant",
        )
    return h, K


def _random_rows(perturbation: Perturbation, seed: int, N: int, K: int, n_plant: int) -> dict:
    """The seeded actuator gains and measurement noise of every row, and its saturation and current."""
    rng = np.random.default_rng(seed)
    gains = perturbation.random_gains(rng, N)
    noise = rng.standard_normal((N, K, n_plant)) * perturbation.noise_vector(n_plant)
    return {
        "current": np.array(np.broadcast_to(perturbation.current_vector(), (N, 3))),
        "noise": noise,
        "gain": gains,
        "level": np.array(np.broadcast_to(perturbation.saturation_vector(), (N, 4))),
    }


class _Batch:
    """The compiled loops of one batch: its initial rows before the run, its :class:`SampledRuns` after."""

    def __init__(self, controller, plant, reference):
        from ..sim.closed_loop_kernels import compiled_closed_loop
        from ..sim.sampled_kernels import compiled_sampled_loop

        self.controller, self.plant, self.reference = controller, plant, reference
        self.loop = compiled_sampled_loop(controller, plant, reference)
        self.closed = compiled_closed_loop(controller, plant, reference)
        assert self.closed.parameter_names == (*self.loop.gain_names, *self.loop.reference_parameter_names)

    def initial_rows(self, initial_state, runs, K, reference_parameters, initial_compensator, t_final):
        """The checked initial states (plant, then compensator) and the parameter vector of every row."""
        from ..sim.closed_loop import check_in_chained_domain

        loop, closed, controller, reference = self.loop, self.closed, self.controller, self.reference
        S = _plant_rows(initial_state, loop.n_plant, loop.state_names[: loop.n_plant], runs)
        check_in_chained_domain(S, self.plant.key, where=_WHERE, argument="initial_state")
        N = S.shape[0]
        if N * (K + 1) * (loop.n + 6) > _MAX_NUMBERS:
            from ..core.errors import ArgumentError

            raise ArgumentError(
                _WHERE,
                "perturbation",
                "a sample period giving fewer samples",
                received_text=f"{N} runs x {K} samples is too large a batch",
            )
        p = closed.parameter_vector(controller, reference, reference_parameters, where=_WHERE)
        if reference is not None:
            from ..sim.closed_loop_run import reference_signals

            reference.check_horizon(
                t_final, parameters=reference_parameters, signals=reference_signals(closed, p)
            )
        P = np.array(np.broadcast_to(p, (N, p.size)), order="C")
        if loop.n_compensator:
            xi0 = self._compensator(P, initial_compensator)
            S = np.concatenate([S, np.broadcast_to(xi0, (N, loop.n_compensator))], axis=1)
        return np.ascontiguousarray(S), P

    def _compensator(self, P, initial_compensator) -> np.ndarray:
        """The checked initial compensator state (default the controller's, from the signals at t = 0)."""
        from ..core.validation import check_array
        from ..sim.closed_loop_run import initial_signals

        if initial_compensator is None:
            initial_compensator = self.controller.initial_compensator(initial_signals(self.closed, P[:1])[0])
        return check_array(
            initial_compensator, "initial_compensator", where=_WHERE, shape=(self.loop.n_compensator,)
        )

    def result(self, raw, P, gains, t_final, h, perturbation, error, levels, bound, max_steps) -> SampledRuns:
        """The batch's SampledRuns: errors observed at the samples, statuses and measures."""
        eps, tail = levels
        loop, plant, controller, reference = self.loop, self.plant, self.controller, self.reference
        time = np.arange(raw["W"].shape[1] + 1) * h
        Y, W = raw["Y"], raw["W"]
        norm, chained_error, original_error, qd, finite = _observed_errors(
            self.closed, plant, time, Y, P, error
        )
        status, message, stop_time = _row_statuses(loop, raw, t_final, bound, max_steps)
        measures = metrics(time, np.where(np.isfinite(norm), norm, np.inf), W, eps=eps, tail=tail)
        failed = np.array([s != Status.COMPLETED for s in status], dtype=bool)
        measures["ultimate_bound"][failed] = np.inf
        measures["time_to_epsilon"][failed] = np.inf
        measures["decay_rate"][failed] = np.nan
        return SampledRuns(
            time=time,
            states=Y,
            inputs=W,
            error=norm,
            chained_error=chained_error,
            original_error=original_error,
            status=status,
            message=message,
            stop_time=stop_time,
            gains=gains,
            metrics=measures,
            perturbation=perturbation,
            error_kind=error,
            reference_original_states=qd[int(np.argmax(finite))].copy(),
            eps=eps,
            state_names=loop.state_names,
            input_names=loop.input_names,
            parameters={
                "controller": repr(controller),
                "plant": plant.key,
                "t_final": t_final,
                "reference": None if reference is None else repr(reference),
                "perturbation": perturbation.as_dict(),
            },
        )


def _observed_errors(closed, plant, time, Y, P, error):
    """Chained and original errors of every row (NaN for rows that did not stay finite), their norm."""
    from ..control.trajectories import SIGNAL_BLOCKS
    from ..sim import dop853_batch
    from ..sim.closed_loop_kernels import N_OBSERVATIONS, OBSERVATION_SLICES

    N = Y.shape[0]
    offset = OBSERVATION_SLICES["signals"].start
    blocks = [
        OBSERVATION_SLICES["chained_state"],
        slice(offset + SIGNAL_BLOCKS["xd"].start, offset + SIGNAL_BLOCKS["xd"].stop),
        OBSERVATION_SLICES["original_state"],
        OBSERVATION_SLICES["reference_original_state"],
    ]
    columns = np.array([i for b in blocks for i in range(b.start, b.stop)], dtype=np.int64)
    values = np.empty((N, len(time), columns.size))
    finite = np.all(np.isfinite(Y.reshape(N, -1)), axis=1)
    Yf = np.ascontiguousarray(np.where(finite[:, None, None], Y, 0.0))
    dop853_batch.observe_rows(
        closed.observe,
        N_OBSERVATIONS,
        np.ascontiguousarray(time),
        Yf,
        np.ascontiguousarray(P),
        columns,
        values,
    )
    values[~finite] = np.nan
    x, xd, q, qd = (values[..., 6 * i : 6 * i + 6] for i in range(4))
    if plant.key == "original":
        q = Y[..., :6]
    chained_error = x - xd
    original_error = q - qd
    original_error[..., 3:] = _wrap(original_error[..., 3:])
    if error == "chained":
        norm = np.linalg.norm(chained_error, axis=-1)
    elif error == "original":
        norm = np.linalg.norm(original_error, axis=-1)
    else:
        norm = np.linalg.norm(original_error[..., :3], axis=-1)
    return norm, chained_error, original_error, qd, finite


def _row_statuses(loop, raw, t_final, bound, max_steps):
    """Status, message and stop time (NaN for completed rows) of every row of a batch."""
    N = raw["Y"].shape[0]
    status = np.empty(N, dtype=object)
    message = np.empty(N, dtype=object)
    stop_time = np.full(N, np.nan)
    for r in range(N):
        status[r], message[r] = _status(
            loop,
            int(raw["code"][r]),
            int(raw["event"][r]),
            float(raw["t_stop"][r]),
            t_final,
            bound,
            max_steps,
        )
        if status[r] != Status.COMPLETED:
            stop_time[r] = raw["t_stop"][r]
    return status, message, stop_time
