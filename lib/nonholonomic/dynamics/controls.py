"""Control signals of the torpedo: constant commands and piecewise-constant schedules.

A :class:`ControlSchedule` holds switch times ``0 = t_0 < t_1 < ...`` and the five commands
``(delta_top, delta_bottom, delta_starboard, delta_port, n_rpm)`` that hold from each switch to the
next.  The vehicle integrates each constant stretch separately (restarting the integrator at the
switches), so the steps cost no accuracy.  :func:`reference_steps` is the reference simulator's
default torpedo scenario.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.errors import ArgumentError
from ..core.validation import check_array, check_time_grid
from .actuators import CONTROL_NAMES, rudder_and_planes
from .parameters import TorpedoParameters

__all__ = ["ControlSchedule", "check_controls", "reference_steps"]


def check_controls(
    values, parameters: TorpedoParameters, *, where: str, name: str = "controls"
) -> np.ndarray:
    """Commands ``(..., 5)`` as floats: finite, fins within the fin limit, rpm within the propeller's.

    Parameters
    ----------
    values : array_like
        One command (5,) or an array of them (..., 5), in the order of
        :data:`~nonholonomic.dynamics.actuators.CONTROL_NAMES`.
    parameters : TorpedoParameters
        The vehicle whose limits apply.
    where : str
        The function named in error messages.
    name : str, optional
        The argument's name in error messages.

    Returns
    -------
    numpy.ndarray
        The commands as a float array of the same shape.

    Raises
    ------
    ArgumentError
        For a wrong shape, a value that is not finite, or a command beyond its limit.

    Examples
    --------
    >>> check_controls([0.0, 0.0, 0.0, 0.0, 2000.0], TorpedoParameters(), where="demo")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: demo: controls[4] (n_rpm) must be within +-1525 rpm ...; got ...
    >>> check_controls([[0.1, -0.1, 0.0, 0.0, 100.0]], TorpedoParameters(), where="demo").shape
    (1, 5)
    """
    array = check_array(values, name, where=where, shape=(..., 5), labels=CONTROL_NAMES)
    rows = array.reshape(-1, 5)
    limit = parameters.fin_limit
    for j in range(4):
        bad = np.abs(rows[:, j]) > limit * (1 + 1e-12)
        if bad.any():
            raise ArgumentError(
                where,
                f"{name}[{j}] ({CONTROL_NAMES[j]})",
                f"within +-{limit:.6g} rad (+-{math.degrees(limit):g} deg, the fin limit)",
                float(rows[bad, j][0]),
            )
    n_max = parameters.propeller.n_max
    bad = np.abs(rows[:, 4]) > n_max
    if bad.any():
        raise ArgumentError(
            where,
            f"{name}[4] (n_rpm)",
            f"within +-{n_max:g} rpm (the propeller's limit)",
            float(rows[bad, 4][0]),
        )
    return array


@dataclass(frozen=True)
class ControlSchedule:
    """Piecewise-constant commands: ``values[k]`` holds on ``[times[k], times[k + 1])``.

    Parameters
    ----------
    times : array_like
        Switch times (s), increasing, starting at 0; the last value holds to the end of the run.
    values : array_like
        One row of the five commands per switch time, shape ``(len(times), 5)``.

    Raises
    ------
    ArgumentError
        For times that do not start at 0 or do not increase, or values of the wrong shape.

    Examples
    --------
    >>> s = reference_steps()
    >>> s.times.tolist(), s.at(75.0).round(4).tolist()
    ([0.0, 50.0, 100.0], [0.0873, -0.0873, 0.0, 0.0, 1525.0])
    >>> ControlSchedule(np.array([1.0]), np.zeros((1, 5)))
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: ControlSchedule: times must be a grid starting at 0; got 1.0
    """

    times: np.ndarray
    values: np.ndarray

    def __post_init__(self) -> None:
        times = check_time_grid(self.times, "times", where="ControlSchedule", start=0.0)
        if times[0] != 0.0:
            raise ArgumentError("ControlSchedule", "times", "a grid starting at 0", float(times[0]))
        values = check_array(
            self.values, "values", where="ControlSchedule", shape=(None, 5), labels=CONTROL_NAMES
        )
        if values.shape[0] != times.size:
            raise ArgumentError(
                "ControlSchedule", "values", f"one row of 5 commands per switch time ({times.size})",
                received_text=f"{values.shape[0]} rows",
            )  # fmt: skip
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "values", values)

    @classmethod
    def constant(cls, controls) -> ControlSchedule:
        """One command for the whole run.

        Parameters
        ----------
        controls : array_like
            The five commands.

        Examples
        --------
        >>> s = ControlSchedule.constant([0.1, -0.1, 0.0, 0.0, 1000.0])
        >>> s.times.tolist(), s.values.shape
        ([0.0], (1, 5))
        """
        from ..core.validation import check_array

        where = "ControlSchedule.constant"
        controls = check_array(
            controls, "controls", where=where, shape=(len(CONTROL_NAMES),), labels=CONTROL_NAMES
        )
        return cls(np.array([0.0]), controls[None, :])

    def at(self, t) -> np.ndarray:
        """The commands at time(s) ``t`` (right-continuous: the new value holds from its switch time).

        Parameters
        ----------
        t : float or array_like
            Times (s); before 0 the first value holds.

        Returns
        -------
        numpy.ndarray
            Shape (5,) for a scalar time, ``(*t.shape, 5)`` for an array.

        Examples
        --------
        >>> reference_steps().at([49.9, 50.0])[:, 2:4].round(4)   # the stern planes centre at 50 s
        array([[ 0.0873, -0.0873],
               [-0.    ,  0.    ]])
        """
        from ..core.validation import check_array

        t = check_array(t, "t", where="ControlSchedule.at")
        index = np.searchsorted(self.times, t, side="right") - 1
        return self.values[np.clip(index, 0, None)]

    def segments(self, t_final: float) -> list[tuple[float, float, np.ndarray]]:
        """``(start, end, commands)`` of the constant stretches that cover ``[0, t_final]``.

        Parameters
        ----------
        t_final : float
            The end of the run (s); switches at or after it are left out, the last stretch is cut there.

        Examples
        --------
        >>> [(start, end) for start, end, _ in reference_steps().segments(120.0)]
        [(0.0, 50.0), (50.0, 100.0), (100.0, 120.0)]
        >>> [(start, end) for start, end, _ in reference_steps().segments(30.0)]
        [(0.0, 30.0)]
        """
        from ..core.validation import check_final_time

        t_final = check_final_time(t_final, where="ControlSchedule.segments")
        out = []
        for k, start in enumerate(self.times):
            if start >= t_final:
                break
            end = self.times[k + 1] if k + 1 < self.times.size else t_final
            out.append((float(start), float(min(end, t_final)), self.values[k]))
        return out


def reference_steps(
    delta_r: float = math.radians(5.0),
    delta_s: float = math.radians(-5.0),
    n_rpm: float = 1525.0,
    *,
    rudder_off: float = 100.0,
    planes_off: float = 50.0,
) -> ControlSchedule:
    """The reference simulator's default torpedo scenario: rudders and stern planes held, then centred.

    ``(d_r, -d_r, -d_s, d_s, n)`` with the rudders at ``delta_r`` until ``rudder_off`` seconds and the
    stern planes at ``delta_s`` until ``planes_off`` seconds (5 deg and -5 deg, 1525 rpm, 100 s and 50 s in
    the reference): a starboard turn and a climb, then straight and level.

    Parameters
    ----------
    delta_r : float, optional
        Rudder angle (rad), default 5 deg.
    delta_s : float, optional
        Stern-plane angle (rad), default -5 deg (a climb).
    n_rpm : float, optional
        Propeller command (rpm), held throughout.
    rudder_off : float, optional
        When the rudders return to 0 (s).
    planes_off : float, optional
        When the stern planes return to 0 (s).

    Returns
    -------
    ControlSchedule
        Switches at 0, ``planes_off`` and ``rudder_off`` (merged when equal).

    Examples
    --------
    >>> s = reference_steps(0.1, -0.05, 1200.0, rudder_off=20.0, planes_off=20.0)
    >>> s.times.tolist()
    [0.0, 20.0]
    >>> s.values.round(2).tolist()
    [[0.1, -0.1, 0.05, -0.05, 1200.0], [0.0, -0.0, -0.0, 0.0, 1200.0]]
    """
    switches = sorted({0.0, float(planes_off), float(rudder_off)})
    values = []
    for t in switches:
        dr = delta_r if t < rudder_off else 0.0
        ds = delta_s if t < planes_off else 0.0
        values.append(rudder_and_planes(dr, ds, n_rpm))
    return ControlSchedule(np.array(switches), np.array(values))
