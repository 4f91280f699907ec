"""Path following for the AUV along a geometric 3-D path, the path parameter a state (seed §2.1, §5.2).

*Trajectory tracking* asks the vehicle to be at ``p_d(t)`` at time t; *path following* only asks it to be on
the curve ``p_d(lambda)``, at a speed of its own choosing.  The law here:

* the vehicle keeps its surge speed ``v = V``;
* the path parameter is a state that slides along the curve to the point abeam of the vehicle,
  ``lambda' = (V <b, T> + k_lambda <p - p_d(lambda), T>) / |p_d'(lambda)|`` with b the body x axis (the
  direction of motion) and T the path's unit tangent, so the along-track error ``<p - p_d, T>`` decays;
* the direction of motion is steered towards a line-of-sight direction
  ``d = a / |a|``, ``a = Delta T + (p_d(lambda) - p)`` (look-ahead distance Delta), with the world angular
  velocity ``omega = d x d' + k_b (b x d)``: the feed-forward ``d x d' = d x a' / |a|`` (a' along the closed
  loop: ``a' = (Delta T' + p_d') lambda' - V b``) keeps b on d once it is there, and ``k_b (b x d)`` brings
  it there (``b' = omega x b``);
* the roll rate about b, which does not move b, keeps the roll angle at zero: ``phi' = -k_phi phi``.

The law is a sympy column of the states ``(q, lambda)`` and of named gains, so the closed loop compiles
once (:func:`nonholonomic.sim.simulation.simulate`) and gains and speeds change without recompiling.
:class:`HelixPath` is the example path, a helix around the x axis (whose chained coordinates stay defined:
the vehicle never heads across the x axis); :meth:`HelixPath.reference` gives the same curve as a timed
reference for the tracking controllers of Chapter 4.

Examples
--------
>>> import numpy as np
>>> helix = HelixPath(radius=1.0, wavenumber=0.5)
>>> follower = PathFollower(helix)
>>> run = follower.simulate([0, 1.5, 0.5, 0, 0, 0], 40.0)
>>> bool(helix.distance(run.states[-1, :3]) < 1e-3)
True
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from ..core.system import DriftlessSystem
from ..core.validation import check_array, check_keywords, check_scalar
from ..models import auv, rotation_matrix

__all__ = ["HelixPath", "PathFollower"]


class HelixPath:
    """The helix ``p(lambda) = (lambda, r cos(k lambda), r sin(k lambda))`` around the x axis.

    Parameters
    ----------
    radius : float
        r, in metres.
    wavenumber : float
        k, in rad/m: one turn every ``2 pi / k`` metres along x.  ``r k < 1`` keeps the path's slope
        below 45 degrees.

    Examples
    --------
    >>> h = HelixPath(radius=1.0, wavenumber=0.5)
    >>> h.point(np.array([0.0, np.pi])).round(6) + 0.0
    array([[0.      , 1.      , 0.      ],
           [3.141593, 0.      , 1.      ]])
    >>> round(h.distance(np.array([2.0, 0.0, 0.0])), 6) == round(h.distance(np.array([5.0, 0.0, 0.0])), 6)
    True
    """

    def __init__(self, radius: float = 1.0, wavenumber: float = 0.5) -> None:
        self.radius = check_scalar(radius, "radius", where="HelixPath", positive=True)
        self.wavenumber = check_scalar(wavenumber, "wavenumber", where="HelixPath", positive=True)
        self.parameter = sp.Symbol("lam", real=True)
        lam, r, k = self.parameter, self.radius, self.wavenumber
        self.expression = sp.Matrix([lam, r * sp.cos(k * lam), r * sp.sin(k * lam)])
        #: |p'(lambda)|: constant for a helix
        self.speed_factor = float(np.sqrt(1.0 + (r * k) ** 2))

    def point(self, lam) -> np.ndarray:
        """p(lambda) for an array of parameters, shape (N, 3).

        Parameters
        ----------
        lam : float or array_like
            Path parameters (m along x); a scalar gives shape (3,).

        Examples
        --------
        >>> HelixPath(radius=2.0, wavenumber=0.5).point(np.pi).round(6)   # half a turn at lambda = pi
        array([3.141593, 0.      , 2.      ])
        """
        from ..core.validation import check_array

        lam = check_array(lam, "lam", where="HelixPath.point")
        r, k = self.radius, self.wavenumber
        return np.stack([lam, r * np.cos(k * lam), r * np.sin(k * lam)], axis=-1)

    def closest_parameter(self, p) -> np.ndarray:
        """The parameter of the closest point of the path (Newton's method from lambda = x).

        Newton's method on ``d/dlambda |p - p(lambda)|^2 / 2 = 0``, with steps clipped at 0.5: the local
        minimum nearest to ``lambda = x``, which is the global one for points near the path.

        Parameters
        ----------
        p : array_like
            A point (3,) or points (N, 3), in metres.

        Returns
        -------
        numpy.ndarray
            The parameters, shape ``()`` or ``(N,)``.

        Examples
        --------
        >>> h = HelixPath(radius=1.0, wavenumber=0.5)
        >>> lam = h.closest_parameter([2.0, 0.0, 1.5])
        >>> round(float(lam), 6)
        2.304742
        >>> bool(abs(np.dot([2.0, 0.0, 1.5] - h.point(lam), [1.0, -0.5 * np.sin(0.5 * lam),
        ...                                                    0.5 * np.cos(0.5 * lam)])) < 1e-12)
        True
        """
        from ..core.validation import check_array

        p = check_array(p, "p", where="HelixPath.closest_parameter", shape=(..., 3), labels=("x", "y", "z"))
        r, k = self.radius, self.wavenumber
        lam = p[..., 0].copy()
        for _ in range(30):
            c, s = np.cos(k * lam), np.sin(k * lam)
            # f = d/dlam |p - p(lam)|^2 / 2 = -(p - p(lam)) . p'(lam)
            dx, dy, dz = p[..., 0] - lam, p[..., 1] - r * c, p[..., 2] - r * s
            f = -(dx + dy * (-r * k * s) + dz * (r * k * c))
            df = 1.0 + (r * k) ** 2 - (dy * (-r * k * k * c) + dz * (-r * k * k * s))
            step = f / np.where(np.abs(df) > 1e-12, df, 1e-12)
            lam = lam - np.clip(step, -0.5, 0.5)
            if np.all(np.abs(step) < 1e-13):
                break
        return lam

    def distance(self, p) -> np.ndarray | float:
        """Distance from points p (shape (3,) or (N, 3)) to the path.

        Parameters
        ----------
        p : array_like
            As for :meth:`closest_parameter`.

        Returns
        -------
        float or numpy.ndarray
            A float for one point, shape (N,) for several.

        Examples
        --------
        >>> h = HelixPath(radius=1.0, wavenumber=0.5)
        >>> h.distance([0.0, 1.0, 0.0]), h.distance([[0.0, 2.0, 0.0], [0.0, 0.0, 0.0]]).tolist()
        (0.0, [1.0, 1.0])
        """
        from ..core.validation import check_array

        p = check_array(p, "p", where="HelixPath.distance", shape=(..., 3), labels=("x", "y", "z"))
        d = np.linalg.norm(p - self.point(self.closest_parameter(p)), axis=-1)
        return float(d) if d.ndim == 0 else d

    def reference(self, speed: float):
        """The same curve travelled at ``speed`` m/s from lambda = 0, as a timed reference.

        A :class:`~nonholonomic.control.trajectories.FlatReference`.

        Flat outputs of the AUV's chained form: ``x1 = x = c t``, ``x3 = y``, ``x5 = z``, ``x6 = 0`` with
        ``c = speed / |p'|`` (so that the speed along the curve is ``speed``).

        Parameters
        ----------
        speed : float
            Speed along the curve (m/s), positive.

        Examples
        --------
        >>> ref = HelixPath(radius=1.0, wavenumber=0.5).reference(0.5)
        >>> ref.name
        'helix at 0.5 m/s'
        >>> ref.original_states([0.0]).round(4) + 0.0     # at (0, r, 0), diving: z grows, theta < 0
        array([[ 0.    ,  1.    ,  0.    ,  0.    , -0.4636,  0.    ]])
        """
        from ..control.trajectories import TIME, FlatReference

        speed = check_scalar(speed, "speed", where="HelixPath.reference", positive=True)
        c = speed / self.speed_factor
        lam = c * TIME
        r, k = self.radius, self.wavenumber
        return FlatReference(
            lam, r * sp.cos(k * lam), r * sp.sin(k * lam), sp.Integer(0), name=f"helix at {speed:g} m/s"
        )

    def __repr__(self) -> str:
        return f"HelixPath(radius={self.radius:g}, wavenumber={self.wavenumber:g})"


@dataclass
class PathFollower:
    """The path-following closed loop of the module docstring for the AUV on a :class:`HelixPath`.

    Parameters
    ----------
    path : HelixPath
        The path to follow.
    speed : float
        Surge speed V (m/s).
    lookahead : float
        Delta (m).
    gains : dict, optional
        ``k_lambda`` (1/s), ``k_b`` (1/s), ``k_phi`` (1/s); defaults 1.0, 2.0, 2.0.

    Raises
    ------
    ArgumentError
        For a speed, look-ahead or gain that is not a positive number.
    ValueError
        For an unknown gain name.

    Attributes
    ----------
    system : DriftlessSystem
        The AUV with the path parameter: states ``(x, y, z, phi, theta, psi, lam)``, inputs
        ``(v, wx, wy, wz, lam_rate)``; the speed, look-ahead and gains are its parameters.
    law : sympy.Matrix
        The inputs as functions of the states and parameters.

    Examples
    --------
    >>> follower = PathFollower(HelixPath(radius=1.0, wavenumber=0.5), speed=0.5, gains={"k_b": 3.0})
    >>> follower.system.state_names, follower.system.inputs[-1]
    (('x', 'y', 'z', 'phi', 'theta', 'psi', 'lam'), 'lam_rate')
    >>> follower.law[0]                   # the surge speed is the parameter V
    V
    >>> follower.gains
    {'k_lambda': 1.0, 'k_b': 3.0, 'k_phi': 2.0}
    """

    path: HelixPath
    speed: float = 0.5
    lookahead: float = 1.0
    gains: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        where = "PathFollower"
        self.speed = check_scalar(self.speed, "speed", where=where, positive=True)
        self.lookahead = check_scalar(self.lookahead, "lookahead", where=where, positive=True)
        defaults = {"k_lambda": 1.0, "k_b": 2.0, "k_phi": 2.0}
        unknown = set(self.gains) - set(defaults)
        if unknown:
            from ..core.errors import ArgumentError

            raise ArgumentError(
                where, "gains", f"names among {sorted(defaults)}", received_text=repr(sorted(unknown))
            )
        self.gains = {
            **defaults,
            **{k: check_scalar(v, k, where=where, positive=True) for k, v in self.gains.items()},
        }
        self.vehicle = auv()
        self.system, self.law = _build(self.vehicle, self.path, self.speed, self.lookahead, self.gains)

    def parameters(self, **overrides) -> dict:
        """Parameter values for :func:`nonholonomic.sim.simulation.simulate` (speed, lookahead, gains).

        Parameters
        ----------
        **overrides : float
            New values by name (``V``, ``Delta``, ``k_lambda``, ``k_b``, ``k_phi``) for this call.

        Returns
        -------
        dict
            Keyed by the system's parameter symbols.

        Examples
        --------
        >>> follower = PathFollower(HelixPath())
        >>> follower.parameters()
        {V: 0.5, Delta: 1.0, k_lambda: 1.0, k_b: 2.0, k_phi: 2.0}
        >>> follower.parameters(V=1.0)
        {V: 1.0, Delta: 1.0, k_lambda: 1.0, k_b: 2.0, k_phi: 2.0}
        """
        values = {"V": self.speed, "Delta": self.lookahead, **self.gains}
        overrides = check_keywords(overrides, values, where="PathFollower.parameters", of="the path follower")
        for name, value in overrides.items():
            values[name] = check_scalar(value, name, where="PathFollower.parameters", positive=True)
        return {p: values[p.name] for p in self.system.parameters}

    def simulate(self, q0, t_final: float, *, lam0: float | None = None, timepts=None, **overrides):
        """Run the closed loop from the AUV state q0 (and lambda0, default the closest point of the path).

        Parameters
        ----------
        q0 : array_like
            The AUV's initial state ``(x, y, z, phi, theta, psi)``.
        t_final : float
            Horizon (s).
        lam0 : float, optional
            Initial path parameter (default :meth:`HelixPath.closest_parameter` of the start).
        timepts : array_like, optional
            Output times (default that of :func:`~nonholonomic.sim.simulation.simulate`).
        **overrides : float
            Change the speed ``V``, the look-ahead ``Delta`` or a gain for this run (without recompiling).

        Returns
        -------
        Result
            The run of the 7 states ``(q, lambda)``.

        Examples
        --------
        >>> helix = HelixPath(radius=1.0, wavenumber=0.5)
        >>> follower = PathFollower(helix)
        >>> run = follower.simulate([0, 1.5, 0.5, 0, 0, 0], 10.0, timepts=[0.0, 5.0, 10.0])
        >>> run.status, bool(helix.distance(run.states[-1, :3]) < 0.01)   # started off the path
        (<Status.COMPLETED: 'completed'>, True)
        >>> fast = follower.simulate([0, 1.5, 0.5, 0, 0, 0], 10.0, timepts=[0.0, 10.0], V=1.0)
        >>> bool(fast.states[-1, 0] > run.states[-1, 0])    # twice the speed: further along x
        True
        """
        from ..sim.simulation import simulate

        q0 = check_array(q0, "q0", where="PathFollower.simulate", shape=(6,))
        lam0 = float(self.path.closest_parameter(q0[:3])) if lam0 is None else float(lam0)
        return simulate(
            self.system,
            np.append(q0, lam0),
            t_final,
            self.law,
            timepts=timepts,
            rtol=1e-9,
            atol=1e-11,
            parameters=self.parameters(**overrides),
        )


def _build(vehicle: DriftlessSystem, path: HelixPath, speed, lookahead, gains):
    q = vehicle.states
    x, y, z, phi, theta, psi = q
    lam = path.parameter
    V, Delta, k_lam, k_b, k_phi = sp.symbols("V Delta k_lambda k_b k_phi", positive=True)
    R = rotation_matrix(phi, theta, psi)
    b = R[:, 0]
    p = sp.Matrix([x, y, z])
    pd = path.expression
    tangent = pd.diff(lam) / path.speed_factor
    error = pd - p
    lam_rate = (V * b.dot(tangent) - k_lam * error.dot(tangent)) / path.speed_factor
    aim = Delta * tangent + error
    norm = sp.sqrt(aim.dot(aim))
    d = aim / norm
    # along the closed loop (p' = V b, lambda' = lam_rate): aim' = (Delta T' + p_d') lambda' - V b, and
    # d x d' = d x aim' / |aim| (the component of aim' along d does not turn d)
    aim_rate = (Delta * tangent.diff(lam) + pd.diff(lam)) * lam_rate - V * b
    omega_world = d.cross(aim_rate) / norm + k_b * b.cross(d)
    omega_body = R.T * omega_world
    wy, wz = omega_body[1], omega_body[2]
    # roll: phi' = wx + sin(phi) tan(theta) wy + cos(phi) tan(theta) wz = -k_phi phi
    wx = -k_phi * phi - sp.sin(phi) * sp.tan(theta) * wy - sp.cos(phi) * sp.tan(theta) * wz
    fields = [sp.Matrix([*f, 0]) for f in vehicle.fields] + [sp.Matrix([0] * 6 + [1])]
    system = DriftlessSystem(
        (*q, lam),
        fields,
        inputs=(*vehicle.inputs, "lam_rate"),
        parameters={
            V: speed,
            Delta: lookahead,
            k_lam: gains["k_lambda"],
            k_b: gains["k_b"],
            k_phi: gains["k_phi"],
        },
        name="auv with path parameter",
        state_ranges={**vehicle.state_ranges, "lam": (-3.0, 3.0)},
        units={**{k: v for k, v in vehicle.units.items() if v}, "lam": "m", "lam_rate": "m/s"},
    )
    law = sp.Matrix([V, wx, wy, wz, lam_rate])
    return system, law
