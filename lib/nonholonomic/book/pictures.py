"""The pictures a reader expects, drawn by code from the library's own objects.

* :func:`auv_frames` - the inertial frame (north-east-down) and the vehicle's body axes n, s, a;
* :func:`car_geometry` - the kinematic car: wheelbase l, heading theta, steering angle phi, the two
  no-slip directions;
* :func:`vector_fields` - the input fields g1, g2 and their bracket [g1, g2] of the unicycle or the car
  as arrows in the (x, y) plane at fixed angles (bracket by :func:`nonholonomic.core.lie.bracket`, evaluated
  by
  the compiled numerics, never typed in), optionally next to the switching loop whose net motion is
  eps^2 [g1, g2];
* :func:`power_phase_portrait` - the averaged flow of (z1, z2) under the time-varying law of seed §4.5
  (:func:`nonholonomic.analysis.averaging.averaged_drift`) with simulated closed-loop
  trajectories on top;
* :func:`pd_phase_portrait` - the error law e'' + kv e' + kp e = 0 of the dynamic extension in the
  (e, e') plane, with the line where the compensator state zeta1 = u_d1 + e' vanishes;
* :func:`pole_plot` - chosen closed-loop poles in the complex plane, the stable half-plane shaded.

Every function returns the matplotlib Figure (drawn into ``ax`` when one is given) and uses
:func:`nonholonomic.book.plotting.book_style`.

Usage
-----
>>> import nonholonomic.book.pictures as pictures
>>> fig = pictures.pole_plot({"approximate linearization": [-2] * 6, "seed's (4.19)": [2, 2, -2, -2, -2, -2]})
>>> fig.axes[0].get_xlabel()
'Re s [1/s]'
>>> fig = pictures.vector_fields("unicycle", theta=0.5)
>>> [ax.get_title().splitlines()[0] for ax in fig.axes]
['g1', 'g2', '[g1,g2]']
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np

from .plotting import BOOK_COLORS, book_style

__all__ = [
    "auv_frames",
    "car_geometry",
    "field_values",
    "pd_phase_portrait",
    "pole_plot",
    "power_phase_portrait",
    "vector_fields",
]


def _axes(ax, figsize, projection=None):
    if ax is not None:
        return ax.figure, ax
    fig = plt.figure(figsize=figsize)
    return fig, fig.add_subplot(projection=projection)


# ---------------------------------------------------------------------------------------------- frames
def auv_frames(q: Sequence[float] = (2.0, 1.5, 1.0, 0.5, -0.35, 0.6), *, length: float = 1.6, ax=None):
    """The inertial frame (X north, Y east, Z down, at the surface) and the vehicle with its body axes.

    The vehicle is drawn at ``q = (x, y, z, phi, theta, psi)`` by
    :func:`nonholonomic.book.viewer.vehicle_faces`;
    its axes n, s, a are the columns of the model's R (:func:`nonholonomic.book.viewer.body_axes`), with the
    position vector p from the inertial origin.  The display is not mirrored (y and z inverted together).

    Parameters
    ----------
    q : sequence of 6 floats, optional
        The vehicle's state ``(x, y, z, phi, theta, psi)`` in metres and radians.
    length : float, default 1.6
        The hull's length in metres (the body axes are drawn in proportion).
    ax : matplotlib.axes.Axes, optional
        Where to draw (3-D axes) (default: a new figure).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = auv_frames()
    >>> sorted(t.get_text() for t in fig.axes[0].texts)
    ['X (north)', 'Y (east)', 'Z (down)', 'a', 'n', 'p', 's']
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from ..core.validation import check_array, check_positive
    from .viewer import AXIS_COLORS, body_axes, hull, vehicle_faces

    q = check_array(q, "q", where="auv_frames", shape=(6,), labels=("x", "y", "z", "phi", "theta", "psi"))
    length = check_positive(length, "length", where="auv_frames")
    with plt.rc_context(book_style()):
        fig, ax = _axes(ax, (6.5, 5.2), "3d")
        p, R = q[:3], body_axes(q)
        faces = vehicle_faces(q, length)
        n_hull = len(hull(length)[0])
        colors = np.array(
            [[0.85, 0.87, 0.91, 1.0]] * n_hull + [[0.90, 0.62, 0.0, 1.0]] * (len(faces) - n_hull)
        )
        ax.add_collection3d(Poly3DCollection(faces, facecolor=colors, edgecolor="#555555", linewidth=0.1))
        reach = 1.4
        for k, name in enumerate(("X (north)", "Y (east)", "Z (down)")):
            tip = reach * np.eye(3)[k]
            ax.plot(*np.c_[np.zeros(3), tip], color="#333333", lw=1.8)
            ax.text(*(1.12 * tip), name, color="#333333", fontsize=9)
        ax.plot(*np.c_[np.zeros(3), p], ":", color="#777777", lw=1.2)
        ax.text(*(0.5 * p), "p", color="#555555", fontsize=9)
        for k, (name, color) in enumerate(AXIS_COLORS.items()):
            tip = p + (1.0 if name == "n" else 0.8) * length * R[:, k]
            ax.plot(*np.c_[p, tip], color=color, lw=2.4)
            ax.text(*(p + 1.12 * (tip - p)), name, color=color, fontsize=11, fontweight="bold")
        points = np.vstack([np.zeros(3), faces.reshape(-1, 3), p + 1.2 * length * R.T])
        low, high = points.min(axis=0) - 0.3, points.max(axis=0) + 0.3
        low = np.minimum(low, -0.3)
        ax.set_xlim(low[0], high[0])
        ax.set_ylim(high[1], low[1])
        ax.set_zlim(high[2], low[2])
        ax.set_box_aspect(high - low)
        ax.view_init(elev=22, azim=-60)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m] (depth)")
        phi, theta, psi = np.degrees(q[3:])
        ax.set_title(
            "inertial frame (north-east-down) and body axes [n s a] = R(phi, theta, psi)\n"
            f"roll {phi:.0f}°, pitch {theta:.0f}°, yaw {psi:.0f}°: n = nose, s = starboard, a = keel",
            fontsize=9,
        )
    return fig


# ---------------------------------------------------------------------------------------------- car
def car_geometry(q: Sequence[float] = (0.0, 0.0, 0.5, 0.6), *, wheelbase: float = 1.0, ax=None):
    """The car-like robot of seed §2.7: rear axle midpoint (x, y), heading theta, steering angle phi.

    The front axle is at ``(x, y) + l (cos theta, sin theta)``; the arrows are the directions in which each
    wheel may roll, and the dotted lines their axles: the two Pfaffian constraints of
    :func:`nonholonomic.models.kinematic_car` forbid motion along the axles (the rows of ``car.constraints``
    are evaluated, not retyped).  The axles meet at the instantaneous centre of rotation, at distance
    ``l / tan phi`` from the rear axle.

    Parameters
    ----------
    q : sequence of 4 floats, optional
        ``(x, y, theta, phi)``: rear axle midpoint in metres, heading and steering angle in radians.
    wheelbase : float, default 1.0
        The distance l between the axles in metres.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    matplotlib.figure.Figure
        The car with its axles and allowed rolling directions.

    Examples
    --------
    >>> fig = car_geometry()
    >>> fig.axes[0].get_aspect()
    1.0
    """
    from ..core.numeric import compile_matrix
    from ..core.validation import check_array
    from ..models import kinematic_car

    x, y, theta, phi = check_array(
        q, "q", where="car_geometry", shape=(4,), labels=("x", "y", "theta", "phi")
    )
    car = kinematic_car(wheelbase=wheelbase)
    C = compile_matrix(car.constraints.subs(car.parameters), car.states)(np.array([x, y, theta, phi]))
    with plt.rc_context(book_style()):
        fig, ax = _axes(ax, (6.0, 4.8))
        picture = _CarPicture(ax, x, y, theta, phi, wheelbase)
        picture.body()
        picture.axles(C)
        picture.annotations()
        picture.frame()
    return fig


class _CarPicture:
    """The steps of :func:`car_geometry` on one Axes: body and wheels, axles, labels and angles, frame."""

    def __init__(self, ax, x, y, theta, phi, wheelbase):
        self.ax, self.theta, self.phi, self.l = ax, theta, phi, wheelbase
        self.rear, self.heading = np.array([x, y]), np.array([np.cos(theta), np.sin(theta)])
        self.front = self.rear + wheelbase * self.heading
        self.steer = np.array([np.cos(theta + phi), np.sin(theta + phi)])
        self.normal = np.array([-self.heading[1], self.heading[0]])
        self.width = 0.35 * wheelbase
        # the axles meet at the instantaneous centre of rotation (none when driving straight)
        self.icr = self.rear + wheelbase / np.tan(phi) * self.normal if abs(np.tan(phi)) > 1e-3 else None

    def body(self) -> None:
        """The body, the wheelbase and the wheels (the front one steered)."""
        ax, rear, front, heading, l = self.ax, self.rear, self.front, self.heading, self.l
        self.corners = np.array(
            [rear - 0.25 * l * heading + s * self.width * self.normal for s in (1, -1)]
            + [front + 0.25 * l * heading + s * self.width * self.normal for s in (-1, 1)]
        )
        ax.fill(*self.corners.T, color="#dde3ea", ec="#555555", lw=1, label="body")
        ax.plot(*np.c_[rear, front], color="#333333", lw=2)
        for s in (1, -1):
            self._wheel(
                rear + s * self.width * self.normal, heading, "#222222", "rear wheels" if s == 1 else None
            )
        self._wheel(front, self.steer, BOOK_COLORS[1], "front wheel (steered)")

    def _wheel(self, centre, direction, color, label) -> None:
        half = 0.18 * self.l * direction
        self.ax.plot(
            *np.c_[centre - half, centre + half], color=color, lw=6, solid_capstyle="butt", label=label
        )

    def axles(self, C) -> None:
        """The directions the constraints forbid (rows of C(q), position part), the allowed rolling ones."""
        ax, c, icr, l = self.ax, BOOK_COLORS, self.icr, self.l
        for row, point, roll in ((C[1], self.rear, self.heading), (C[0], self.front, self.steer)):
            d = row[:2] / np.linalg.norm(row[:2])
            reach = 1.2 * np.linalg.norm(icr - point) if icr is not None else 1.5 * l
            ax.plot(
                *np.c_[point - 0.3 * l * d, point + reach * d * np.sign(d @ (icr - point))]
                if icr is not None
                else np.c_[point - reach * d, point + reach * d],
                ":",
                color=c[3],
                lw=1.2,
            )
            ax.annotate(
                "",
                xy=point + 0.45 * l * roll,
                xytext=point,
                arrowprops={"arrowstyle": "->", "color": c[2], "lw": 1.8},
            )
        ax.plot([], [], ":", color=c[3], label="axles: no motion along them (rows of C(q))")
        ax.plot([], [], "-", color=c[2], label="allowed rolling directions")

    def annotations(self) -> None:
        """The point (x, y), the wheelbase l, the heading angle theta and the steering angle phi."""
        ax, c, rear, front, theta, phi, l = (
            self.ax,
            BOOK_COLORS,
            self.rear,
            self.front,
            self.theta,
            self.phi,
            self.l,
        )
        ax.plot(*rear, "o", color="k", ms=5)
        ax.annotate("(x, y)", rear, xytext=(-28, -16), textcoords="offset points", fontsize=9)
        ax.annotate(
            f"l = {l:g} m", (rear + front) / 2, xytext=(4, 8), textcoords="offset points", fontsize=9,
            rotation=np.degrees(theta),
        )  # fmt: skip
        # heading angle theta from the x axis, steering angle phi from the body axis
        r1 = 0.55 * l
        arc = np.linspace(0.0, theta, 30)
        ax.plot(rear[0] + r1 * np.cos(arc), rear[1] + r1 * np.sin(arc), color=c[0], lw=1.2)
        ax.plot(*np.c_[rear, rear + np.array([1.1 * r1, 0.0])], "--", color="#999999", lw=1)
        ax.text(
            *(rear + 1.05 * r1 * np.array([np.cos(theta / 2), np.sin(theta / 2)])),
            "θ",
            color=c[0],
            fontsize=12,
        )
        r2 = 0.4 * l
        arc = np.linspace(theta, theta + phi, 30)
        ax.plot(front[0] + r2 * np.cos(arc), front[1] + r2 * np.sin(arc), color=c[1], lw=1.2)
        ax.plot(*np.c_[front, front + 0.6 * l * self.heading], "--", color="#999999", lw=1)
        mid = theta + phi / 2
        ax.text(*(front + 1.1 * r2 * np.array([np.cos(mid), np.sin(mid)])), "φ", color=c[1], fontsize=12)

    def frame(self) -> None:
        """The turning centre, the limits around everything drawn, the labels and the legend."""
        ax, icr, l = self.ax, self.icr, self.l
        corners = self.corners
        if icr is not None:
            ax.plot(
                *icr, "+", color=BOOK_COLORS[3], ms=12, mew=2,
                label=f"turning centre: l / tan φ = {l / np.tan(self.phi):.2f} m from (x, y)",
            )  # fmt: skip
            corners = np.vstack([corners, icr])
        low, high = corners.min(axis=0) - 0.3 * l, corners.max(axis=0) + 0.3 * l
        ax.set_xlim(low[0], high[0])
        ax.set_ylim(low[1], high[1])
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(
            f"kinematic car: θ = {np.degrees(self.theta):.0f}°, φ = {np.degrees(self.phi):.0f}°", fontsize=10
        )
        ax.legend(loc="upper left", fontsize=7, bbox_to_anchor=(1.01, 1.0))


# ---------------------------------------------------------------------------------------------- fields
def _planar(system):
    from ..models import kinematic_car, unicycle

    if isinstance(system, str):
        if system == "unicycle":
            return unicycle()
        if system in ("car", "kinematic car"):
            return kinematic_car()
        raise ValueError(f"system must be 'unicycle', 'car' or a DriftlessSystem; got {system!r}")
    return system


def _fields(system) -> dict:
    """g1, g2, [g1, g2] and, for the car (degree of nonholonomy 3), [g1, [g1, g2]], by name (sympy)."""
    from ..core.lie import bracket

    g1, g2 = system.fields
    b = bracket(g1, g2, system.states)
    fields = {"g1": g1, "g2": g2, "[g1,g2]": b}
    if system.n > 3:
        fields["[g1,[g1,g2]]"] = bracket(g1, b, system.states)
    return fields


def field_values(system, points) -> dict[str, np.ndarray]:
    """g1, g2, [g1, g2] (and [g1, [g1, g2]] for the car) of a two-input system at ``points`` (N, n).

    The brackets are :func:`nonholonomic.core.lie.bracket` of the model's fields; all are compiled once
    (:func:`nonholonomic.core.numeric.compile_matrix`) and evaluated on the batch.

    Parameters
    ----------
    system : DriftlessSystem or str
        A two-input model, or ``"unicycle"`` / ``"car"`` for the library's models.
    points : (N, n) or (n,) array_like
        States at which to evaluate the fields (refused outside the model's domain).

    Returns
    -------
    dict of str to (N, n) array
        ``"g1"``, ``"g2"``, ``"[g1,g2]"`` and, for a system of more than three states, ``"[g1,[g1,g2]]"``.

    Examples
    --------
    >>> import numpy as np
    >>> values = field_values("unicycle", np.array([[0.0, 0.0, 0.0]]))
    >>> values["[g1,g2]"].round(12) + 0.0   # the sideways direction (sin theta, -cos theta, 0)
    array([[ 0., -1.,  0.]])
    """
    system = _planar(system)
    if system.m != 2:
        raise ValueError(f"field_values draws two-input systems; {system.name} has {system.m} inputs")
    points = np.atleast_2d(np.asarray(points, dtype=float))
    system.check_configuration(points)
    return {name: system.evaluate(f, points)[..., 0] for name, f in _fields(system).items()}


def vector_fields(
    system="unicycle",
    *,
    theta: float = 0.5,
    phi: float = 0.3,
    half_width: float = 1.0,
    grid: int = 7,
    loop_eps: float | None = 0.5,
    axes=None,
):
    """The input fields and their brackets of the unicycle or the car as arrows in the (x, y) plane.

    One panel per field: g1, g2, [g1, g2] and, for the car, [g1, [g1, g2]] (its sideways direction), at the
    fixed angles ``theta`` (and ``phi``).  The arrows are the (x, y) components on a grid (these fields do not
    depend on x and y: each is a direction field over the angles); the angular components (theta', phi')
    are written in the titles, so the pure rotations (g2, and the car's [g1, g2]) show as dots with their
    rate.  With ``loop_eps`` the last panel also shows the switching loop g1, g2, -g1, -g2 (each held for eps
    seconds, :func:`nonholonomic.sim.simulation.bracket_motion`) from the centre, with the prediction
    ``eps^2 [g1, g2] + eps^3 ([g1, [g1, g2]] + [g2, [g1, g2]]) / 2`` of its net displacement
    (notebook 02.02): sideways at order eps^2 for the unicycle, only at order eps^3 for the car.

    Parameters
    ----------
    system : DriftlessSystem or str, default "unicycle"
        A planar two-input model, or ``"unicycle"`` / ``"car"``.
    theta, phi : float
        The fixed heading and (for the car) steering angle in radians.
    half_width : float, default 1.0
        Half the side of the square (x, y) grid in metres.
    grid : int, default 7
        Number of grid points per side.
    loop_eps : float or None, default 0.5
        Duration of each leg of the switching loop drawn on the last panel; None for no loop.
    axes : sequence of matplotlib.axes.Axes, optional
        One axes per field (default: a new row of panels).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = vector_fields("car", theta=0.3, phi=0.4, loop_eps=None)
    >>> len(fig.axes)
    4
    """
    system = _planar(system)
    centre = np.array([0.0, 0.0, theta] if system.n == 3 else [0.0, 0.0, theta, phi])
    xs = np.linspace(-half_width, half_width, grid)
    X, Y = np.meshgrid(xs, xs)
    points = np.tile(centre, (X.size, 1))
    points[:, 0], points[:, 1] = X.ravel(), Y.ravel()
    values = field_values(system, points)
    angle_names = system.state_names[2:]
    with plt.rc_context(book_style()):
        if axes is None:
            fig, axes = plt.subplots(1, len(values), figsize=(3.4 * len(values), 4.0))
        fig = axes[0].figure
        for ax, (name, value), color in zip(axes, values.items(), BOOK_COLORS):
            _field_panel(ax, (X, Y), xs[1] - xs[0], name, value, color, angle_names)
            ax.set_xlim(-1.3 * half_width, 1.3 * half_width)
            ax.set_ylim(-1.3 * half_width, 1.3 * half_width)
        if loop_eps is not None:
            _switching_loop(axes[-1], system, centre, loop_eps)
        angles = ", ".join(f"{n} = {v:g} rad" for n, v in zip(angle_names, centre[2:]))
        fig.suptitle(
            f"{system.name}: input fields and brackets at {angles}; arrows: the (x, y) part", fontsize=10
        )
    return fig


def _field_panel(ax, grid, spacing: float, name: str, value: np.ndarray, color, angle_names) -> None:
    """One field on the (x, y) grid: arrows of its (x, y) part (dots if none), its rates in the title."""
    X, Y = grid
    planar, angular = value[:, :2], value[:, 2:]
    scale = np.max(np.linalg.norm(planar, axis=1))
    if scale > 1e-12:
        ax.quiver(
            X, Y, planar[:, 0], planar[:, 1], color=color, angles="xy", scale_units="xy",
            scale=scale / (0.8 * spacing), width=0.008,
        )  # fmt: skip
    else:
        ax.plot(X, Y, ".", color=color, ms=5)
        ax.text(
            0.5, 0.04, "no (x, y) motion: a pure rotation", transform=ax.transAxes, ha="center", fontsize=8,
            color=color,
        )  # fmt: skip
    rates = ", ".join(f"{n}' = {v:+.2f}" for n, v in zip(angle_names, angular[0]))
    planar0 = ", ".join(f"{v:+.2f}" for v in planar[0])
    ax.set_title(f"{name}\n(x', y') = ({planar0}), {rates}", fontsize=8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")


def _switching_loop(ax, system, centre: np.ndarray, eps: float) -> None:
    """The loop g1, g2, -g1, -g2 (each for ``eps`` s) from ``centre``, its net move and the prediction
    ``eps^2 [g1, g2] + eps^3 ([g1, [g1, g2]] + [g2, [g1, g2]]) / 2``."""
    from ..core.lie import bracket
    from ..sim.simulation import bracket_motion

    _, corners = bracket_motion(system, 0, 1, eps, centre, return_path=True)
    g1, g2 = system.fields
    b = bracket(g1, g2, system.states)
    third = (bracket(g1, b, system.states) + bracket(g2, b, system.states)) / 2
    predicted = eps**2 * system.evaluate(b, centre)[:, 0] + eps**3 * system.evaluate(third, centre)[:, 0]
    ax.plot(
        *corners[:, :2].T,
        "-o",
        color=BOOK_COLORS[6],
        ms=3,
        lw=1.2,
        label=f"loop g1, g2, -g1, -g2, eps = {eps:g} s",
    )
    net = corners[-1, :2] - centre[:2]
    ax.annotate(
        "",
        xy=corners[-1, :2],
        xytext=centre[:2],
        arrowprops={"arrowstyle": "->", "color": BOOK_COLORS[6], "lw": 2},
    )
    ax.plot(
        *(centre[:2] + predicted[:2]),
        "*",
        color=BOOK_COLORS[1],
        ms=11,
        label="predicted: eps² [g1,g2] + eps³ c",
    )
    ax.legend(loc="upper left", fontsize=7)
    ax.set_xlabel(
        f"x [m]; net move ({net[0]:+.3f}, {net[1]:+.3f}) m,\npredicted "
        f"({predicted[0]:+.3f}, {predicted[1]:+.3f}) m",
        fontsize=8,
    )


# -------------------------------------------------------------------------------------- phase portraits
def power_phase_portrait(
    *,
    variant: str = "corrected",
    c1: float = 2.0,
    c2: float = 2.0,
    radius: float = 0.5,
    starts: int = 6,
    horizon: float = 40.0,
    simulate: bool = True,
    ax=None,
):
    """(z1, z2) of the power form under the smooth time-varying law (4.39): averaged flow and simulations.

    The streamlines are the averaged rates ``(z1', z2') = +-(c1 rho z1, c2 rho z2)/4`` (``+`` for the
    seed's printed phase, ``-`` for the corrected one;
    :func:`~nonholonomic.analysis.averaging.averaged_drift`); the coloured curves are closed-loop
    runs of the power form (one batch) from ``starts`` points on the circle ``|z| = radius``, started on
    the fast states' periodic orbit and sampled once per period 2 pi, so that the fast oscillation does not
    hide the slow drift.

    Parameters
    ----------
    variant : {"corrected", "seed"}, default "corrected"
        The phase of the law (4.39): the corrected one converges, the seed's printed one diverges.
    c1, c2 : float, default 2.0
        The law's gains.
    radius : float, default 0.5
        Radius of the circle of starting points in metres.
    starts : int, default 6
        Number of simulated runs.
    horizon : float, default 40.0
        Length of the runs in seconds (sampled once per period 2 pi).
    simulate : bool, default True
        Whether to simulate the runs (False draws only the averaged flow, which is fast).
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    matplotlib.figure.Figure
        The (z1, z2) plane: the averaged flow (and the simulated runs).

    Examples
    --------
    >>> fig = power_phase_portrait(simulate=False)
    >>> fig.axes[0].get_xlabel()
    'z1 [m]'
    """
    with plt.rc_context(book_style()):
        fig, ax = _axes(ax, (5.6, 5.0))
        span = 1.25 * radius
        _averaged_flow(ax, span, variant, c1, c2)
        if simulate:
            _power_runs(ax, variant, c1, c2, radius, starts, horizon)
        ax.plot(0, 0, "*", color="k", ms=10)
        ax.set_xlim(-span, span)
        ax.set_ylim(-span, span)
        ax.set_aspect("equal")
        ax.set_xlabel("z1 [m]")
        ax.set_ylabel("z2 [m]")
        sign = "+" if variant == "seed" else "-"
        ax.set_title(
            f"power form, {variant} phase: averaged z' = {sign}c ρ z / 4 (c1 = {c1:g}, c2 = {c2:g})",
            fontsize=9,
        )
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=7, ncol=2)
    return fig


def _averaged_flow(ax, span: float, variant: str, c1: float, c2: float) -> None:
    """Streamlines of the averaged rates of (z1, z2) on the square of half side ``span``."""
    from ..analysis.averaging import averaged_drift

    grid = np.linspace(-span, span, 41)
    Z1, Z2 = np.meshgrid(grid, grid)
    rates = averaged_drift(np.stack([Z1, Z2], axis=-1), variant, c1, c2)
    speed = np.linalg.norm(rates, axis=-1)
    ax.streamplot(
        Z1, Z2, rates[..., 0], rates[..., 1], color=speed, cmap="Greys", density=0.9, linewidth=0.8,
        arrowsize=0.9,
    )  # fmt: skip
    ax.plot([], [], "-", color="#777777", label="averaged flow (streamlines; darker = faster)")


def _power_runs(ax, variant: str, c1: float, c2: float, radius: float, starts: int, horizon: float) -> None:
    """Closed-loop runs of the power form from the circle ``|z| = radius``, sampled once per period 2 pi."""
    from ..analysis.averaging import orbit_start
    from ..control.controllers import PowerFormStabilizer
    from ..sim.closed_loop import simulate_batch

    angles = np.linspace(0, 2 * np.pi, starts, endpoint=False) + np.pi / starts
    z0 = radius * np.column_stack([np.cos(angles), np.sin(angles)])
    x0 = np.array([orbit_start(z, variant, c1, c2) for z in z0])
    period = 2 * np.pi
    times = period * np.arange(int(horizon / period) + 1)
    batch = simulate_batch(
        PowerFormStabilizer(c1, c2, variant=variant), "power", x0, times[-1], timepts=times, rtol=1e-8,
        atol=1e-10,
    )  # fmt: skip
    for k in range(starts):
        z = batch.states[k, :, 4:6]
        ax.plot(
            *z.T, "o-", ms=2.5, lw=1, color=BOOK_COLORS[k % 6],
            label="closed loop, once per period" if k == 0 else None,
        )  # fmt: skip
    ax.plot(*z0.T, "s", color="k", ms=4, label="starts")


def pd_phase_portrait(
    *, kp: float = 4.0, kv: float = 4.0, singular_rate: float | None = -1.0, span: float = 2.0, ax=None
):
    """The error law ``e'' + kv e' + kp e = 0`` in the (e, e') plane (seed eq. (4.31)).

    Streamlines of ``(e', -kp e - kv e')``, a few exact solutions
    (:func:`~nonholonomic.control.controllers.extension.pd_response`), the eigen-directions for real poles,
    and, with ``singular_rate``, the line ``e' = singular_rate`` below which the dynamic extension's
    ``zeta1 = u_d1 + e'`` would be negative (``-u_d1 = -1`` for the seed's reference): a trajectory that
    crosses it meets ``zeta1 = 0``, where the law is undefined.

    Parameters
    ----------
    kp, kv : float, default 4.0
        The gains of ``e'' + kv e' + kp e = 0``.
    singular_rate : float or None, default -1.0
        The value of e' below which the dynamic extension is singular (None: no line).
    span : float, default 2.0
        Half the side of the square (e, e') window.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    matplotlib.figure.Figure
        The (e, e') plane: the flow of the error law and a few solutions.

    Examples
    --------
    >>> fig = pd_phase_portrait()
    >>> fig.axes[0].get_ylabel()
    "e' [m/s]"
    """
    from ..control.controllers.extension import pd_response

    with plt.rc_context(book_style()):
        fig, ax = _axes(ax, (5.8, 4.8))
        grid = np.linspace(-span, span, 41)
        E, DE = np.meshgrid(grid, grid)
        ax.streamplot(
            E, DE, DE, -kp * E - kv * DE, color="#aaaaaa", density=0.9, linewidth=0.7, arrowsize=0.8
        )
        t = np.linspace(0.0, 8.0, 400)
        starts = [
            (0.9 * span, 0.0),
            (-0.9 * span, 0.0),
            (0.5 * span, 0.8 * span),
            (-0.5 * span, -0.8 * span),
            (0.9 * span, -0.7 * span),
        ]
        for k, (e0, de0) in enumerate(starts):
            e, de = pd_response(t, e0, de0, kp, kv)
            ax.plot(e, de, color=BOOK_COLORS[k % 6], lw=1.6, label="solutions" if k == 0 else None)
            ax.plot(e0, de0, "o", color=BOOK_COLORS[k % 6], ms=4)
        poles = np.roots([1.0, kv, kp])
        if np.all(np.abs(poles.imag) < 1e-12):
            for p in np.unique(np.round(poles.real, 12)):  # e' = p e on an eigen-direction
                ax.plot(grid, p * grid, "--", color="k", lw=0.9)
            ax.plot([], [], "--", color="k", lw=0.9, label="eigen-directions e' = p e")
        if singular_rate is not None:
            ax.axhspan(-span, singular_rate, color=BOOK_COLORS[1], alpha=0.12)
            ax.axhline(
                singular_rate,
                color=BOOK_COLORS[1],
                lw=1.2,
                label=f"e' = {singular_rate:g}: zeta1 = u_d1 + e' = 0 (law undefined below)",
            )
        ax.set_xlim(-span, span)
        ax.set_ylim(-span, span)
        ax.set_xlabel("e [m]")
        ax.set_ylabel("e' [m/s]")
        pole_text = ", ".join(
            f"{p.real:.3g}" if abs(p.imag) < 1e-12 else f"{p:.3g}" for p in np.sort_complex(poles)
        )
        ax.set_title(f"e'' + {kv:g} e' + {kp:g} e = 0: poles {pole_text}", fontsize=9)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=7, ncol=2)
    return fig


# ---------------------------------------------------------------------------------------------- poles
def _pole_values(value, name: str) -> np.ndarray:
    """Finite complex numbers, at least one (strings, None and NaN refused by ``name``)."""
    from ..core.errors import ArgumentError

    expected = "a non-empty sequence of finite complex numbers"
    if isinstance(value, (str, bytes)) or value is None:
        raise ArgumentError("pole_plot", name, expected, value)
    try:
        values = np.atleast_1d(np.asarray(value, dtype=complex))
    except (TypeError, ValueError):
        raise ArgumentError("pole_plot", name, expected, value) from None
    if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)):
        raise ArgumentError("pole_plot", name, expected, value)
    return values


def _pole_sets(poles) -> dict[str, np.ndarray]:
    if isinstance(poles, Mapping):
        return {str(k): _pole_values(getattr(v, "poles", v), f"poles[{k!r}]") for k, v in poles.items()}
    if hasattr(poles, "poles"):  # a controller
        return {getattr(poles, "name", "poles"): _pole_values(poles.poles, "poles")}
    return {"poles": _pole_values(poles, "poles")}


def pole_plot(poles, *, ax=None, title: str | None = None):
    """Closed-loop poles in the complex plane, with the stable half-plane Re s < 0 shaded.

    ``poles`` is a sequence of complex numbers, a controller with a ``poles`` attribute
    (:class:`~nonholonomic.control.controllers.ApproximateLinearization`,
    :class:`~nonholonomic.control.controllers.DynamicExtension`), or a mapping of labels to either.  A
    repeated pole
    is drawn once with its multiplicity written next to it.

    Parameters
    ----------
    poles : sequence of complex, controller with ``poles``, or mapping of labels to either
        The poles to draw (one marker style per set).
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    title : str, optional
        The title.

    Returns
    -------
    matplotlib.figure.Figure
        The complex plane with the poles marked and the stable half-plane shaded.

    Examples
    --------
    >>> fig = pole_plot([-1, -1 + 1j, -1 - 1j, -2, -3, -0.5])
    >>> fig.axes[0].get_ylabel()
    'Im s [1/s]'
    """
    sets = _pole_sets(poles)
    markers = ("x", "o", "s", "^", "D", "v")
    with plt.rc_context(book_style()):
        fig, ax = _axes(ax, (5.6, 4.2))
        everything = np.concatenate(list(sets.values()))
        reach = max(1.0, 1.3 * np.max(np.abs(everything)))
        ax.axvspan(-reach, 0.0, color=BOOK_COLORS[2], alpha=0.12, label="stable: Re s < 0")
        ax.axvline(0.0, color="#555555", lw=1)
        ax.axhline(0.0, color="#555555", lw=0.6)
        for k, (label, values) in enumerate(sets.items()):
            rounded = np.round(values, 9)
            unique, counts = np.unique(rounded, return_counts=True)
            size = max(5.0, 14.0 - 3.5 * k)  # nested sizes: a pole shared by two sets shows both markers
            ax.plot(
                unique.real,
                unique.imag,
                markers[k % len(markers)],
                color=BOOK_COLORS[k % 6],
                ms=size,
                mew=2,
                mfc="none",
                label=f"{label}: {len(values)} poles",
            )
            for value, count in zip(unique, counts):
                if count > 1:
                    ax.annotate(
                        f"×{count}",
                        (value.real, value.imag),
                        xytext=(6, 6 + 10 * k),
                        textcoords="offset points",
                        color=BOOK_COLORS[k % 6],
                        fontsize=9,
                    )
        ax.set_xlim(
            -reach,
            max(0.35 * reach, 1.2 * np.max(everything.real)) if np.max(everything.real) > 0 else 0.35 * reach,
        )
        ax.set_ylim(-0.8 * reach, 0.8 * reach)
        ax.set_xlabel("Re s [1/s]")
        ax.set_ylabel("Im s [1/s]")
        ax.set_title(title or "closed-loop poles", fontsize=10)
        ax.legend(loc="upper left", fontsize=7)
    return fig
