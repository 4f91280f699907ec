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
from dataclasses import dataclass, field

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from .controllers.base import CHAINED_STATES, SIGNALS, Controller
from .errors import SingularConfigurationError
from .numeric import CompiledMatrix, compile_matrix
from .trajectories import SIGNAL_NAMES, TIME, FlatReference

__all__ = [
    "PLANTS",
    "BatchResult",
    "ClosedLoop",
    "ClosedLoopResult",
    "closed_loop",
    "simulate_batch",
    "simulate_closed_loop",
    "wrap_angles",
]

PLANTS = ("chained", "original", "power")

#: A run stops when a singular quantity d satisfies ``d = +-event_margin`` (default 1e-3).
DEFAULT_EVENT_MARGIN = 1e-3

_SIGNAL_SYMBOLS = tuple(SIGNALS[name] for name in SIGNAL_NAMES)


def wrap_angles(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-pi, pi].

    Examples
    --------
    >>> import numpy as np
    >>> wrap_angles(np.array([np.pi, -np.pi, 3 * np.pi / 2])).round(6)
    array([ 3.141593,  3.141593, -1.570796])
    """
    wrapped = np.mod(np.asarray(a, dtype=float) + np.pi, 2 * np.pi) - np.pi
    return np.where(wrapped == -np.pi, np.pi, wrapped)


@dataclass(frozen=True)
class _Event:
    expression: sp.Expr
    description: str


def _controller_key(controller: Controller) -> tuple:
    return (
        type(controller).__name__,
        getattr(controller, "variant", None),
        getattr(controller, "saturation", None) is not None,  # levels are arguments, not structure
    )


class ClosedLoop:
    """A controller composed with a plant and compiled (see the module docstring).

    Build it with :func:`closed_loop` (cached).  ``state_names`` lists the plant states followed by the
    compensator states.
    """

    def __init__(self, controller: Controller, plant: str) -> None:
        from .forms import auv_chained, chained_form, chained_to_power, power_form

        if plant not in PLANTS:
            raise ValueError(f"plant must be one of {PLANTS}; got {plant!r}")
        self.plant = plant
        self.controller_name = controller.name
        x = sp.Matrix(CHAINED_STATES)
        by_name = {s.name: s for s in CHAINED_STATES}
        chained = chained_form((2, 2, 1))
        F = chained.G.xreplace({s: by_name[s.name] for s in chained.states})
        u_sym = sp.Matrix(sp.symbols("_u1:5", real=True))
        events: list[_Event] = []
        if plant == "chained":
            state = tuple(CHAINED_STATES)
            x_of_state = x
            velocity = F * u_sym
            self.state_units = ("m", "", "m", "", "m", "")
        elif plant == "power":
            T = chained_to_power((2, 2, 1))
            P = power_form((2, 2, 1))
            state = tuple(P.states)
            x_of_state = T.inverse_map.xreplace(dict(zip(T.power.states, state)))
            velocity = P.G * u_sym
            self.state_units = ("m", "", "", "", "m", "m")
        else:
            T = auv_chained()
            state = tuple(T.states)
            x_of_state = T.map
            velocity = T.system.G * T.beta_inverse * u_sym
            _, _, _, phi, theta, psi = state
            events += [
                _Event(sp.cos(theta), "cos(theta) = 0 (gimbal lock: the AUV model is undefined)"),
                _Event(sp.cos(psi), "cos(psi) = 0 (the chained coordinates are undefined)"),
                _Event(1 + T.rotation.trace(), "1 + trace R = 0 (x6 is undefined)"),
            ]
            self.state_units = ("m", "m", "m", "rad", "rad", "rad")
        self.plant_states = tuple(str(s) for s in state)
        xi = controller.compensator_symbols
        self.compensator_states = tuple(str(s) for s in xi)
        self.state_names = (*self.plant_states, *self.compensator_states)
        u_law, xi_dot = controller.law()
        substitution = dict(zip(CHAINED_STATES, x_of_state))
        u = u_law.xreplace(substitution)
        xi_dot = xi_dot.xreplace(substitution)
        for e in controller.events():
            events.append(_Event(e.expression.xreplace(substitution), e.description))
        rhs = (
            sp.Matrix.vstack(velocity.xreplace(dict(zip(u_sym, u))), xi_dot)
            if xi
            else velocity.xreplace(dict(zip(u_sym, u)))
        )
        self.gain_symbols = tuple(controller.gain_values())
        arguments = (TIME, *state, *xi, *_SIGNAL_SYMBOLS, *self.gain_symbols)
        self._rhs: CompiledMatrix = compile_matrix(rhs, arguments)
        self._inputs: CompiledMatrix = compile_matrix(u, arguments)
        self._chained: CompiledMatrix = compile_matrix(x_of_state, arguments)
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
        """Stack (t, states, signals, gains) along the last axis, broadcasting the batch."""
        states = np.asarray(states, dtype=float)
        if states.ndim == 1 and np.ndim(t) == 0:  # one state: the integrator's hot path
            return np.concatenate(([t], states, signals, gains))
        batch = states.shape[:-1]
        t = np.broadcast_to(np.asarray(t, dtype=float)[..., None], (*batch, 1))
        signals = np.broadcast_to(signals, (*batch, len(_SIGNAL_SYMBOLS)))
        gains = np.broadcast_to(gains, (*batch, len(self.gain_symbols)))
        return np.concatenate([t, states, signals, gains], axis=-1)

    def derivative(self, args: np.ndarray) -> np.ndarray:
        return self._rhs(args)[..., 0]

    def inputs(self, args: np.ndarray) -> np.ndarray:
        """The chained inputs u at the given arguments."""
        return self._inputs(args)[..., 0]

    def chained(self, args: np.ndarray) -> np.ndarray:
        """The chained state x at the given arguments."""
        return self._chained(args)[..., 0]

    def event_values(self, args: np.ndarray) -> np.ndarray | None:
        return None if self._events is None else self._events(args)[..., 0]


_COMPILED: dict[tuple, ClosedLoop] = {}


def closed_loop(controller: Controller, plant: str) -> ClosedLoop:
    """The compiled closed loop of ``controller`` on ``plant`` (compiled once per structure).

    Controllers that differ only in their gains share one compiled closed loop.
    """
    if plant not in PLANTS:
        raise ValueError(f"plant must be one of {PLANTS}; got {plant!r}")
    key = (*_controller_key(controller), plant)
    if key not in _COMPILED:
        _COMPILED[key] = ClosedLoop(controller, plant)
    return _COMPILED[key]


# ---------------------------------------------------------------------------------------------- results
@dataclass
class ClosedLoopResult:
    """One closed-loop run.

    Attributes
    ----------
    time : (T,) array
    states : (T, n + k) array
        Plant states then compensator states (names in ``state_names``).
    chained_states, chained_inputs : (T, 6), (T, 4)
        x and u in the chained coordinates.
    original_states, original_inputs : (T, 6), (T, 4) or None
        q and v of the AUV (None when a state left the chained map's domain).
    reference_chained_states, reference_chained_inputs, reference_original_states,
    reference_original_inputs : arrays or None
        The reference at the output times (the origin for point stabilization).
    chained_error, original_error : (T, 6)
        ``x - x_d`` and ``q - q_d`` with angle errors wrapped to (-pi, pi].
    output_error : (T, 4) or None
        ``z - z_d`` of the linearizing outputs (dynamic extension).
    status, message : str
        ``"completed"`` or ``"singular"`` and what happened (time and cause of a stop).
    """

    controller: Controller
    plant: str
    state_names: tuple[str, ...]
    time: np.ndarray
    states: np.ndarray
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
    status: str
    message: str
    parameters: dict = field(default_factory=dict)

    @property
    def completed(self) -> bool:
        return self.status == "completed"

    def norm_at(self, which: str, times: Sequence[float]) -> list[float]:
        """``||error||`` of ``which`` ("chained_error", "original_error", "output_error", ...) at times."""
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
        chained inputs as inputs and the chained error as outputs."""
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


def _gains(controller: Controller, loop: ClosedLoop) -> np.ndarray:
    values = controller.gain_values()
    return np.array([values[s] for s in loop.gain_symbols], dtype=float)


def _reference_signals(reference: FlatReference | None, parameters: Mapping | None):
    if reference is None:
        zero = np.zeros(len(SIGNAL_NAMES))
        return lambda t: zero if np.ndim(t) == 0 else np.zeros((*np.shape(t), len(SIGNAL_NAMES)))
    return reference.signal_function(parameters)


def _post_process(loop, controller, reference, parameters, time, states, gains, status, message):
    from .forms import auv_chained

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
    if reference is not None:
        xd, ud = signals[:, 0:6], signals[:, 6:10]
        try:
            qd = transform.from_chained(xd)
            vd = transform.inputs_from_chained(qd, ud)
        except SingularConfigurationError:
            qd = vd = None
    else:
        xd, ud = np.zeros_like(x), np.zeros_like(u)
        qd, vd = np.zeros_like(x), np.zeros_like(u)
    chained_error = x - xd
    original_error = None
    if q is not None and qd is not None:
        original_error = q - qd
        original_error[:, 3:] = wrap_angles(original_error[:, 3:])
    output_error = None
    if loop.n_compensator and reference is not None:
        z = x[:, [0, 2, 4, 5]]
        output_error = z - signals[:, 10:14]
    return ClosedLoopResult(
        controller=controller,
        plant=loop.plant,
        state_names=loop.state_names,
        time=time,
        states=states,
        chained_states=x,
        chained_inputs=u,
        original_states=q,
        original_inputs=v,
        reference_chained_states=xd if reference is not None else None,
        reference_chained_inputs=ud if reference is not None else None,
        reference_original_states=qd if reference is not None else None,
        reference_original_inputs=vd if reference is not None else None,
        chained_error=chained_error,
        original_error=original_error,
        output_error=output_error,
        status=status,
        message=message,
    )


def _initial_state(loop, controller, reference, parameters, initial_state, initial_compensator):
    s0 = np.asarray(initial_state, dtype=float)
    if s0.shape[-1] != loop.n_plant:
        raise ValueError(
            f"the {loop.plant} plant has {loop.n_plant} states ({', '.join(loop.plant_states)}); "
            f"got an initial state of shape {s0.shape}"
        )
    if not np.all(np.isfinite(s0)):
        raise ValueError("the initial state must be finite")
    if loop.n_compensator:
        if initial_compensator is None:
            initial_compensator = controller.initial_compensator(
                _reference_signals(reference, parameters)(0.0)
            )
        xi0 = np.broadcast_to(
            np.asarray(initial_compensator, dtype=float), (*s0.shape[:-1], loop.n_compensator)
        )
        s0 = np.concatenate([s0, xi0], axis=-1)
    return s0


def _check_start(loop, args0, margin, s0):
    values = loop.event_values(args0)
    if values is None:
        return None
    values = np.atleast_2d(values)
    bad = np.abs(values) <= margin
    if np.any(bad):
        row, k = np.argwhere(bad)[0]
        where = f" (row {row})" if np.ndim(s0) > 1 else ""
        raise SingularConfigurationError(
            f"the initial state{where} is singular for this closed loop: {loop.events[k].description}",
            reason=loop.events[k].description,
            row=int(row) if np.ndim(s0) > 1 else None,
        )
    return np.sign(values)


def _prepare(
    controller, plant, initial_state, t_final, reference, parameters, initial_compensator, timepts, margin
):
    """Validate a run and set it up: loop, initial state, gains, signals, event sides, output times."""
    if not (np.isfinite(t_final) and t_final > 0):
        raise ValueError(f"t_final must be a positive number of seconds; got {t_final!r}")
    if controller.needs_reference and reference is None:
        raise ValueError(f"the {controller.name} controller tracks a reference: pass reference=")
    if reference is not None:
        reference.check_horizon(t_final, parameters=parameters)
    loop = closed_loop(controller, plant)
    s0 = _initial_state(loop, controller, reference, parameters, initial_state, initial_compensator)
    gains = _gains(controller, loop)
    signals = _reference_signals(reference, parameters)
    sides = _check_start(loop, loop.arguments(0.0, s0, signals(0.0), gains), margin, s0)
    if timepts is None:
        timepts = np.linspace(0.0, t_final, round(50 * t_final) + 1)
    return loop, s0, gains, signals, sides, np.asarray(timepts, dtype=float)


def simulate_closed_loop(
    controller: Controller,
    plant: str,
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
) -> ClosedLoopResult:
    """Simulate ``controller`` on ``plant`` from ``initial_state`` (in the plant's coordinates).

    Parameters
    ----------
    controller : Controller
    plant : {"chained", "original", "power"}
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
        Output times (default 50 per second).
    rtol, atol, method : integrator settings (:func:`scipy.integrate.solve_ivp`)
    event_margin : float
        A run stops where a singular quantity reaches ``+-event_margin``.
    divergence_bound : float
        A run stops (status ``"diverged"``) when a state's magnitude reaches this bound.

    Examples
    --------
    >>> import numpy as np
    >>> from nonholonomic.controllers import ApproximateLinearization
    >>> from nonholonomic.trajectories import sinusoid
    >>> run = simulate_closed_loop(ApproximateLinearization(), "chained", [1, np.pi, 2, 0, 3, 0], 10.0,
    ...                            reference=sinusoid())
    >>> run.status, bool(np.linalg.norm(run.chained_error[-1]) < 1e-5)
    ('completed', True)
    """
    loop, s0, gains, signals, sides, timepts = _prepare(
        controller,
        plant,
        initial_state,
        t_final,
        reference,
        reference_parameters,
        initial_compensator,
        timepts,
        event_margin,
    )
    if s0.ndim != 1:
        raise ValueError("simulate_closed_loop takes one initial state; use simulate_batch for many")

    def rhs(t, s):
        return loop.derivative(loop.arguments(t, s, signals(t), gains))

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
                return values(t, s)[k] - side * event_margin

            event.terminal = True
            event.direction = -side  # only approaching the singular set stops the run
            events.append(event)

    def diverging(t, s):
        return divergence_bound - np.max(np.abs(s))

    diverging.terminal = True
    diverging.direction = -1
    events.append(diverging)
    with np.errstate(over="ignore", invalid="ignore"):
        sol = solve_ivp(
            rhs, (0.0, t_final), s0, method=method, t_eval=timepts, rtol=rtol, atol=atol, events=events
        )
    time, states = sol.t, sol.y.T
    status, message = "completed", f"completed the horizon of {t_final:g} s"
    if not sol.success:  # the integrator gave up: finite-time escape or extreme stiffness
        status = "diverged"
        message = f"diverged: the integrator gave up after t = {time[-1]:.5g} s ({sol.message})"
    elif sol.status == 1:
        k = next(i for i, te in enumerate(sol.t_events) if len(te))
        t_stop = float(sol.t_events[k][0])
        if k == len(events) - 1:
            status = "diverged"
            message = f"diverged: |state| reached {divergence_bound:g} at t = {t_stop:.5g} s"
        else:
            status = "singular"
            message = f"stopped at t = {t_stop:.5g} s: {loop.events[k].description}"
        keep = time < t_stop
        time = np.append(time[keep], t_stop)
        states = np.vstack([states[keep], sol.y_events[k][0]])
    result = _post_process(
        loop, controller, reference, reference_parameters, time, states, gains, status, message
    )
    result.parameters = {
        "controller": repr(controller),
        "plant": plant,
        "initial_state": np.asarray(initial_state, dtype=float).tolist(),
        "initial_compensator": s0[loop.n_plant :].tolist(),
        "t_final": float(t_final),
        "rtol": rtol,
        "atol": atol,
        "method": method,
        "reference": None if reference is None else repr(reference),
        "reference_parameters": dict(reference_parameters or {}),
    }
    return result


@dataclass
class BatchResult:
    """Many runs of one closed loop (see :func:`simulate_batch`).

    Attributes
    ----------
    time : (T,) array
    states : (N, T, n + k) array
        Runs that met a singularity are frozen from the first output time after it.
    status : (N,) array of str
        ``"completed"`` or ``"singular"``.
    stop_time : (N,) array
        Output time at which a run was frozen (``nan`` for completed runs).
    chained_error : (N, T, 6) array
        ``x - x_d`` of every run.
    chained_inputs : (N, T, 4) array
        The chained inputs u of every run.
    stop_reason : (N,) array of str
        For a frozen run, the singularity it met (the description of the first event crossed); "" otherwise.
    """

    time: np.ndarray
    states: np.ndarray
    status: np.ndarray
    stop_time: np.ndarray
    chained_error: np.ndarray
    state_names: tuple[str, ...]
    chained_inputs: np.ndarray | None = None
    stop_reason: np.ndarray | None = None


def simulate_batch(
    controller: Controller,
    plant: str,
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
) -> BatchResult:
    """Simulate many initial conditions at once: one vectorized system of N x (n + k) states.

    The closed-loop right-hand side is evaluated for all runs in one compiled call.  A run whose state
    reaches a singularity (``|d| <= event_margin`` for a singular quantity d) is frozen there and marked
    ``"singular"``; the others continue.

    Examples
    --------
    >>> import numpy as np
    >>> from nonholonomic.controllers import ApproximateLinearization
    >>> from nonholonomic.trajectories import sinusoid
    >>> x0 = np.array([[1, np.pi, 2, 0, 3, 0], [0.5, np.pi, 0.1, 0.2, 1.5, 0.1]])
    >>> batch = simulate_batch(ApproximateLinearization(), "chained", x0, 10.0, reference=sinusoid())
    >>> batch.states.shape, list(batch.status)
    ((2, 501, 6), ['completed', 'completed'])
    """
    loop, S0, gains, signals, sides, timepts = _prepare(
        controller,
        plant,
        np.atleast_2d(initial_states),
        t_final,
        reference,
        reference_parameters,
        initial_compensator,
        timepts,
        event_margin,
    )
    N, n = S0.shape

    def rhs(t, flat):
        S = flat.reshape(N, n)
        args = loop.arguments(t, S, signals(t), gains)
        dS = loop.derivative(args)
        if sides is not None:
            crossed = np.any(loop.event_values(args) * sides <= event_margin, axis=-1)
            dS = np.where(crossed[:, None], 0.0, dS)
        return dS.ravel()

    sol = solve_ivp(rhs, (0.0, t_final), S0.ravel(), method=method, t_eval=timepts, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"integration failed: {sol.message}")
    states = sol.y.T.reshape(len(sol.t), N, n).transpose(1, 0, 2)
    status = np.full(N, "completed", dtype=object)
    reason = np.full(N, "", dtype=object)
    stop_time = np.full(N, np.nan)
    sig = signals(sol.t)
    if sides is not None:
        values = loop.event_values(loop.arguments(sol.t[None, :], states, sig[None], gains))
        each = values * sides[:, None, :] <= event_margin * (1 + 1e-6)  # (N, T, events)
        crossed = np.any(each, axis=-1)
        for row in np.nonzero(crossed.any(axis=1))[0]:
            first = int(np.argmax(crossed[row]))
            status[row] = "singular"
            stop_time[row] = sol.t[first]
            reason[row] = loop.events[int(np.argmax(each[row, first]))].description
    args = loop.arguments(sol.t[None, :], states, sig[None], gains)
    x = loop.chained(args)
    xd = sig[None, :, 0:6] if reference is not None else 0.0
    return BatchResult(sol.t, states, status, stop_time, x - xd, loop.state_names, loop.inputs(args), reason)
