"""One result type for every run: open loop, closed loop, and batches of either.

A :class:`Result` holds the output times, states and inputs, a :class:`Status`, a message that says what
happened (naming the time and the cause of a stop) and the event time.  :class:`BatchResult` holds many
runs of one system on a common time grid, with a status, message and event time per row; ``batch.row(i)``
is a plain :class:`Result`.  ``to_response()`` converts either to :class:`control.TimeResponseData`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np

__all__ = ["BatchResult", "ClosedLoopResult", "Result", "Status"]


class Status(str, Enum):
    """How a run ended.  Members compare equal to their values (``Status.COMPLETED == "completed"``).

    Examples
    --------
    >>> Status.SINGULAR == "singular", str(Status.NONFINITE)
    (True, 'non-finite')
    """

    COMPLETED = "completed"  #: reached the horizon
    SINGULAR = "singular"  #: reached the margin of a singular configuration of the plant or the law
    DIVERGED = "diverged"  #: a state reached the divergence bound, or the step size fell below round-off
    NONFINITE = "non-finite"  #: the derivative was not finite (NaN or inf) and no smaller step helped
    REFERENCE_STOPPED = "reference stopped"  #: the reference's speed reached zero (u_d1 = 0)
    STEP_LIMIT = "step limit"  #: the step-count limit ended a runaway run

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)


@dataclass
class Result:
    """One run.

    Attributes
    ----------
    time : (T,) array
        Output times; a run that stopped early ends with the stop time.
    states : (T, n) array
    inputs : (T, m) array
        The inputs applied to the plant.
    status : Status
    message : str
        What happened, with the time and cause of a stop.
    event_time : float or None
        When the run stopped early (None if it completed).
    state_names, input_names : tuple of str
        Labels of the state and input columns.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 3)
    >>> run = Result(t, np.column_stack([t, 2 * t]), np.ones((3, 1)), Status.COMPLETED, "reached t = 1 s",
    ...              state_names=("x", "y"), input_names=("u",))
    >>> run.completed, run.states[-1], run.event_time
    (True, array([1., 2.]), None)
    """

    time: np.ndarray
    states: np.ndarray
    inputs: np.ndarray
    status: Status
    message: str
    event_time: float | None = None
    state_names: tuple[str, ...] = ()
    input_names: tuple[str, ...] = ()

    @property
    def completed(self) -> bool:
        """True if the run reached its horizon."""
        return self.status == Status.COMPLETED

    def _response_outputs(self) -> tuple[np.ndarray, list[str]]:
        return self.states, list(self.state_names)

    def to_response(self):
        """The run as :class:`control.TimeResponseData` (states as outputs, unless a subclass says).

        Examples
        --------
        >>> import numpy as np
        >>> t = np.linspace(0.0, 2.0, 5)
        >>> response = Result(t, np.column_stack([np.cos(t), np.sin(t)]), np.ones((5, 1)), Status.COMPLETED,
        ...                   "a circle", state_names=("x", "y"), input_names=("omega",)).to_response()
        >>> response.outputs.shape, response.output_labels, response.input_labels, response.title
        ((2, 5), ['x', 'y'], ['omega'], 'a circle')
        """
        import control

        outputs, output_labels = self._response_outputs()
        return control.TimeResponseData(
            self.time,
            np.asarray(outputs).T,
            np.asarray(self.states).T,
            np.asarray(self.inputs).T,
            output_labels=output_labels,
            state_labels=list(self.state_names),
            input_labels=list(self.input_names),
            title=self.message,
        )


@dataclass
class BatchResult:
    """Many runs on one time grid (see :func:`nonholonomic.sim.closed_loop.simulate_batch`).

    Attributes
    ----------
    time : (T,) array
    states : (N, T, n) array
        A row that stopped early keeps its last state (the state at the stop) from then on.
    inputs : (N, T, m) array or None
    status : (N,) object array of Status
    message : (N,) object array of str
    event_time : (N,) array
        Stop time of each row (``nan`` for completed rows).
    chained_error : (N, T, 6) array or None
        ``x - x_d`` of every run (closed loops).
    chained_inputs : (N, T, 4) array or None
    stop_reason : (N,) object array of str
        The cause of each stop ("" for completed rows).
    stop_time : (N,) array
        The field behind ``event_time``.
    state_names, input_names : tuple of str
        Labels of the state and input columns.
    extras : dict
        Further per-batch arrays a runner records (empty by default).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 3)
    >>> batch = BatchResult(
    ...     time=t, states=np.stack([np.column_stack([t, t]), np.column_stack([t, [0.0, 0.5, 0.5]])]),
    ...     status=np.array([Status.COMPLETED, Status.SINGULAR], dtype=object),
    ...     stop_time=np.array([np.nan, 0.5]), chained_error=None, state_names=("x", "y"),
    ...     message=np.array(["", "singular at t = 0.5 s"], dtype=object),
    ...     inputs=np.ones((2, 3, 1)), input_names=("u",))
    >>> len(batch), batch.completed
    (2, array([ True, False]))
    """

    time: np.ndarray
    states: np.ndarray
    status: np.ndarray
    stop_time: np.ndarray
    chained_error: np.ndarray | None
    state_names: tuple[str, ...]
    chained_inputs: np.ndarray | None = None
    stop_reason: np.ndarray | None = None
    message: np.ndarray | None = None
    inputs: np.ndarray | None = None
    input_names: tuple[str, ...] = ()
    extras: dict = field(default_factory=dict)

    @property
    def event_time(self) -> np.ndarray:
        """Stop time of each row (``nan`` for completed rows); the same as ``stop_time``."""
        return self.stop_time

    @property
    def completed(self) -> np.ndarray:
        """Boolean mask of the rows that reached the horizon."""
        return np.array([s == Status.COMPLETED for s in self.status], dtype=bool)

    def __len__(self) -> int:
        return len(self.status)

    def row(self, i: int) -> Result:
        """Row ``i`` as a :class:`Result` (output times up to its stop).

        Parameters
        ----------
        i : int
            The row; negative values count from the end, anything outside is an ``IndexError``.

        Examples
        --------
        Two runs of scenario A, the first stopped by a divergence bound of 3.5:

        >>> import numpy as np
        >>> import nonholonomic as nh
        >>> a = nh.scenarios.scenario_a(t_final=1.0)
        >>> batch = nh.closed_loop.simulate_batch(
        ...     a.controller, "chained", [a.initial_state, [0.0, np.pi, 0.0, 0.0, 1.0, 0.0]], 1.0,
        ...     reference=a.reference, timepts=[0.0, 0.5, 1.0], divergence_bound=3.5)
        >>> stopped = batch.row(0)  # the output times up to its stop
        >>> stopped.time, stopped.status, round(stopped.event_time, 4)
        (array([0. , 0.5]), <Status.DIVERGED: 'diverged'>, 0.8477)
        """
        i = int(i)
        if not -len(self) <= i < len(self):
            raise IndexError(f"the batch has {len(self)} rows; got row {i}")
        keep = np.ones(len(self.time), dtype=bool)
        t_stop = self.stop_time[i]
        if np.isfinite(t_stop):
            keep = self.time <= t_stop
        inputs = self.inputs if self.inputs is not None else self.chained_inputs
        return Result(
            time=self.time[keep],
            states=self.states[i][keep],
            inputs=np.empty((int(keep.sum()), 0)) if inputs is None else inputs[i][keep],
            status=self.status[i],
            message="" if self.message is None else str(self.message[i]),
            event_time=None if not np.isfinite(t_stop) else float(t_stop),
            state_names=self.state_names,
            input_names=self.input_names,
        )

    def to_response(self):
        """All rows as one :class:`control.TimeResponseData` with traces (states as outputs).

        Examples
        --------
        >>> import numpy as np
        >>> import nonholonomic as nh
        >>> a = nh.scenarios.scenario_a(t_final=1.0)
        >>> starts = a.initial_state + 0.1 * np.random.default_rng(0).normal(size=(3, 6))
        >>> batch = nh.closed_loop.simulate_batch(a.controller, "chained", starts, 1.0, reference=a.reference,
        ...                                       timepts=[0.0, 0.5, 1.0])
        >>> response = batch.to_response()
        >>> response.states.shape, response.ntraces, response.ninputs  # (states, traces, times)
        ((6, 3, 3), 3, 4)
        >>> from dataclasses import replace
        >>> replace(batch, inputs=None, chained_inputs=None).to_response().ninputs  # a batch without inputs
        0
        """
        import control

        inputs = self.inputs if self.inputs is not None else self.chained_inputs
        states = np.transpose(self.states, (2, 0, 1))  # (n, N, T)
        u = None if inputs is None else np.transpose(inputs, (2, 0, 1))
        return control.TimeResponseData(
            self.time,
            states,
            states,
            u,
            output_labels=list(self.state_names),
            state_labels=list(self.state_names),
            input_labels=list(self.input_names) if u is not None and self.input_names else None,
            multi_trace=True,
            issiso=False,  # python-control cannot tell without inputs (a batch run with outputs=False)
            title=f"batch of {len(self)} runs",
        )


@dataclass(kw_only=True)
class ClosedLoopResult(Result):
    """One closed-loop run (see :func:`nonholonomic.sim.closed_loop.simulate_closed_loop`).

    Besides the fields of :class:`Result` (``states``: plant then compensator states; ``inputs``: the
    inputs applied to the plant, v for the original plant and u otherwise):

    Attributes
    ----------
    controller : Controller
    plant : str
        The plant's key.
    chained_states, chained_inputs : (T, 6), (T, 4)
        x and u in the chained coordinates.
    original_states, original_inputs : (T, 6), (T, 4) or None
        q and v of the AUV (None when a state left the chained map's domain).
    reference_chained_states, reference_chained_inputs : arrays or None
        The reference in the chained coordinates at the output times (None for point stabilization).
    reference_original_states, reference_original_inputs : arrays or None
        The same in the AUV's coordinates.
    chained_error, original_error : (T, 6)
        ``x - x_d`` and ``q - q_d`` with angle errors wrapped to (-pi, pi].
    output_error : (T, 4) or None
        ``z - z_d`` of the linearizing outputs (dynamic extension).
    parameters : dict
        What was run (for reports).
    time, states, inputs, status, message, event_time, state_names, input_names
        As in :class:`Result`.

    Examples
    --------
    Results come from :func:`~nonholonomic.sim.closed_loop.simulate_closed_loop`; built by hand here:

    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> t = np.linspace(0.0, 1.0, 3)
    >>> zeros = lambda *shape: np.zeros(shape)
    >>> run = ClosedLoopResult(
    ...     time=t, states=zeros(3, 6), inputs=zeros(3, 4), status=Status.COMPLETED,
    ...     message="reached t = 1 s",
    ...     controller=SimpleNamespace(name="demo"), plant="chained", chained_states=zeros(3, 6),
    ...     chained_inputs=zeros(3, 4), original_states=None, original_inputs=None,
    ...     reference_chained_states=None, reference_chained_inputs=None, reference_original_states=None,
    ...     reference_original_inputs=None, original_error=None, output_error=None,
    ...     chained_error=np.array([[3.0, 4.0, 0, 0, 0, 0], [0.6, 0.8, 0, 0, 0, 0], [0.0] * 6]))
    >>> run.completed, run.norm_at("chained_error", [0.0, 1.0])
    (True, [5.0, 0.0])
    """

    controller: object
    plant: str
    chained_states: np.ndarray
    chained_inputs: np.ndarray
    original_states: np.ndarray | None
    original_inputs: np.ndarray | None
    reference_chained_states: np.ndarray | None
    reference_chained_inputs: np.ndarray | None
    reference_original_states: np.ndarray | None
    reference_original_inputs: np.ndarray | None
    chained_error: np.ndarray
    original_error: np.ndarray | None
    output_error: np.ndarray | None
    parameters: dict = field(default_factory=dict)

    def norm_at(self, which: str, times) -> list[float]:
        """``||error||`` of ``which`` ("chained_error", "original_error", "output_error", ...) at times.

        Parameters
        ----------
        which : str
            The name of an array field with one row per output time.
        times : iterable of float
            Times within the run; the norm is interpolated linearly between output times.

        Raises
        ------
        ValueError
            If the field is None for this run, or a time is past the end of the run.

        Examples
        --------
        >>> import nonholonomic as nh
        >>> run = nh.scenarios.scenario_a(t_final=1.0).run("chained")
        >>> run.norm_at("chained_error", [0.0])  # x(0) - x_d(0) = (1, 0, 2, 0, 2, 0)
        [3.0]
        >>> run.norm_at("output_error", [0.0])  # the chained plant has no output map
        Traceback (most recent call last):
        ...
        ValueError: this run has no output_error
        """
        values = getattr(self, which)
        if values is None:
            raise ValueError(f"this run has no {which}")
        norms = np.linalg.norm(values, axis=-1)
        out = []
        for t in times:
            if t > self.time[-1] + 1e-9:
                raise ValueError(f"t = {t} is past the end of the run ({self.time[-1]:.4g} s)")
            out.append(float(np.interp(t, self.time, norms)))
        return out

    def to_response(self):
        """A :class:`control.TimeResponseData` with the plant and compensator states as states, the
        chained inputs as inputs and the chained error as outputs.

        Examples
        --------
        >>> import nonholonomic as nh
        >>> response = nh.scenarios.scenario_a(t_final=1.0).run("chained").to_response()
        >>> response.output_labels[:2], response.title
        (['e_x1', 'e_x2'], 'approximate linearization on the chained plant: completed the horizon of 1 s')
        """
        import control

        return control.TimeResponseData(
            self.time,
            self.chained_error.T,
            self.states.T,
            self.chained_inputs.T,
            output_labels=[f"e_x{i}" for i in range(1, 7)],
            state_labels=list(self.state_names),
            input_labels=[f"u{i}" for i in range(1, 5)],
            title=f"{self.controller.name} on the {self.plant} plant: {self.message}",
        )


def solution_arrays(sol, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Output times ``(T,)`` and states ``(T, n)`` of a :func:`scipy.integrate.solve_ivp` solution.

    scipy leaves ``sol.y`` a list when the run stops before the first requested output time; here that
    is an empty ``(0, n)`` array, so the caller can report the stop (an event, a divergence) it met.

    Parameters
    ----------
    sol : scipy.integrate OdeResult
        The solution.
    n : int
        The number of states.

    Returns
    -------
    time : numpy.ndarray
    states : numpy.ndarray

    Examples
    --------
    >>> from scipy.integrate import solve_ivp
    >>> stop = lambda t, y: y[0] - 0.5
    >>> stop.terminal = True
    >>> sol = solve_ivp(lambda t, y: -y, (0.0, 5.0), [1.0], t_eval=[4.0, 5.0], events=stop)
    >>> [a.shape for a in solution_arrays(sol, 1)]
    [(0,), (0, 1)]
    """
    time = np.asarray(sol.t, dtype=float).reshape(-1)
    if not len(time):
        return time, np.zeros((0, n))
    return time, np.asarray(sol.y, dtype=float).T.reshape(len(time), n)
