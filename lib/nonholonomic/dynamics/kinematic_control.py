"""Run a kinematic controller on the torpedo (outer law + inner loop) and measure what the dynamics do.

:func:`simulate_kinematic_control` integrates the compiled loop of
:mod:`~nonholonomic.dynamics.kinematic_loop` with the library's DOP853 and returns a
:class:`KinematicControlResult`: the torpedo's run plus the commanded kinematic inputs, the fin and rpm
commands, the reference pose and :meth:`~KinematicControlResult.metrics` (constraint violation,
tracking error, fin saturation).  :func:`torpedo_reference` is a reference scaled for the vehicle: the
seed's sinusoid (4.7) with a speed, an amplitude and a wavelength in metres.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from ..core.errors import ArgumentError
from ..core.validation import check_array, check_final_time, check_time_grid
from ..sim.closed_loop_kernels import law_parameter_vector
from ..sim.result import Status
from .actuators import CONTROL_NAMES
from .inner_loop import InnerLoopGains, inner_parameter_vector
from .kinematic_loop import OBSERVATION_NAMES, compiled_kinematic_loop
from .rhs import N_STATES, parameter_vector
from .vehicle import PITCH_MARGIN, STATE_NAMES, Torpedo, TorpedoResult, column_view, stop_status

__all__ = ["KinematicControlResult", "simulate_kinematic_control", "torpedo_reference"]

_BOUND = 1e7
#: Stop when a singular quantity of the plant or the law comes this close to zero.
EVENT_MARGIN = 1e-3


def torpedo_reference(speed: float = 1.5, amplitude: float = 5.0, wavelength: float = 60.0,
                      depth: float = 0.0):  # fmt: skip
    """The seed's sinusoid (4.7) in the torpedo's units: ``x = V t``, ``y = a sin(2 pi V t / lambda)``,
    ``z = depth``, roll zero.  ``V``, ``a``, ``lambda`` and ``depth`` are parameters of the compiled loop.

    Parameters
    ----------
    speed : float, optional
        V (m/s), the speed along x.
    amplitude : float, optional
        a (m), the amplitude of the sway.
    wavelength : float, optional
        lambda (m), the distance along x of one period.
    depth : float, optional
        The constant depth z (m, positive down).

    Returns
    -------
    FlatReference
        With the parameters ``V``, ``a``, ``lam`` and ``depth`` set to these values.

    Examples
    --------
    >>> ref = torpedo_reference(2.0, 5.0, 60.0)
    >>> sorted(map(str, ref.parameters))
    ['V', 'a', 'depth', 'lam']
    >>> ref.original_states([0.0, 7.5]).round(3)   # a quarter wavelength on: 15 m ahead, 5 m to the side
    array([[ 0.   ,  0.   ,  0.   ,  0.   ,  0.   ,  0.482],
           [15.   ,  5.   ,  0.   ,  0.   ,  0.   ,  0.   ]])
    """
    from ..control.trajectories import TIME, FlatReference
    from ..core.validation import check_scalar

    where = "torpedo_reference"
    speed = check_scalar(speed, "speed", where=where, positive=True)
    amplitude = check_scalar(amplitude, "amplitude", where=where)
    wavelength = check_scalar(wavelength, "wavelength", where=where, positive=True)
    depth = check_scalar(depth, "depth", where=where)

    V, A, L, Z = sp.symbols("V a lam depth", real=True)
    t = TIME
    return FlatReference(
        V * t,
        A * sp.sin(2 * sp.pi * V * t / L),
        Z,
        sp.Integer(0),
        parameters={V: float(speed), A: float(amplitude), L: float(wavelength), Z: float(depth)},
        name="sinusoid (4.7) at torpedo scale",
    )


def _saturation_flag(bit: int, doc: str) -> property:
    """A read-only property: True where the observed saturation code (column 9) has ``bit`` set."""
    return property(lambda self: (self.observations[:, 9].astype(int) & bit) > 0, doc=doc)


@dataclass
class KinematicControlResult(TorpedoResult):
    """A kinematic controller on the torpedo: :class:`TorpedoResult` plus the loop's signals.

    Returned by :func:`simulate_kinematic_control`.

    Parameters
    ----------
    time, states, inputs, status, message, event_time, state_names, input_names, current, parameters
        As in :class:`TorpedoResult`; ``inputs`` are the inner loop's fin and rpm commands.
    observations : (T, 20) array
        The signals of :data:`~nonholonomic.dynamics.kinematic_loop.OBSERVATION_NAMES` at the output
        times (read through the properties).
    fin_limit : float
        The vehicle's fin limit (rad).
    n_max : float
        The propeller's rpm limit.

    Examples
    --------
    >>> import nonholonomic as nh
    >>> law = nh.controllers.ApproximateLinearization(poles=[-0.5] * 6)
    >>> run = simulate_kinematic_control(law, 20.0, reference=torpedo_reference(1.5, 3.0, 60.0),
    ...                                  eta0=[0.0, 2.0, 0.0, 0.0, 0.0, 0.0], nu0=[1.5, 0, 0, 0, 0, 0],
    ...                                  timepts=[0.0, 10.0, 20.0])
    >>> run.kinematic_commands.shape, run.actuator_commands.shape, run.reference_pose.shape
    ((3, 4), (3, 5), (3, 6))
    >>> run.reference_pose[1, :3].round(3)          # x = V t, y = a sin(2 pi V t / lambda) at t = 10 s
    array([15.,  3.,  0.])
    """

    observations: np.ndarray = field(default_factory=lambda: np.zeros((0, len(OBSERVATION_NAMES))))
    fin_limit: float = math.radians(15.0)
    n_max: float = 1525.0

    kinematic_commands = column_view(
        "observations", slice(0, 4), "(T, 4): the outer law's ``(v, omega_x, omega_y, omega_z)``."
    )
    actuator_commands = column_view(
        "observations", slice(4, 9), "(T, 5): the inner loop's fin and rpm commands."
    )
    saturated = _saturation_flag(
        1, "(T,): True where the rudders or stern planes were at their limit (the steering channels)."
    )
    roll_saturated = _saturation_flag(
        2, "(T,): True where the roll channel (common fin deflection) was at its share of the limit."
    )
    rpm_saturated = _saturation_flag(4, "(T,): True where the propeller was commanded beyond +-1525 rpm.")
    reference_pose = column_view("observations", slice(10, 16), "(T, 6): the reference's pose ``q_d``.")
    reference_inputs = column_view(
        "observations", slice(16, 20), "(T, 4): the reference's kinematic inputs ``v_d``."
    )

    def metrics(self, kinematic=None, *, after: float = 0.0) -> dict:
        """Constraint violation, tracking and saturation, over ``t >= after``.

        Parameters
        ----------
        kinematic : Result, optional
            The same controller's run on the kinematic AUV (states ``(x, y, z, ...)``); the torpedo's
            distance to it, interpolated at this run's output times, is the error against the kinematic
            ideal (key ``"max distance to kinematic run (m)"``).
        after : float, optional
            Only output times ``t >= after`` count (s), to leave out a transient.

        Returns
        -------
        dict
            Named numbers: the largest sway and heave speeds, sideslip, angle of attack and roll, the
            percentage of time each actuator channel was saturated, and (with a reference) the final and
            rms distance to it.

        Examples
        --------
        >>> import nonholonomic as nh
        >>> law = nh.controllers.ApproximateLinearization(poles=[-0.5] * 6)
        >>> run = simulate_kinematic_control(law, 20.0, reference=torpedo_reference(1.5, 3.0, 60.0),
        ...                                  eta0=[0.0, 2.0, 0.0, 0.0, 0.0, 0.0], nu0=[1.5, 0, 0, 0, 0, 0])
        >>> m = run.metrics()
        >>> bool(m["max |v| (m/s)"] < 0.2), m["steering saturated (% of time)"]   # little sway, no saturation
        (True, 0.0)
        >>> bool(run.metrics(after=10.0)["rms error to reference (m)"] < m["rms error to reference (m)"])
        True
        """
        keep = self.time >= after
        nu = self.nu[keep]
        out = {
            "max |v| (m/s)": float(np.abs(nu[:, 1]).max()),
            "max |w| (m/s)": float(np.abs(nu[:, 2]).max()),
            "max |sideslip| (deg)": float(np.degrees(np.abs(self.sideslip[keep])).max()),
            "max |angle of attack| (deg)": float(np.degrees(np.abs(self.angle_of_attack[keep])).max()),
            "steering saturated (% of time)": float(100.0 * np.mean(self.saturated[keep])),
            "roll saturated (% of time)": float(100.0 * np.mean(self.roll_saturated[keep])),
            "propeller saturated (% of time)": float(100.0 * np.mean(self.rpm_saturated[keep])),
            "max |roll| (deg)": float(np.degrees(np.abs(self.eta[keep, 3])).max()),
        }
        if self.reference_pose.size:
            error = np.linalg.norm(self.eta[keep, :3] - self.reference_pose[keep, :3], axis=1)
            out["final error to reference (m)"] = float(error[-1])
            out["rms error to reference (m)"] = float(np.sqrt(np.mean(error**2)))
        if kinematic is not None:
            # the kinematic run's position at this run's output times (it may have stopped earlier)
            tk = np.asarray(kinematic.time)
            q = np.asarray(kinematic.states)[:, :3]
            inside = keep & (self.time <= tk[-1])
            qk = np.column_stack([np.interp(self.time[inside], tk, q[:, j]) for j in range(3)])
            gap = np.linalg.norm(self.eta[inside, :3] - qk, axis=1)
            out["max distance to kinematic run (m)"] = float(gap.max()) if gap.size else float("nan")
        return out


def simulate_kinematic_control(
    controller,
    t_final: float,
    *,
    vehicle: Torpedo | None = None,
    reference=None,
    reference_parameters: Mapping | None = None,
    eta0=None,
    nu0=None,
    actuators0=None,
    initial_compensator=None,
    inner: InnerLoopGains | None = None,
    timepts=None,
    perturbation=None,
    seed: int = 0,
    rtol: float = 1e-7,
    atol: float = 1e-9,
    max_step: float = 0.5,
    max_steps: int = 5_000_000,
) -> KinematicControlResult:
    """``controller`` (any of :mod:`nonholonomic.control.controllers`) as the outer loop of the torpedo.

    Parameters
    ----------
    controller : Controller
        The outer law, evaluated at the torpedo's pose as if it were the kinematic AUV's state.
    t_final : float
        Horizon (s).
    vehicle : Torpedo, optional
        Default :func:`~nonholonomic.dynamics.torpedo` (a current is a property of the vehicle).
    reference : FlatReference, optional
        None for point stabilization (the origin).
    reference_parameters : mapping, optional
        Values of some of the reference's parameters, by name (the others keep their defaults).
    eta0, nu0 : (6,) arrays, optional
        Initial pose (default the reference's at t = 0, or the origin) and velocity (default rest).
    actuators0 : (5,) array, optional
        Initial fin angles and rpm (default zero).
    initial_compensator : array, optional
        The dynamic extension's start (default the controller's, from the reference at t = 0).
    inner : InnerLoopGains, optional
        The inner loop's gains (default ``InnerLoopGains()``).
    timepts : array, optional
        Output times (default every 0.1 s; with a perturbation, sample instants, default the samples
        nearest every 0.1 s).
    perturbation : Perturbation, optional
        None (default): the outer law runs continuously on the exact pose.  A
        :class:`~nonholonomic.robustness.Perturbation`: it runs as a digital controller
        (:mod:`~nonholonomic.dynamics.sampled_loop`) every ``period`` seconds on the pose measured with
        Gaussian noise of standard deviation ``noise`` (m and rad; one number or six, for ``eta``) and
        ``delay`` samples old; its command, times the actuator ``gain`` and within the ``saturation``
        limits of ``(v, omega_x, omega_y, omega_z)``, is held until the next sample; the perturbation's
        ``current`` (m/s, NED) adds to the vehicle's.
    seed : int
        Seed of the noise (and of the random gain error): the same seed gives the same run, bit for bit.
    rtol, atol : float, optional
        Relative and absolute tolerances of the DOP853 integrator.
    max_step : float, optional
        Largest step (s); with a perturbation, the sample period.
    max_steps : int, optional
        The run stops with status ``step_limit`` after this many steps (with a perturbation: within one
        sample interval).

    Examples
    --------
    >>> import nonholonomic as nh
    >>> law = nh.controllers.ApproximateLinearization(poles=[-0.5] * 6)
    >>> ref = torpedo_reference(1.5, 3.0, 60.0)
    >>> run = simulate_kinematic_control(law, 60.0, reference=ref, nu0=[1.5, 0, 0, 0, 0, 0],
    ...                                  eta0=[0.0, 2.0, 0.0, 0.0, 0.0, 0.0], actuators0=[0, 0, 0, 0, 900.0])
    >>> run.status, bool(run.metrics()["final error to reference (m)"] < 0.5)
    (<Status.COMPLETED: 'completed'>, True)

    The same loop as a digital controller at 20 Hz on a pose measured with 5 cm and 0.05 rad of noise:

    >>> noisy = nh.robustness.Perturbation(noise=0.05, period=0.05)
    >>> sampled = simulate_kinematic_control(law, 60.0, reference=ref, nu0=[1.5, 0, 0, 0, 0, 0],
    ...     eta0=[0.0, 2.0, 0.0, 0.0, 0.0, 0.0], actuators0=[0, 0, 0, 0, 900.0], perturbation=noisy, seed=3)
    >>> sampled.status, bool(sampled.metrics()["final error to reference (m)"] < 1.0)
    (<Status.COMPLETED: 'completed'>, True)
    """
    where = "simulate_kinematic_control"
    t_final = check_final_time(t_final, where=where)
    vehicle = vehicle or Torpedo()
    if not isinstance(vehicle, Torpedo):
        raise ArgumentError(where, "vehicle", "a Torpedo (nh.dynamics.torpedo())", vehicle)
    loop = compiled_kinematic_loop(controller, reference)
    p_outer = law_parameter_vector(loop, controller, reference, reference_parameters, where=where)
    p = np.concatenate(
        [parameter_vector(vehicle.parameters), inner_parameter_vector(vehicle.parameters, inner), p_outer]
    )
    if perturbation is not None:
        from ..core.validation import check_instance, check_integer
        from ..robustness.perturbation import Perturbation

        check_instance(perturbation, "perturbation", where=where, types=Perturbation)
        seed = check_integer(seed, "seed", where=where, minimum=0)
    times = _output_times(t_final, timepts, perturbation, where)
    y0 = _initial_state(
        loop, p, controller, reference, reference_parameters, vehicle,
        (eta0, nu0, actuators0, initial_compensator), where,
    )  # fmt: skip
    sides = _start_sides(loop, p, y0, where)
    if perturbation is not None:
        out_t, out_y, obs, status, message, event_time = _sampled(
            loop, p, y0, perturbation, seed, t_final, times, rtol, atol, max_steps, where
        )
    else:
        out_t, out_y, obs, status, message, event_time = _continuous(
            loop, p, y0, t_final, times, sides, rtol, atol, max_step, max_steps
        )
    pr = vehicle.parameters
    return KinematicControlResult(
        time=out_t,
        states=out_y[:, :N_STATES],
        inputs=obs[:, 4:9],
        status=status,
        message=message,
        event_time=event_time,
        state_names=STATE_NAMES,
        input_names=CONTROL_NAMES,
        current=(pr.current_speed, pr.current_direction),
        parameters=pr,
        observations=obs,
        fin_limit=pr.fin_limit,
        n_max=pr.propeller.n_max,
    )


def _output_times(t_final, timepts, perturbation, where):
    """The checked output times (default every 0.1 s); None for the sampled loop's own default."""
    if timepts is None and perturbation is not None:
        return None
    grid = np.linspace(0.0, t_final, int(round(t_final / 0.1)) + 1) if timepts is None else timepts
    return check_time_grid(grid, "timepts", where=where, stop=t_final)


def _initial_state(loop, p, controller, reference, reference_parameters, vehicle, starts, where):
    """The loop's checked initial state: pose, velocity, actuators, compensator, inner integrators."""
    from ..control.trajectories import SIGNAL_NAMES
    from .controls import check_controls

    eta0, nu0, actuators0, initial_compensator = starts
    signals0 = None
    if reference is not None:
        params = {**{str(k): v for k, v in reference.parameters.items()}, **dict(reference_parameters or {})}
        signals0 = reference.signal_function({sp.Symbol(k, real=True): v for k, v in params.items()})(0.0)
    if eta0 is None:
        eta0 = np.zeros(6)
        if reference is not None:  # the reference's pose at t = 0
            out = np.empty(len(OBSERVATION_NAMES))
            y_probe = np.zeros(loop.n)
            loop.observe(0.0, y_probe, p, out)
            eta0 = out[10:16].copy()
    eta0 = check_array(eta0, "eta0", where=where, shape=(6,))
    nu0 = np.zeros(6) if nu0 is None else check_array(nu0, "nu0", where=where, shape=(6,))
    act0 = np.zeros(5) if actuators0 is None else check_controls(
        actuators0, vehicle.parameters, where=where, name="actuators0"
    )  # fmt: skip
    xi0 = np.zeros(0)
    if loop.n_compensator:
        if initial_compensator is None:
            zero = np.zeros(len(SIGNAL_NAMES)) if signals0 is None else np.asarray(signals0, dtype=float)
            initial_compensator = controller.initial_compensator(zero)
        xi0 = check_array(
            initial_compensator, "initial_compensator", where=where, shape=(loop.n_compensator,)
        )
    return np.ascontiguousarray(np.concatenate([eta0, nu0, act0, xi0, np.zeros(4)]))


def _start_sides(loop, p, y0, where):
    """The signs of the loop's singular quantities at the start (a start within the margin is refused)."""
    g0 = np.empty(max(loop.n_events, 1))
    loop.events(0.0, y0, p, g0)
    if loop.n_events and np.any(np.abs(g0[: loop.n_events]) <= EVENT_MARGIN):
        k = int(np.argmax(np.abs(g0[: loop.n_events]) <= EVENT_MARGIN))
        expected = f"away from a singular configuration ({loop.event_descriptions[k]})"
        raise ArgumentError(where, "eta0", expected, y0[:6])
    return np.sign(g0[: loop.n_events]).astype(float) if loop.n_events else np.ones(1)


def _continuous(loop, p, y0, t_final, times, sides, rtol, atol, max_step, max_steps):
    from ..sim import dop853

    y_out = np.empty((times.size, loop.n))
    y_stop = np.empty(loop.n)
    code, n_out, t_stop, which, _ = dop853.integrate(
        loop.rhs, loop.events, loop.n_events, y0, p, 0.0, t_final, np.ascontiguousarray(times),
        rtol, atol, max_step, 0.0, sides, EVENT_MARGIN, _BOUND, max_steps, y_out, y_stop,
    )  # fmt: skip
    out_t, out_y = times[:n_out], y_out[:n_out]
    if code == dop853.COMPLETED:
        status, message, event_time = Status.COMPLETED, f"completed the horizon of {t_final:g} s", None
    elif code == dop853.EVENT:
        description = loop.event_descriptions[which]
        status, event_time = Status.SINGULAR, t_stop
        message = f"stopped at t = {t_stop:.5g} s: {description}"
        if "theta" in description:
            message += f" (|cos theta| = {PITCH_MARGIN:g})"
    else:
        status, message, event_time, _ = stop_status(code, t_stop, y_stop, max_steps)
    if code != dop853.COMPLETED and (n_out == 0 or out_t[-1] < t_stop):
        out_t = np.append(out_t, t_stop)
        out_y = np.vstack([out_y, y_stop])
    obs = np.empty((out_t.size, len(OBSERVATION_NAMES)))
    dop853.evaluate_along(loop.observe, np.ascontiguousarray(out_t), np.ascontiguousarray(out_y), p, obs)
    return out_t, out_y, obs, status, message, event_time


def _sampled(loop, p, y0, perturbation, seed, t_final, timepts, rtol, atol, max_steps, where):
    from ..sim import dop853
    from ..sim.sampled import LAW_EVENT, LAW_NONFINITE
    from .sampled_loop import run_sampled

    times, states, obs, code, t_stop, which = run_sampled(
        loop, p, y0, perturbation, seed, t_final, timepts, rtol=rtol, atol=atol, margin=EVENT_MARGIN,
        bound=_BOUND, max_steps=max_steps, where=where,
    )  # fmt: skip
    if code == dop853.COMPLETED:
        return times, states, obs, Status.COMPLETED, f"completed the horizon of {times[-1]:g} s", None
    if code == LAW_EVENT:
        description = loop.event_descriptions[which]
        message = f"stopped at t = {t_stop:.5g} s: the law at the measurement: {description}"
        return times, states, obs, Status.SINGULAR, message, t_stop
    if code == LAW_NONFINITE:
        message = f"stopped at t = {t_stop:.5g} s: the law's command at the measurement is not finite"
        return times, states, obs, Status.NONFINITE, message, t_stop
    status, message, event_time, _ = stop_status(code, t_stop, states[-1], max_steps)
    return times, states, obs, status, message, event_time
