"""The torpedo as an object: its parameters, its matrices, and :meth:`Torpedo.simulate`.

``simulate`` integrates the compiled model (:mod:`~nonholonomic.dynamics.rhs`) with the library's DOP853
(:mod:`nonholonomic.sim.dop853`), one constant stretch of the commands at a time, and returns a
:class:`TorpedoResult`: the shared :class:`~nonholonomic.sim.Result` with the pose ``eta``, the velocity
``nu``, the actuator states and the derived slip quantities.  A pitch angle reaching the Euler-angle
singularity stops the run with status ``singular`` and a message.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..core.errors import ArgumentError
from ..core.validation import check_array, check_final_time, check_scalar, check_time_grid
from ..sim.result import Result, Status
from .actuators import CONTROL_NAMES, rudder_and_planes  # noqa: F401 (doctests)
from .controls import ControlSchedule, check_controls
from .mass import added_mass_matrix, mass_matrix, rigid_body_mass_matrix
from .parameters import TorpedoParameters
from .rhs import N_STATES, parameter_vector

__all__ = ["STATE_NAMES", "Torpedo", "TorpedoResult", "torpedo"]

#: Names of the 17 states.
STATE_NAMES = (
    "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
    "delta_top", "delta_bottom", "delta_starboard", "delta_port", "n_rpm",
)  # fmt: skip
#: cos(theta) below this stops a run (the zyx Euler angles are singular at theta = +-90 deg).
PITCH_MARGIN = 1e-3
_BOUND = 1e9


def column_view(array: str, columns, doc: str) -> property:
    """A read-only property: the columns ``columns`` of the attribute ``array`` (time along axis 0)."""
    return property(lambda self: getattr(self, array)[:, columns], doc=doc)


@dataclass
class TorpedoResult(Result):
    """A run of the torpedo: :class:`~nonholonomic.sim.Result` plus named views of the states.

    ``states`` holds ``(eta, nu, fin angles, rpm)`` (17 columns), ``inputs`` the commands.

    Parameters
    ----------
    time, states, inputs, status, message, event_time, state_names, input_names
        As in :class:`~nonholonomic.sim.Result`.
    current : tuple of 2 float
        ``(speed, direction)`` of the current (m/s, rad towards which it flows).
    parameters : TorpedoParameters
        The vehicle that ran (for the derived quantities such as :attr:`relative_velocity`).

    Examples
    --------
    >>> run = torpedo().simulate([0, 0, 0, 0, 1525.0], 10.0, timepts=[0.0, 5.0, 10.0])
    >>> type(run).__name__, run.time.tolist(), run.state_names[:6]
    ('TorpedoResult', [0.0, 5.0, 10.0], ('x', 'y', 'z', 'phi', 'theta', 'psi'))
    >>> run.eta.shape, run.nu.shape, run.fins.shape, run.rpm.shape, run.current
    ((3, 6), (3, 6), (3, 4), (3,), (0.0, 0.0))
    """

    current: tuple[float, float] = (0.0, 0.0)  #: (speed, direction) of the current
    parameters: TorpedoParameters = field(default_factory=TorpedoParameters)

    eta = column_view("states", slice(0, 6), "(T, 6): x, y, z (NED, m), phi, theta, psi (rad).")
    nu = column_view("states", slice(6, 12), "(T, 6): u, v, w (m/s), p, q, r (rad/s) in body axes.")
    fins = column_view("states", slice(12, 16), "(T, 4): the fin angles (rad), in the control order.")
    rpm = column_view("states", 16, "(T,): the propeller's rpm.")

    @property
    def relative_velocity(self) -> np.ndarray:
        """(T, 3): ``(u_r, v_r, w_r)``, the velocity through the water in body axes.

        The current ``R(eta)^T v_c`` of :func:`~nonholonomic.dynamics.equations.current_velocity`,
        for every sample at once.
        """
        pr = self.parameters
        speed = pr.current_speed
        if speed == 0.0:
            return self.nu[:, :3].copy()
        vn, ve = speed * math.cos(pr.current_direction), speed * math.sin(pr.current_direction)
        phi, theta, psi = self.eta[:, 3], self.eta[:, 4], self.eta[:, 5]
        cf, sf, ct, st, cp, sp = (
            np.cos(phi),
            np.sin(phi),
            np.cos(theta),
            np.sin(theta),
            np.cos(psi),
            np.sin(psi),
        )
        # R^T (v_n, v_e, 0): the body components of the horizontal current
        current = np.column_stack(
            [cp * ct * vn + sp * ct * ve,
             (-sp * cf + cp * st * sf) * vn + (cp * cf + sf * st * sp) * ve,
             (sp * sf + cp * cf * st) * vn + (-cp * sf + st * sp * cf) * ve]
        )  # fmt: skip
        return self.nu[:, :3] - current

    @property
    def sideslip(self) -> np.ndarray:
        """(T,): ``beta = atan2(v_r, u_r)`` (rad), the horizontal slip through the water."""
        rel = self.relative_velocity
        return np.arctan2(rel[:, 1], rel[:, 0])

    @property
    def angle_of_attack(self) -> np.ndarray:
        """(T,): ``alpha = atan2(w_r, u_r)`` (rad), the vertical slip through the water."""
        rel = self.relative_velocity
        return np.arctan2(rel[:, 2], rel[:, 0])

    def kinematic_twin(self) -> np.ndarray:
        """(T, 6): the pose of the vehicle the kinematic model believes in, driven by the same
        ``(u, p, q, r)``.

        The kinematic AUV moves only along its body x axis.  With the same body rates its attitude is
        the torpedo's, so the two differ only by the slip ``int_0^t R(eta) (0, v, w) dt`` (trapezoidal
        rule on the output grid, vectorized): ``twin = eta - (slip, 0)``.

        Examples
        --------
        >>> run = torpedo().simulate(rudder_and_planes(0.1, 0.0, 1525.0), 30.0)
        >>> twin = run.kinematic_twin()
        >>> bool(np.allclose(twin[:, 3:], run.eta[:, 3:]))
        True
        >>> bool(np.linalg.norm(twin[-1, :3] - run.eta[-1, :3]) > 1.0)    # metres of slip after 30 s
        True
        """
        from .equations import rotation

        R = np.array([rotation(*e[3:]) for e in self.eta])
        lateral = np.einsum("tij,tj->ti", R[:, :, 1:], self.nu[:, 1:3])
        steps = 0.5 * (lateral[1:] + lateral[:-1]) * np.diff(self.time)[:, None]
        slip = np.vstack([np.zeros(3), np.cumsum(steps, axis=0)])
        twin = self.eta.copy()
        twin[:, :3] -= slip
        return twin

    @property
    def distance(self) -> np.ndarray:
        """(T,): the length of the path travelled (m), by the trapezoidal rule on the output grid."""
        steps = np.linalg.norm(np.diff(self.eta[:, :3], axis=0), axis=1)
        return np.concatenate([[0.0], np.cumsum(steps)])


class Torpedo:
    """The 6-DOF torpedo ``M nu' + C(nu) nu + D(nu) nu + g(eta) = tau`` (see :func:`torpedo`).

    Parameters
    ----------
    parameters : TorpedoParameters, optional
        The vehicle's data (default ``TorpedoParameters()``).

    Examples
    --------
    >>> from nonholonomic.dynamics.parameters import TorpedoParameters
    >>> Torpedo(TorpedoParameters(length=2.0))
    Torpedo(L=2 m, D=0.19 m, m=38.79 kg, current=0 m/s towards 0 deg)
    >>> bool(np.allclose(Torpedo().M, Torpedo().M_RB + Torpedo().M_A))
    True
    """

    def __init__(self, parameters: TorpedoParameters | None = None) -> None:
        self.parameters = parameters or TorpedoParameters()
        self._p = parameter_vector(self.parameters)

    def __repr__(self) -> str:
        pr = self.parameters
        return (
            f"Torpedo(L={pr.length:g} m, D={pr.diameter:g} m, m={pr.mass:.2f} kg, "
            f"current={pr.current_speed:g} m/s towards {math.degrees(pr.current_direction):g} deg)"
        )

    # ---------------------------------------------------------------- matrices
    @property
    def M_RB(self) -> np.ndarray:
        """Rigid-body mass matrix in the CO (6, 6)."""
        return rigid_body_mass_matrix(self.parameters)

    @property
    def M_A(self) -> np.ndarray:
        """Added-mass matrix (6, 6)."""
        return added_mass_matrix(self.parameters)

    @property
    def M(self) -> np.ndarray:
        """``M_RB + M_A`` (6, 6)."""
        return mass_matrix(self.parameters)

    def with_current(self, speed: float, direction: float = 0.0) -> Torpedo:
        """The same vehicle in a current of ``speed`` m/s flowing towards ``direction`` (rad from north).

        Parameters
        ----------
        speed : float
            Current speed (m/s), non-negative.
        direction : float, optional
            The direction it flows towards (rad from north, default 0).

        Returns
        -------
        Torpedo
            A new vehicle; this one is unchanged.

        Examples
        --------
        >>> torpedo().with_current(0.5, np.pi / 2)
        Torpedo(L=1.6 m, D=0.19 m, m=31.03 kg, current=0.5 m/s towards 90 deg)
        >>> torpedo().with_current(-1.0)
        Traceback (most recent call last):
        ...
        nonholonomic.core.errors.ArgumentError: Torpedo.with_current: speed must be ...; got -1.0
        """
        speed = check_scalar(speed, "speed", where="Torpedo.with_current", nonnegative=True)
        direction = check_scalar(direction, "direction", where="Torpedo.with_current")
        return Torpedo(self.parameters.with_current(speed, direction))

    def derivative(self, state, controls) -> np.ndarray:
        """The compiled ``y'`` (17,) at ``state`` (17,) under ``controls`` (5,).

        Parameters
        ----------
        state : array_like
            The 17 states of :data:`STATE_NAMES`.
        controls : array_like
            The five commands of :data:`~nonholonomic.dynamics.actuators.CONTROL_NAMES`, within the limits.

        Returns
        -------
        numpy.ndarray
            The derivative, from the compiled model (the same as
            :func:`~nonholonomic.dynamics.equations.state_derivative` in matrix form).

        Examples
        --------
        >>> from nonholonomic.dynamics.equations import state_derivative
        >>> y = np.zeros(17); y[6] = 2.0; y[16] = 1525.0
        >>> dy = torpedo().derivative(y, [0, 0, 0, 0, 1525.0])
        >>> bool(np.allclose(dy, state_derivative(y, [0, 0, 0, 0, 1525.0])))
        True
        """
        from .rhs import rhs

        y = check_array(state, "state", where="Torpedo.derivative", shape=(N_STATES,), labels=STATE_NAMES)
        c = check_controls(controls, self.parameters, where="Torpedo.derivative")
        p = self._p.copy()
        p[:5] = c
        out = np.empty(N_STATES)
        rhs(0.0, np.ascontiguousarray(y), p, out)
        return out

    # ---------------------------------------------------------------- simulation
    def simulate(
        self,
        controls,
        t_final: float,
        *,
        timepts=None,
        eta0=None,
        nu0=None,
        actuators0=None,
        rtol: float = 1e-9,
        atol: float = 1e-9,
        max_step: float = 1.0,
        max_steps: int = 2_000_000,
    ) -> TorpedoResult:
        """Integrate the torpedo from ``(eta0, nu0, actuators0)`` under ``controls`` up to ``t_final``.

        Parameters
        ----------
        controls : array_like (5,) or ControlSchedule
            ``(delta_top, delta_bottom, delta_starboard, delta_port, n_rpm)`` (rad, rpm), constant or
            piecewise constant; fins within +-15 deg, rpm within +-1525.
        t_final : float
            Horizon (s).
        timepts : array_like, optional
            Output times in ``[0, t_final]`` (default every 0.1 s).
        eta0, nu0 : array_like (6,), optional
            Initial pose and velocity (default at rest at the origin).
        actuators0 : array_like (5,), optional
            Initial fin angles and rpm (default zero).
        rtol, atol, max_step, max_steps
            Integrator settings.

        Examples
        --------
        >>> run = torpedo().simulate([0, 0, 0, 0, 1525.0], 60.0, timepts=[0.0, 60.0])
        >>> run.status, round(float(run.nu[-1, 0]), 2)        # steady surge at full rpm
        (<Status.COMPLETED: 'completed'>, 2.55)
        """
        where = "Torpedo.simulate"
        t_final = check_final_time(t_final, where=where)
        schedule = self._schedule(controls, where)
        if timepts is None:
            timepts = np.linspace(0.0, t_final, int(round(t_final / 0.1)) + 1)
        times = check_time_grid(timepts, "timepts", where=where, stop=t_final)
        y0 = self._initial_state(eta0, nu0, actuators0, where)
        rtol = check_scalar(rtol, "rtol", where=where, positive=True)
        atol = check_scalar(atol, "atol", where=where, positive=True)
        max_step = check_scalar(max_step, "max_step", where=where, positive=True)
        out_times, out_states, status, message, event_time = self._integrate(
            schedule, times, y0, t_final, (rtol, atol, max_step, max_steps)
        )
        return TorpedoResult(
            time=out_times,
            states=out_states,
            inputs=schedule.at(out_times),
            status=status,
            message=message,
            event_time=event_time,
            state_names=STATE_NAMES,
            input_names=CONTROL_NAMES,
            current=(self.parameters.current_speed, self.parameters.current_direction),
            parameters=self.parameters,
        )

    def _schedule(self, controls, where: str) -> ControlSchedule:
        """``controls`` as a checked ControlSchedule (a constant one for five numbers)."""
        if isinstance(controls, ControlSchedule):
            check_controls(controls.values, self.parameters, where=where, name="controls.values")
            return controls
        return ControlSchedule.constant(check_controls(controls, self.parameters, where=where))

    def _initial_state(self, eta0, nu0, actuators0, where: str) -> np.ndarray:
        """The checked 17 initial states (default at rest at the origin), away from the pitch singularity."""
        eta0 = np.zeros(6) if eta0 is None else check_array(eta0, "eta0", where=where, shape=(6,))
        nu0 = np.zeros(6) if nu0 is None else check_array(nu0, "nu0", where=where, shape=(6,))
        act0 = np.zeros(5) if actuators0 is None else check_controls(
            actuators0, self.parameters, where=where, name="actuators0"
        )  # fmt: skip
        if math.cos(eta0[4]) <= PITCH_MARGIN:
            raise ArgumentError(
                where,
                "eta0[4] (theta)",
                "away from +-pi/2 (the Euler angles are singular there)",
                float(eta0[4]),
            )
        return np.ascontiguousarray(np.concatenate([eta0, nu0, act0]))

    def _integrate(self, schedule, times, y, t_final, settings):
        """Integrate one constant stretch of the commands at a time; the samples, status and message."""
        from ..sim import dop853
        from ..sim.dop853 import Kernel
        from .rhs import events, rhs

        rtol, atol, max_step, max_steps = settings
        rhs_k, events_k = Kernel(rhs), Kernel(events)
        states = np.empty((times.size, N_STATES))
        written = 0
        status, message, event_time = Status.COMPLETED, f"completed the horizon of {t_final:g} s", None
        t_end = t_final
        sides, margin = np.ones(1), PITCH_MARGIN
        for start, end, command in schedule.segments(t_final):
            p = self._p.copy()
            p[:5] = command
            lo = np.searchsorted(times, start, side="left" if written == 0 else "right")
            lo = max(lo, written)
            hi = np.searchsorted(times, end, side="right")
            t_eval = np.ascontiguousarray(times[lo:hi])
            y_out = np.empty((t_eval.size, N_STATES))
            y_stop = np.empty(N_STATES)
            code, n_out, t_stop, which, _ = dop853.integrate(
                rhs_k, events_k, 1, y, p, start, end, t_eval, rtol, atol, max_step, 0.0,
                sides, margin, _BOUND, max_steps, y_out, y_stop,
            )  # fmt: skip
            states[written : written + n_out] = y_out[:n_out]
            written += n_out
            y = y_stop.copy()
            if code != dop853.COMPLETED:
                status, message, event_time, t_end = stop_status(code, t_stop, y_stop, max_steps)
                break
        out_times = times[:written]
        out_states = states[:written]
        if status != Status.COMPLETED and (written == 0 or out_times[-1] < t_end):
            out_times = np.append(out_times, t_end)
            out_states = np.vstack([out_states, y])
        return out_times, out_states, status, message, event_time


def stop_status(code: int, t_stop: float, y: np.ndarray, max_steps: int):
    """``(status, message, event time, end time)`` of a torpedo run the integrator stopped with ``code``."""
    from ..sim import dop853

    if code == dop853.EVENT:
        text = (
            f"stopped at t = {t_stop:.5g} s: the pitch angle reached the Euler-angle singularity "
            f"(|cos theta| = {PITCH_MARGIN:g}, theta = {y[4]:.4g} rad)"
        )
        return Status.SINGULAR, text, t_stop, t_stop
    if code == dop853.DIVERGED:
        return Status.DIVERGED, f"diverged: |state| reached {_BOUND:g} at t = {t_stop:.5g} s", t_stop, t_stop
    if code == dop853.STEP_LIMIT:
        return Status.STEP_LIMIT, f"stopped at t = {t_stop:.5g} s after {max_steps} steps", t_stop, t_stop
    if code == dop853.NONFINITE:
        return (
            Status.NONFINITE,
            f"stopped at t = {t_stop:.5g} s: the derivative is not finite",
            t_stop,
            t_stop,
        )
    return (
        Status.DIVERGED,
        f"diverged: the step size fell below round-off at t = {t_stop:.5g} s",
        t_stop,
        t_stop,
    )


def torpedo(parameters: TorpedoParameters | None = None, *, current_speed: float = 0.0,
            current_direction: float = 0.0) -> Torpedo:  # fmt: skip
    """The REMUS-100-based torpedo of Fossen's handbook (Sec. 8.4.2) and Python Vehicle Simulator.

    Parameters
    ----------
    parameters : TorpedoParameters, optional
        The vehicle's data (default: the reference's).
    current_speed, current_direction : float
        An optional ocean current, constant in NED (m/s; rad, the direction it flows towards).

    Examples
    --------
    >>> auv = torpedo()
    >>> auv
    Torpedo(L=1.6 m, D=0.19 m, m=31.03 kg, current=0 m/s towards 0 deg)
    >>> bool(np.all(np.linalg.eigvalsh(auv.M) > 0))
    True
    """
    from ..core.validation import check_scalar

    current_speed = check_scalar(current_speed, "current_speed", where="torpedo", nonnegative=True)
    current_direction = check_scalar(current_direction, "current_direction", where="torpedo")
    vehicle = Torpedo(parameters)
    if current_speed or current_direction:
        vehicle = vehicle.with_current(current_speed, current_direction)
    return vehicle
