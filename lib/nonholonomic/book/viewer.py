"""See the vehicle move: a 3-D view of any AUV run, with play and scrub controls.

The vehicle is drawn as a body, an elongated hull (a prolate spheroid of fineness ratio 4) with a sail on
its back and a rudder at its stern, carrying its body axes ``n`` (nose, body x), ``s`` (starboard, body
y) and ``a`` (keel, body z), so that roll, pitch and yaw can all be seen.  Two panels: the whole scene
(trail, reference path, the reference as a translucent ghost vehicle) and a close-up centred on the
vehicle where the attitude and the body axes are large (the reference attitude as a ghost on the same
centre).

Conventions (those of the model, seed §3.1):

* ``q = (x, y, z, phi, theta, psi)`` in metres and radians; the attitude is
  ``R = Rz(psi) Ry(theta) Rx(phi)`` (zyx Euler angles: roll phi, pitch theta, yaw psi), body to
  inertial, and its columns are ``n, s, a``.  The viewer does not retype R: it compiles
  :func:`nonholonomic.models.rotation_matrix` once (:func:`body_axes`).
* The inertial frame is north-east-down: ``z`` is the **depth** and grows downwards.  The picture
  inverts the z axis *and* the y axis, so that what is drawn is the physical scene, not its mirror
  image (inverting z alone would make the right-handed frame a left-handed picture, and a roll to
  starboard would look like a roll to port).
* The axes have equal scales (a metre is a metre in every direction), so the hull is not distorted; a
  level run gets a box at least 0.3 of its length deep, so that it is not drawn in a flat slab.  The
  vehicle is drawn larger than life (0.12 of the scene) so that its attitude reads at any scale.
* The close-up shows the body axes and, dotted, the **direction of motion** (of the path, over the
  ground): it lies on ``n`` for the kinematic model, and leaves it where a real vehicle slips.

What it accepts (:func:`trajectory`): an open-loop :class:`~nonholonomic.sim.simulation.SimulationResult`
of the AUV, a closed-loop :class:`~nonholonomic.sim.closed_loop.ClosedLoopResult` (its ``original_states``;
the reference is its ``reference_original_states``, or the target ``q = 0`` for point stabilization),
one row of a :class:`~nonholonomic.sim.closed_loop.BatchResult` (``row=``; chained and power states are
mapped back to the vehicle with the verified inverse maps), or plain arrays ``(time, q)``.

How it is shown.  :func:`show` returns a :class:`Viewer`.  In JupyterLab it is a widget: a Play button
and a frame slider (linked in the browser with ``jslink``), a line of text (time, position, attitude,
distance to the reference) and the picture.  A change of frame moves the artists of one matplotlib
figure in place (hull vertices and shading, ghost, trail, body axes), renders them with Agg onto a
background drawn once (blitting) and sends the picture to an ``ipywidgets.Image``: no figure is
re-created.  In the static HTML edition the same object shows an animation embedded in the page.  Its
display bundle carries the widget view *and*, as ``text/html``, a self-contained player
(:func:`animation_html`: the frames as base64 JPEG, a play button and a slider, a few lines of
JavaScript, no URL), plus a PNG of the current frame.  Why both: nbconvert can embed the widget *state*
in a page, but rendering it loads the widget manager (``@jupyter-widgets/html-manager``) from unpkg.com
when the page is opened, which the offline edition cannot do (matplotlib's own ``to_jshtml`` links a
font-awesome stylesheet from a CDN as well, hence the small player of our own).  The book's
``scripts/build_html.py`` drops a widget view from every output that also carries ``image/png``, and
nbconvert prefers ``text/html`` to ``image/png``: the page shows the player.  JupyterLab ranks the
widget view first and shows the live widget.

The drawing stack was chosen by measurement.  :func:`measure` (``python -m nonholonomic.book.viewer``)
reprints the numbers; on the book's 2-core machine, with scenario A on the AUV (87 frames, 10 x 4.6 in
at 80 dpi), median per frame: moving the artists 1 ms; the widget's whole frame (move, blit, JPEG for
the image widget) 25-30 ms of CPU, 25-35 ms wall-clock with one other job running and 50-100 ms with
four (load 5-6 on 2 cores).  So the widget plays its default 10 frames per second with room to spare
on a quiet machine; its Play interval is raised to twice the measured frame time when a frame takes
longer than half of it.  PNG instead of JPEG costs 15-20 ms more a frame.  Redrawing the whole 3-D
figure instead of blitting took 200-350 ms a frame (text and tick layout; constrained layout alone a
third of it), and matplotlib's FuncAnimation + ``to_jshtml`` about 1 s a frame (it redraws through
``savefig``).  The HTML player of the same run takes 2-3.5 s to make and weighs 4-5 MB.  A WebGL widget
(pythreejs or k3d) would draw faster in the browser, but it needs WebGL in headless Chromium (the
browser tests start it with ``--disable-gpu``), a JupyterLab extension of its own, and its HTML export
loads its JavaScript from a CDN: it fails the offline HTML edition, so it is not used.

Usage
-----
>>> import numpy as np
>>> import nonholonomic.book.viewer as viewer
>>> t = np.linspace(0.0, 4.0, 41)
>>> q = np.column_stack([t, np.sin(t), 0.2 * t, 0.5 * t, 0.1 * np.ones_like(t), np.cos(t)])
>>> v = viewer.show((t, q), every=4)   # in a notebook, the last expression of a cell shows it
>>> len(v.frames), v.frame_index
(11, 0)
>>> v.set_frame(5).frame_index
5
>>> fig = viewer.frame((t, q), time=2.0)          # one picture, for figures and tests
>>> html = viewer.animation_html((t, q), every=8)
>>> "http" in html
False

With a closed-loop run: ``nh.viewer.show(nh.scenarios.scenario_a().run("original"))`` (the reference
comes with the run); with a batch: ``nh.viewer.show(batch, row=3, reference=nh.trajectories.sinusoid())``.
"""

from __future__ import annotations

import base64
import io
import time as _time
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from ..core.errors import ArgumentError
from .plotting import BOOK_COLORS, book_style

__all__ = [
    "AXIS_COLORS",
    "Trajectory",
    "Viewer",
    "animation_html",
    "body_axes",
    "frame",
    "hull",
    "measure",
    "show",
    "trajectory",
    "vehicle_faces",
]

#: Colours of the body axes n (nose), s (starboard) and a (keel): Okabe-Ito vermillion, green, blue.
AXIS_COLORS = {"n": BOOK_COLORS[1], "s": BOOK_COLORS[2], "a": BOOK_COLORS[0]}
_HULL_COLOR = np.array([0.86, 0.88, 0.92])
_SAIL_COLOR = np.array(mpl.colors.to_rgb(BOOK_COLORS[4]))
_GHOST_COLOR = "#9a9a9a"
_VELOCITY_COLOR = BOOK_COLORS[6]
#: Direction in which the light travels: downwards (+z is down), slightly along +x and +y.
_LIGHT = np.array([0.25, 0.35, 0.9]) / np.linalg.norm([0.25, 0.35, 0.9])
_STATE_NAMES = ("x", "y", "z", "phi", "theta", "psi")
#: Largest number of frames chosen automatically (``every=None``).
MAX_FRAMES = 100


# ------------------------------------------------------------------------------------ the model's rotation
@cache
def _rotation():
    from ..core.numeric import compile_matrix
    from ..models import rotation_matrix

    R = rotation_matrix()
    return compile_matrix(
        R, tuple(sorted(R.free_symbols, key=lambda s: ("phi", "theta", "psi").index(s.name)))
    )


_STATE_LABELS = ("x", "y", "z", "phi", "theta", "psi")


def body_axes(q) -> np.ndarray:
    """The body axes ``[n s a]`` of one state (3, 3) or a batch (N, 3, 3): the columns of the model's R.

    Parameters
    ----------
    q : (6,) or (N, 6) array_like
        State(s) ``(x, y, z, phi, theta, psi)``; only the angles are used.

    Examples
    --------
    >>> import numpy as np
    >>> body_axes([0, 0, 0, 0, 0, np.pi / 2]).round(12)[:, 0] + 0.0  # yawed 90 degrees: the nose along y
    array([0., 1., 0.])
    """
    from ..core.validation import check_array

    q = check_array(q, "q", where="body_axes", shape=(..., 6), labels=_STATE_LABELS)
    return _rotation()(q[..., 3:6])


# ------------------------------------------------------------------------------------ the body
def hull(length: float = 1.0, *, rings: int = 12, segments: int = 14) -> tuple[np.ndarray, np.ndarray]:
    """Faces of the hull and of the sail in the body frame (x forward, y starboard, z down).

    Returns ``(hull_faces, sail_faces)``, arrays of shape (F, 4, 3): quadrilaterals of a prolate spheroid with
    semi-axes ``(length/2, length/8, length/8)`` and a sail on its back (at negative body z, i.e. on top).

    Parameters
    ----------
    length : float, default 1.0
        The hull's length in metres.
    rings : int, default 12
        Number of rings from nose to tail.
    segments : int, default 14
        Number of faces around each ring.

    Examples
    --------
    >>> faces, sail = hull(2.0)
    >>> faces.shape, sail.shape
    ((168, 4, 3), (2, 4, 3))
    >>> bool(np.isclose(faces[..., 0].max(), 1.0)), bool(sail[..., 2].max() < 0)   # nose at +L/2; sail on top
    (True, True)
    """
    from ..core.validation import check_integer, check_positive

    length = check_positive(length, "length", where="hull")
    rings = check_integer(rings, "rings", where="hull", minimum=2)
    segments = check_integer(segments, "segments", where="hull", minimum=3)
    half, radius = length / 2.0, length / 8.0
    u = np.linspace(0.0, np.pi, rings + 1)  # from the nose (u = 0) to the tail
    v = np.linspace(0.0, 2 * np.pi, segments + 1)
    U, V = np.meshgrid(u, v, indexing="ij")
    points = np.stack(
        [half * np.cos(U), radius * np.sin(U) * np.cos(V), radius * np.sin(U) * np.sin(V)], axis=-1
    )
    faces = np.stack([points[:-1, :-1], points[1:, :-1], points[1:, 1:], points[:-1, 1:]], axis=2).reshape(
        -1, 4, 3
    )
    top = -0.92 * radius
    sail_height = 1.3 * radius
    sail = np.array(
        [
            [0.10 * length, 0.0, top],
            [-0.12 * length, 0.0, top],
            [-0.16 * length, 0.0, top - sail_height],
            [0.03 * length, 0.0, top - sail_height],
        ]
    )
    tail = np.array(  # a small rudder at the stern, so that the tail is seen too
        [
            [-0.42 * length, 0.0, -0.02 * length],
            [-0.50 * length, 0.0, -0.02 * length],
            [-0.52 * length, 0.0, -0.02 * length - sail_height],
            [-0.47 * length, 0.0, -0.02 * length - sail_height],
        ]
    )
    return faces, np.stack([sail, tail])


def vehicle_faces(q, length: float = 1.0) -> np.ndarray:
    """The faces (hull, then sail and rudder) of the vehicle at state ``q``, in the inertial frame.

    ``p + R(phi, theta, psi) f`` for every vertex f of :func:`hull`, with R the model's rotation.

    Parameters
    ----------
    q : (6,) array_like
        The state ``(x, y, z, phi, theta, psi)`` in m and rad.
    length : float, default 1.0
        The hull's length in metres.

    Examples
    --------
    >>> import numpy as np
    >>> faces = vehicle_faces([1.0, 2.0, 3.0, 0.0, 0.0, np.pi / 2], length=2.0)
    >>> nose = faces[..., 1].max()  # yawed 90 degrees: the nose is 1 m along +y from p
    >>> float(np.round(nose, 12))
    3.0
    """
    from ..core.validation import check_array

    q = check_array(q, "q", where="vehicle_faces", shape=(6,), labels=_STATE_LABELS)
    faces = np.concatenate(hull(length))
    return faces @ body_axes(q).T + q[:3]


def _normals(faces: np.ndarray) -> np.ndarray:
    n = np.cross(faces[:, 2] - faces[:, 0], faces[:, 3] - faces[:, 1])
    norm = np.linalg.norm(n, axis=-1, keepdims=True)
    return n / np.where(norm > 0, norm, 1.0)


# ------------------------------------------------------------------------------------ what a run is
@dataclass
class Trajectory:
    """A run as the viewer needs it.

    Attributes
    ----------
    time : (T,) array, seconds
    states : (T, 6) array, ``(x, y, z, phi, theta, psi)`` in m and rad
    reference : (T, 6) array or None
        The reference at the same times (a constant target for point stabilization).
    label : str
        What the run is (the title's first line).
    reference_label : str
        The reference's legend entry.
    message : str
        How the run ended (the simulation's message), or "".

    Examples
    --------
    >>> import numpy as np
    >>> traj = Trajectory(np.linspace(0.0, 1.0, 3), np.zeros((3, 6)))
    >>> traj.label, traj.reference is None
    ('AUV', True)
    >>> trajectory(traj, reference=np.zeros(6)).reference.shape  # a target, repeated at every time
    (3, 6)
    """

    time: np.ndarray
    states: np.ndarray
    reference: np.ndarray | None = None
    label: str = "AUV"
    reference_label: str = "reference"
    message: str = ""


def _states(values, what: str) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    if values.ndim != 2 or values.shape[1] != 6:
        raise ArgumentError(
            "viewer", what, "shape (T, 6) with columns x, y, z, phi, theta, psi (m, rad)",
            received_text=f"shape {values.shape}",
        )  # fmt: skip
    if not np.all(np.isfinite(values)):
        raise ArgumentError("viewer", what, "finite values", received_text="non-finite values")
    return values


def _from_plant(states: np.ndarray, names: Sequence[str]) -> np.ndarray:
    """Vehicle states from plant states named ``names`` (original, chained or power coordinates)."""
    from ..forms import auv_chained, chained_to_power

    names = tuple(names[:6])
    if names == _STATE_NAMES:
        return states[..., :6]
    transform = auv_chained()
    if names == transform.chained.state_names:
        return transform.from_chained(states[..., :6])
    power = chained_to_power((2, 2, 1))
    if names == power.power.state_names:
        return transform.from_chained(power.from_power(states[..., :6]))
    raise ArgumentError(
        "viewer", "run", "a run of the AUV, in its own, chained or power coordinates",
        received_text=f"states {names}",
    )  # fmt: skip


def _reference_states(reference, time: np.ndarray, parameters) -> np.ndarray | None:
    if reference is None:
        return None
    if hasattr(reference, "original_states") and callable(reference.original_states):  # a FlatReference
        return reference.original_states(time, parameters=parameters)
    if hasattr(reference, "states") and hasattr(reference, "time"):  # another run
        other = trajectory(reference)
        return np.column_stack([np.interp(time, other.time, other.states[:, k]) for k in range(6)])
    values = np.asarray(reference, dtype=float)
    if values.shape == (6,):
        return np.tile(values, (len(time), 1))
    return _states(values, "reference")


def trajectory(run, *, reference=None, reference_parameters=None, row: int | None = None) -> Trajectory:
    """Normalize a run (see the module docstring) to a :class:`Trajectory`.

    Parameters
    ----------
    run : SimulationResult, ClosedLoopResult, BatchResult (with ``row``), Trajectory or ``(time, q)``
    reference : FlatReference, (T, 6) array, (6,) target, another run, or None
        Overrides the run's own reference (a closed-loop run carries one).
    reference_parameters : mapping, optional
        Parameters of a FlatReference (for example ``{"a": 1.0, "omega": np.pi}``).
    row : int, optional
        Which run of a BatchResult.

    Examples
    --------
    >>> import numpy as np
    >>> traj = trajectory((np.linspace(0, 1, 3), np.zeros((3, 6))), reference=np.zeros(6))
    >>> traj.states.shape, traj.reference.shape
    ((3, 6), (3, 6))
    >>> trajectory((np.linspace(0, 1, 3), np.zeros((3, 4))))
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: viewer: states must be shape (T, 6) ...; got shape (3, 4)
    """
    if isinstance(run, Trajectory):
        traj = Trajectory(run.time, run.states, run.reference, run.label, run.reference_label, run.message)
    elif isinstance(run, tuple) and len(run) == 2:
        time, states = np.asarray(run[0], dtype=float), _states(run[1], "states")
        traj = Trajectory(time, states)
    elif hasattr(run, "stop_time") and hasattr(run, "state_names"):  # BatchResult
        traj = _batch_row(run, row)
    elif hasattr(run, "original_states") and hasattr(run, "controller"):  # ClosedLoopResult
        traj = _closed_loop_run(run)
    elif hasattr(run, "system") and hasattr(run, "states"):  # SimulationResult
        traj = _open_loop_run(run)
    else:
        from ..core.errors import ArgumentTypeError

        expected = "a SimulationResult, ClosedLoopResult, BatchResult (with row=), Trajectory or (time, q)"
        raise ArgumentTypeError("viewer.trajectory", "run", expected, received_text=type(run).__name__)
    if traj.time.ndim != 1 or len(traj.time) != len(traj.states) or len(traj.time) < 1:
        expected = f"times of shape ({len(traj.states)},), one per state"
        raise ArgumentError("viewer.trajectory", "run", expected, received_text=f"shape {traj.time.shape}")
    if reference is not None:
        traj.reference = _reference_states(reference, traj.time, reference_parameters)
        traj.reference_label = "target" if np.ndim(reference) == 1 else "reference"
    if traj.reference is not None and traj.reference.shape != traj.states.shape:
        expected = f"a reference of the run's shape {traj.states.shape}"
        received = f"shape {traj.reference.shape}"
        raise ArgumentError("viewer.trajectory", "reference", expected, received_text=received)
    return traj


def _batch_row(run, row: int | None) -> Trajectory:
    """Row ``row`` of a BatchResult, mapped back to the vehicle's states, with its status as the message."""
    if row is None:
        expected = f"the row to draw (the batch holds {run.states.shape[0]} runs)"
        raise ArgumentError("viewer.trajectory", "row", expected, received_text="None")
    states = _from_plant(np.asarray(run.states[row], dtype=float), run.state_names)
    status = run.status[row]
    message = status if status == "completed" else f"{status} at t = {run.stop_time[row]:.4g} s"
    if run.stop_reason is not None and run.stop_reason[row]:
        message += f": {run.stop_reason[row]}"
    return Trajectory(np.asarray(run.time, dtype=float), states, label=f"batch row {row}", message=message)


def _closed_loop_run(run) -> Trajectory:
    """A ClosedLoopResult's vehicle states, with its reference (the target q = 0 for a point stabilizer)."""
    if run.original_states is None:
        raise ArgumentError(
            "viewer.trajectory", "run", "a closed-loop run with vehicle states",
            received_text=f"a run that left the domain of the chained map ({run.message})",
        )  # fmt: skip
    ref = run.reference_original_states
    ref_label = "reference"
    if ref is None and not getattr(run.controller, "needs_reference", True):
        ref, ref_label = np.zeros_like(run.original_states), "target q = 0"
    return Trajectory(
        np.asarray(run.time, dtype=float),
        _states(run.original_states, "the run's original_states"),
        ref,
        label=f"{run.controller.name} on the {run.plant} plant",
        reference_label=ref_label,
        message=run.message,
    )


def _open_loop_run(run) -> Trajectory:
    """A SimulationResult of the AUV (any other system is refused)."""
    names = tuple(run.system.state_names)
    if names != _STATE_NAMES:
        raise ArgumentError(
            "viewer.trajectory", "run", "a run of the AUV",
            received_text=f"{run.system.name}, states {names}",
        )  # fmt: skip
    return Trajectory(
        np.asarray(run.time, dtype=float),
        _states(run.states, "states"),
        label=run.system.name,
        message=run.message,
    )


# ------------------------------------------------------------------------------------ the scene
class _Scene:
    """One figure whose artists are moved to show any frame of a trajectory.

    Two panels: the **scene** (the whole path with the trail, the reference path and its ghost, the
    vehicle at its position) and a **close-up** centred on the vehicle (a box of fixed size, axes parallel
    to the inertial ones), where the hull, its sail and the body axes ``n, s, a`` are large enough to read
    roll, pitch and yaw, with the reference attitude drawn as a ghost on the same centre.  With ``ax=``
    only the scene panel is drawn, into that Axes3D.

    With ``animated=True`` (the viewer) the static part (panes, ticks, titles, legend, reference path) is
    rendered once and kept as a background; a frame restores it and draws only the moving artists with
    ``draw_artist`` (blitting).
    """

    def __init__(
        self,
        traj: Trajectory,
        *,
        trail: bool,
        length: float | None,
        figsize,
        dpi,
        ax=None,
        title: str | None = None,
        elev: float = 24.0,
        azim: float = -58.0,
        animated: bool = False,
    ):
        self.traj = traj
        self.trail = trail
        self.animated = animated
        low, high = self._box(length)
        title = title or traj.label
        if traj.message:
            title += f"\n{traj.message}"
        hull_faces, fins = hull(1.0)
        self._unit_faces = np.concatenate([hull_faces, fins])  # one collection: faces depth-sorted together
        self._normals = _normals(self._unit_faces)
        self._two_sided = np.r_[np.zeros(len(hull_faces), bool), np.ones(len(fins), bool)]
        self._base = np.where(self._two_sided[:, None], _SAIL_COLOR, _HULL_COLOR)
        self.closeup = ax is None
        with plt.rc_context({**book_style(), "figure.constrained_layout.use": False}):
            self.ax = ax = self._panels(ax, figsize, dpi, animated)
            self._setup_axes(ax, low, high, elev, azim)
            ax.set_xlabel("x [m]", fontsize=8, labelpad=-2)
            ax.set_ylabel("y [m]", fontsize=8, labelpad=-2)
            ax.set_zlabel("z [m] (depth)", fontsize=8, labelpad=-2)
            ax.set_title(title, fontsize=9)
            handles, moving = self._scene_artists(ax)
            self.axis_lines, self.axis_labels = {}, {}
            moving += self._closeup_artists(elev, azim)
            moving += self._axis_artists(handles)
            legend_owner = self.figure if self.ax_close is not None else ax
            self.legend = legend_owner.legend(
                handles=handles,
                loc="lower center",
                fontsize=7,
                ncol=4,
                framealpha=0.9,
                bbox_to_anchor=(0.5, 0.0),
            )
        self._moving = moving
        self._background = None
        if animated:
            for artist in moving:
                artist.set_animated(True)
        self.index = -1

    def _box(self, length: float | None) -> tuple[np.ndarray, np.ndarray]:
        """Set the hull's length (default 0.12 of the scene) and return the scene's box around both paths."""
        traj = self.traj
        positions = (
            traj.states[:, :3]
            if traj.reference is None
            else np.vstack([traj.states[:, :3], traj.reference[:, :3]])
        )
        low, high = positions.min(axis=0), positions.max(axis=0)
        extent = float(np.max(high - low))
        self.length = float(length) if length is not None else float(np.clip(0.12 * extent, 0.3, None))
        pad = 0.6 * self.length
        return _thick_box(low - pad, high + pad)

    def _panels(self, ax, figsize, dpi, animated: bool):
        """The figure with the scene and close-up panels (or only ``ax``, when given); the scene's Axes."""
        if ax is not None:
            self.figure = ax.figure
            self.ax_close = None
            return ax
        if animated:  # a figure of the viewer's own, outside pyplot (never shown twice)
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            self.figure = Figure(figsize=figsize, dpi=dpi)
            FigureCanvasAgg(self.figure)
        else:
            self.figure = plt.figure(figsize=figsize, dpi=dpi)
        grid = self.figure.add_gridspec(
            1, 2, width_ratios=(1.75, 1.0), left=0.0, right=0.99, bottom=0.13, top=0.9, wspace=0.02
        )
        ax = self.figure.add_subplot(grid[0], projection="3d")
        self.ax_close = self.figure.add_subplot(grid[1], projection="3d")
        return ax

    def _scene_artists(self, ax) -> tuple[list, list]:
        """The start, the reference path and its ghost, the trail and the body: legend handles, moving."""
        traj = self.traj
        moving = []
        handles = [ax.plot(*traj.states[:1, :3].T, "o", color=BOOK_COLORS[0], ms=4, label="start")[0]]
        self.ghost = self.ghost_close = None
        if traj.reference is not None:
            r = traj.reference[:, :3]
            if np.ptp(r, axis=0).max() > 1e-9:
                handles += ax.plot(
                    *r.T, "--", color=_GHOST_COLOR, lw=1.2, label=f"{traj.reference_label} path"
                )
            self.ghost = self._collection(ax, ghost=True)
            moving.append(self.ghost)
            handles += ax.plot(
                [],
                [],
                "s",
                color=_GHOST_COLOR,
                alpha=0.5,
                ms=8,
                label=f"{traj.reference_label}: ghost vehicle",
            )
        (self.trail_line,) = ax.plot([], [], [], "-", color=BOOK_COLORS[0], lw=1.6, label="trail")
        handles.append(self.trail_line)
        self.body = self._collection(ax)
        moving += [self.trail_line, self.body]
        return handles, moving

    def _closeup_artists(self, elev: float, azim: float) -> list:
        """The close-up panel: its box, labels, the reference's ghost and the body (moving artists)."""
        self.body_close = None
        close = self.ax_close
        if close is None:
            return []
        moving = []
        box = 0.6 * np.ones(3)
        self._setup_axes(close, -box, box, elev, azim)
        close.set_xticklabels([])
        close.set_yticklabels([])
        close.set_zticklabels([])
        close.set_xlabel("x", fontsize=8, labelpad=-10)
        close.set_ylabel("y", fontsize=8, labelpad=-10)
        close.set_zlabel("z (down)", fontsize=8, labelpad=-10)
        close.set_title("close-up: attitude and body axes", fontsize=9)
        if self.traj.reference is not None:
            self.ghost_close = self._collection(close, ghost=True)
            moving.append(self.ghost_close)
        self.body_close = self._collection(close)
        moving.append(self.body_close)
        return moving

    def _axis_artists(self, handles: list) -> list:
        """The direction of motion (close-up only) and the body axes n, s, a with their labels (moving)."""
        moving = []
        self.velocity_line = None
        axes_ax = self.ax_close if self.ax_close is not None else self.ax
        if self.ax_close is not None:  # the direction of motion: along n unless the vehicle slips
            (self.velocity_line,) = self.ax_close.plot(
                [], [], [], ":", color=_VELOCITY_COLOR, lw=2.2, label="direction of motion"
            )
            moving.append(self.velocity_line)
            handles.append(self.velocity_line)
        for name, color in AXIS_COLORS.items():
            (line,) = axes_ax.plot([], [], [], "-", color=color, lw=2.4, label=f"body axis {name}")
            self.axis_lines[name] = line
            self.axis_labels[name] = axes_ax.text(0, 0, 0, name, color=color, fontsize=11, fontweight="bold")
            moving += [line, self.axis_labels[name]]
            handles.append(line)
        return moving

    @staticmethod
    def _setup_axes(ax, low, high, elev, azim) -> None:
        ax.set_xlim(low[0], high[0])
        ax.set_ylim(high[1], low[1])  # inverted, with z: the picture is not mirrored (see the module)
        ax.set_zlim(high[2], low[2])  # depth grows downwards
        ax.set_box_aspect(high - low, zoom=1.0)  # equal scales in x, y, z
        ax.view_init(elev=elev, azim=azim)
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(mpl.ticker.MaxNLocator(4))
        ax.tick_params(labelsize=7, pad=0)

    def _collection(self, ax, ghost: bool = False):
        if ghost:
            collection = Poly3DCollection(
                self._unit_faces, facecolor=_GHOST_COLOR, edgecolor="none", alpha=0.3
            )
        else:
            collection = Poly3DCollection(self._unit_faces, edgecolor="none")
        ax.add_collection3d(collection)
        return collection

    def _shade(self, R: np.ndarray) -> np.ndarray:
        normals = self._normals @ R.T
        facing = -(normals @ _LIGHT)
        shade = np.where(
            self._two_sided,
            0.75 + 0.25 * np.abs(facing),  # a fin is lit on either side
            0.5 + 0.5 * np.clip(facing, 0.0, 1.0),
        )
        colors = np.ones((len(normals), 4))
        colors[:, :3] = np.clip(self._base * shade[:, None], 0.0, 1.0)
        return colors

    def show(self, index: int) -> None:
        """Move every moving artist to sample ``index`` of the trajectory."""
        traj = self.traj
        q = traj.states[index]
        R = body_axes(q)
        body = self._unit_faces @ R.T
        colors = self._shade(R)
        self.body.set_verts(self.length * body + q[:3])
        self.body.set_facecolor(colors)
        if self.ghost is not None:
            qr = traj.reference[index]
            R_ref = body_axes(qr)
            self.ghost.set_verts(self.length * (self._unit_faces @ R_ref.T) + qr[:3])
        if self.body_close is not None:
            self.body_close.set_verts(body)
            self.body_close.set_facecolor(colors)
            if self.ghost_close is not None:
                self.ghost_close.set_verts(self._unit_faces @ R_ref.T)
            centre, scale = np.zeros(3), 1.0
        else:
            centre, scale = q[:3], self.length
        for k, (name, line) in enumerate(self.axis_lines.items()):
            reach = scale * (0.72 if name == "n" else 0.5)
            tip = centre + reach * R[:, k]
            line.set_data_3d(*np.c_[centre, tip])
            at = centre + (reach + 0.09 * scale) * R[:, k]
            self.axis_labels[name].set_position(at[:2])
            self.axis_labels[name].set_3d_properties(at[2], None)
        if self.velocity_line is not None:
            direction = _direction_of_motion(traj.states[:, :3], index)
            tip = 0.72 * direction if direction is not None else np.zeros(3)
            self.velocity_line.set_data_3d(*np.c_[np.zeros(3), tip])
        if self.trail:
            self.trail_line.set_data_3d(*traj.states[: index + 1, :3].T)
        self.index = index

    def readout(self, index: int) -> str:
        """What the frame shows, in words: time, position, attitude, distance to the reference."""
        traj = self.traj
        q = traj.states[index]
        roll, pitch, yaw = np.round(np.degrees(q[3:6])) + 0.0  # + 0.0: no "-0"
        text = (
            f"t = {traj.time[index]:.2f} s · p = ({q[0]:.2f}, {q[1]:.2f}, {q[2]:.2f}) m · roll "
            f"{roll:.0f}°, pitch {pitch:.0f}°, yaw {yaw:.0f}°"
        )
        if traj.reference is not None:
            distance = np.linalg.norm(q[:3] - traj.reference[index, :3])
            text += f" · {distance:.3g} m from the {traj.reference_label}"
        return text

    def draw(self) -> None:
        """Render the figure into its canvas (blitting the moving artists when animated)."""
        canvas = self.figure.canvas
        with plt.rc_context(book_style()):
            if not self.animated:
                canvas.draw()
                return
            if self._background is None:
                canvas.draw()  # the static scene, without the animated artists
                self._background = canvas.copy_from_bbox(self.figure.bbox)
            canvas.restore_region(self._background)
            for panel in (self.ax, self.ax_close):
                if panel is None:
                    continue
                mine = [a for a in self._moving if a.axes is panel]
                collections = [a for a in mine if isinstance(a, Poly3DCollection)]
                depth = {id(a): a.do_3d_projection() for a in collections}
                for artist in sorted(collections, key=lambda a: depth[id(a)], reverse=True):
                    panel.draw_artist(artist)
                for artist in mine:
                    if not isinstance(artist, Poly3DCollection):
                        panel.draw_artist(artist)

    def encode(self, fmt: str = "png") -> bytes:
        """The canvas as it was last drawn, as PNG or JPEG bytes."""
        from PIL import Image

        buffer = np.asarray(self.figure.canvas.buffer_rgba())
        out = io.BytesIO()
        if fmt == "jpeg":
            Image.fromarray(buffer[..., :3]).save(out, format="JPEG", quality=90)
        else:
            Image.fromarray(buffer).save(out, format="PNG", compress_level=1)
        return out.getvalue()

    def render(self, fmt: str = "png") -> bytes:
        """Draw the current frame and return it as PNG or JPEG bytes."""
        self.draw()
        return self.encode(fmt)


def _direction_of_motion(positions: np.ndarray, index: int) -> np.ndarray | None:
    """Unit direction of the path at sample ``index`` (central difference), or None where it stands still.

    Examples
    --------
    >>> p = np.array([[0.0, 0, 0], [1, 1, 0], [2, 2, 0]])
    >>> np.round(_direction_of_motion(p, 1), 3).tolist()
    [0.707, 0.707, 0.0]
    """
    before, after = positions[max(index - 1, 0)], positions[min(index + 1, len(positions) - 1)]
    step = after - before
    size = float(np.linalg.norm(step))
    return step / size if size > 1e-12 else None


def _thick_box(low: np.ndarray, high: np.ndarray, thinnest: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    """Widen the thin sides of a box about their centres to at least ``thinnest`` of its longest side.

    Scales stay equal (a metre is a metre in every direction); a level run is no longer drawn in a flat
    slab whose depth ticks overlap.

    Examples
    --------
    >>> low, high = _thick_box(np.array([0.0, 0.0, 1.0]), np.array([10.0, 5.0, 1.0]))
    >>> (high - low).tolist(), float(low[2] + high[2]) / 2
    ([10.0, 5.0, 3.0], 1.0)
    """
    span = high - low
    need = np.maximum(span, thinnest * float(np.max(span)))
    centre = 0.5 * (low + high)
    return centre - 0.5 * need, centre + 0.5 * need


def _frames(count: int, every: int | None) -> np.ndarray:
    if every is None:
        every = max(1, int(np.ceil(count / MAX_FRAMES)))
    if int(every) != every or every < 1:
        raise ArgumentError("viewer", "every", "a positive integer", every)
    frames = np.arange(0, count, int(every))
    if frames[-1] != count - 1:
        frames = np.append(frames, count - 1)  # always end on the last sample (where the run stopped)
    return frames


class Viewer:
    """A played view of one run (see the module docstring); build it with :func:`show`.

    Attributes
    ----------
    trajectory : Trajectory
    frames : (F,) array of int
        The samples of the run shown as frames.
    figure : matplotlib Figure
    frame_index : int
        The frame currently shown.
    frame_ms : float
        Measured time to move the artists, render and encode one frame for the widget (milliseconds).

    Parameters
    ----------
    traj : Trajectory
        The run.
    every, trail, length, figsize, dpi, fps, title
        As for :func:`show`, which builds the viewer from any kind of run.

    Examples
    --------
    >>> import numpy as np
    >>> viewer = Viewer(trajectory((np.linspace(0.0, 1.0, 3), np.zeros((3, 6)))), figsize=(4, 2), dpi=40)
    >>> len(viewer.frames), viewer.time, viewer.frame_ms > 0
    (3, 0.0, True)
    """

    def __init__(
        self,
        traj: Trajectory,
        *,
        every: int | None = None,
        trail: bool = True,
        length: float | None = None,
        figsize=(10.0, 4.6),
        dpi: int = 80,
        fps: float = 10.0,
        title: str | None = None,
    ):
        self.trajectory = traj
        self.frames = _frames(len(traj.time), every)
        if not fps > 0:
            raise ArgumentError("Viewer", "fps", "a positive number", fps)
        self.fps = float(fps)
        self._scene = _Scene(
            traj, trail=trail, length=length, figsize=figsize, dpi=dpi, title=title, animated=True
        )
        self.figure = self._scene.figure
        self._widget = None
        self._html = None
        self.frame_index = 0
        self._scene.show(int(self.frames[-1]))
        self._scene.render("jpeg")  # the background and the compiled rotation: not part of a frame's cost
        start = _time.perf_counter()
        self._scene.show(int(self.frames[0]))
        self._jpeg = self._scene.render("jpeg")
        self.frame_ms = 1e3 * (_time.perf_counter() - start)
        self._png = None

    # -------------------------------------------------------------- frames
    def set_frame(self, index: int) -> Viewer:
        """Show frame ``index`` (0 <= index < len(frames)); updates the widget's picture if it exists.

        Parameters
        ----------
        index : int
            The frame, ``0 <= index < len(frames)`` (an IndexError otherwise).

        Returns
        -------
        Viewer
            The viewer itself (so calls chain).

        Examples
        --------
        >>> import numpy as np
        >>> t = np.linspace(0.0, 2.0, 5)  # 1 m/s along x:
        >>> viewer = show((t, np.c_[t, np.zeros((5, 5))]), figsize=(4, 2), dpi=40)
        >>> viewer.set_frame(2).time, viewer.frame_index
        (1.0, 2)
        >>> viewer.set_frame(9)
        Traceback (most recent call last):
        ...
        IndexError: frame 9 out of range: the viewer has 5 frames
        """
        index = int(index)
        if not 0 <= index < len(self.frames):
            raise IndexError(f"frame {index} out of range: the viewer has {len(self.frames)} frames")
        self.frame_index = index
        self._scene.show(int(self.frames[index]))
        self._jpeg = self._scene.render("jpeg")
        self._png = None
        if self._widget is not None:
            self._image.value = self._jpeg
            self._clock.value = self._clock_text()
            if self._slider.value != index:
                self._slider.value = index
        return self

    def image(self, fmt: str = "png") -> bytes:
        """The current frame as PNG (default) or JPEG bytes (the widget shows the JPEG).

        Parameters
        ----------
        fmt : {"png", "jpeg"}, default "png"
            The encoding.

        Examples
        --------
        >>> import numpy as np
        >>> t = np.linspace(0.0, 2.0, 5)  # 1 m/s along x:
        >>> viewer = show((t, np.c_[t, np.zeros((5, 5))]), figsize=(4, 2), dpi=40)
        >>> viewer.image()[:4], viewer.image("jpeg")[:3]
        (b'\\x89PNG', b'\\xff\\xd8\\xff')
        """
        if fmt == "jpeg":
            return self._jpeg
        if self._png is None:
            self._scene.show(int(self.frames[self.frame_index]))
            self._png = self._scene.render("png")
        return self._png

    @property
    def time(self) -> float:
        """Time of the current frame [s]."""
        return float(self.trajectory.time[self.frames[self.frame_index]])

    # -------------------------------------------------------------- the widget
    @property
    def widget(self):
        """The JupyterLab widget: Play and a frame slider (linked in the browser) above the picture."""
        if self._widget is None:
            import ipywidgets as widgets

            interval = int(max(1000.0 / self.fps, 2.0 * self.frame_ms))
            self._play = widgets.Play(
                value=0,
                min=0,
                max=len(self.frames) - 1,
                step=1,
                interval=interval,
                description="play",
                tooltip="play the run",
            )
            self._slider = widgets.IntSlider(
                value=self.frame_index,
                min=0,
                max=len(self.frames) - 1,
                description="frame",
                continuous_update=True,
                readout=False,
                layout={"width": "50%"},
            )
            self._clock = widgets.Label(self._clock_text())
            widgets.jslink((self._play, "value"), (self._slider, "value"))
            self._image = widgets.Image(value=self._jpeg, format="jpeg")
            self._slider.observe(self._on_slider, names="value")
            self._widget = widgets.VBox([widgets.HBox([self._play, self._slider]), self._clock, self._image])
        return self._widget

    def _clock_text(self) -> str:
        return f"frame {self.frame_index + 1}/{len(self.frames)}: {self.readout()}"

    def readout(self) -> str:
        """The current frame in words (time, position, attitude, distance to the reference).

        Examples
        --------
        >>> import numpy as np
        >>> t = np.linspace(0.0, 2.0, 5)  # 1 m/s along x:
        >>> show((t, np.c_[t, np.zeros((5, 5))]), figsize=(4, 2), dpi=40).set_frame(2).readout()
        't = 1.00 s · p = (1.00, 0.00, 0.00) m · roll 0°, pitch 0°, yaw 0°'
        """
        return self._scene.readout(int(self.frames[self.frame_index]))

    def _on_slider(self, change) -> None:
        if change["new"] != self.frame_index:
            self.set_frame(change["new"])

    # -------------------------------------------------------------- the static page
    def to_html(self) -> str:
        """A self-contained HTML animation of all frames (JPEG frames, no URL; computed once).

        Examples
        --------
        >>> import numpy as np
        >>> t = np.linspace(0.0, 2.0, 5)  # 1 m/s along x:
        >>> page = show((t, np.c_[t, np.zeros((5, 5))]), figsize=(4, 2), dpi=40).to_html()
        >>> page.startswith('<div class="nh-viewer"'), "http" in page  # nothing to fetch from the network
        (True, False)
        """
        if self._html is None:
            images, readouts = [], []
            for sample in self.frames:
                self._scene.show(int(sample))
                images.append(base64.b64encode(self._scene.render("jpeg")).decode("ascii"))
                readouts.append(self._scene.readout(int(sample)))
            self._scene.show(int(self.frames[self.frame_index]))  # back to the frame the widget shows
            self._html = _player_html(images, readouts, self.fps)
        return self._html

    def _repr_mimebundle_(self, include=None, exclude=None) -> dict:
        bundle = dict(self.widget._repr_mimebundle_(include=include, exclude=exclude) or {})
        bundle["text/html"] = self.to_html()
        bundle["image/png"] = base64.b64encode(self.image()).decode("ascii")
        bundle["text/plain"] = repr(self)
        return bundle

    def __repr__(self) -> str:
        traj = self.trajectory
        return (
            f"Viewer({traj.label}: {len(self.frames)} frames over {traj.time[0]:g}..{traj.time[-1]:g} s, "
            f"frame {self.frame_index})"
        )


_PLAYER = """<div class="nh-viewer" id="{id}" style="display:inline-block;text-align:center">
<img id="{id}-img" alt="the vehicle at frame 1" src="data:image/jpeg;base64,{first}" style="max-width:100%">
<div style="font:13px sans-serif;margin:4px 0">
<button type="button" id="{id}-play" title="play / pause" aria-label="play / pause">&#9654; play</button>
<input type="range" id="{id}-slider" min="0" max="{last}" value="0" step="1"
 style="width:55%;vertical-align:middle" aria-label="frame">
</div>
<div id="{id}-clock" style="font:12px sans-serif">{readout0}</div></div>
<script>
(function() {{
  var frames = {frames};
  var readouts = {readouts};
  var root = "{id}", k = 0, timer = null;
  var img = document.getElementById(root + "-img"), slider = document.getElementById(root + "-slider");
  var clock = document.getElementById(root + "-clock"), button = document.getElementById(root + "-play");
  function show(i) {{
    k = i; slider.value = i;
    img.src = "data:image/jpeg;base64," + frames[i];
    img.alt = "the vehicle at frame " + (i + 1);
    clock.textContent = readouts[i];
  }}
  function stop() {{ clearInterval(timer); timer = null; button.innerHTML = "&#9654; play"; }}
  button.onclick = function() {{
    if (timer) {{ stop(); return; }}
    if (k >= frames.length - 1) show(0);
    button.innerHTML = "&#10074;&#10074; pause";
    timer = setInterval(function() {{ if (k >= frames.length - 1) stop(); else show(k + 1); }}, {interval});
  }};
  slider.oninput = function() {{ show(parseInt(slider.value)); }};
}})();
</script>
"""


def _player_html(images: Sequence[str], readouts: Sequence[str], fps: float) -> str:
    """A small, self-contained player: the frames as base64 JPEG, a play button and a slider."""
    import html
    import json
    import uuid

    return _PLAYER.format(
        id=f"nh-viewer-{uuid.uuid4().hex[:12]}",
        first=images[0],
        last=len(images) - 1,
        readout0=html.escape(readouts[0]),
        frames=json.dumps(list(images)),
        readouts=json.dumps(list(readouts)),
        interval=int(round(1000.0 / fps)),
    )


# ------------------------------------------------------------------------------------ the public functions
def show(
    run,
    *,
    reference=None,
    reference_parameters=None,
    row: int | None = None,
    every: int | None = None,
    trail: bool = True,
    length: float | None = None,
    figsize=(10.0, 4.6),
    dpi: int = 80,
    fps: float = 10.0,
    title: str | None = None,
) -> Viewer:
    """A played 3-D view of ``run``: a widget in JupyterLab, an embedded animation in the HTML edition.

    Parameters
    ----------
    run : see :func:`trajectory`
    reference, reference_parameters, row : see :func:`trajectory`
    every : int, optional
        Show every ``every``-th sample (default: at most 100 frames; the last sample is always shown).
    trail : bool
        Draw the path travelled so far.
    length : float, optional
        Hull length in metres in the scene panel (default: 14 % of the scene, between 0.3 and 3 m).
    figsize, dpi : the figure's size
    fps : float
        Frames per second when playing.
    title : str, optional
        Replaces the run's label in the title.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 2.0, 5)  # 1 m/s along x:
    >>> q = np.c_[t, np.zeros((5, 5))]
    >>> viewer = show((t, q), figsize=(4, 2), dpi=40)
    >>> viewer
    Viewer(AUV: 5 frames over 0..2 s, frame 0)
    >>> show((t, q), every=2, figsize=(4, 2), dpi=40).frames
    array([0, 2, 4])
    """
    traj = trajectory(run, reference=reference, reference_parameters=reference_parameters, row=row)
    return Viewer(
        traj, every=every, trail=trail, length=length, figsize=figsize, dpi=dpi, fps=fps, title=title
    )


def animation_html(run, **options) -> str:
    """A self-contained HTML animation of ``run`` (no network: no URL in it); options as for :func:`show`.

    Parameters
    ----------
    run : see :func:`trajectory`
        The run.
    **options
        Keywords of :func:`show` (``every``, ``fps``, ``figsize``, ``dpi``, ...).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 2.0, 5)
    >>> q = np.zeros((5, 6))
    >>> q[:, 0] = t  # 1 m/s along x
    >>> page = animation_html((t, q), every=2, fps=5.0, figsize=(4, 2), dpi=40)
    >>> "setInterval" in page, "http" in page  # a script that plays the frames, no URL
    (True, False)
    """
    from ..core.validation import check_keywords

    return show(run, **check_keywords(options, show, where="animation_html", exclude=("run",))).to_html()


def frame(
    run,
    *,
    time: float | None = None,
    index: int | None = None,
    ax=None,
    reference=None,
    reference_parameters=None,
    row: int | None = None,
    trail: bool = True,
    length: float | None = None,
    figsize=(10.0, 4.6),
    dpi: int = 100,
    title: str | None = None,
    elev: float = 24.0,
    azim: float = -58.0,
):
    """Draw one picture of ``run`` at ``time`` (nearest sample) or sample ``index`` (default: the last).

    Returns the matplotlib Figure (``ax``'s figure when an Axes3D is given); a pyplot figure, so that
    ``plt.show()`` or the inline backend shows it like any other.

    Parameters
    ----------
    run : see :func:`trajectory`
        The run.
    time : float, optional
        The time shown (the nearest sample); not together with ``index``.
    index : int, optional
        The sample shown (default: the last).
    ax : Axes3D, optional
        Where to draw (default: a new figure).
    reference, reference_parameters, row : see :func:`trajectory`
        The reference drawn, and which run of a batch.
    trail : bool, default True
        Draw the path travelled so far.
    length : float, optional
        Hull length in metres (default: 14 % of the scene, between 0.3 and 3 m).
    figsize : (float, float), default (10.0, 4.6)
        The figure's size in inches.
    dpi : int, default 100
        Its resolution.
    title : str, optional
        Replaces the run's label in the title.
    elev, azim : float
        The camera's elevation and azimuth in degrees.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 1, 5)
    >>> fig = frame((t, np.zeros((5, 6))), time=0.5)
    >>> bool(fig.axes[0].get_zlim()[0] > fig.axes[0].get_zlim()[1])  # depth grows downwards
    True
    >>> plt.close(fig)
    """
    traj = trajectory(run, reference=reference, reference_parameters=reference_parameters, row=row)
    if time is not None and index is not None:
        raise ArgumentError("viewer.frame", "index", "None when time is given (give time or index)", index)
    if time is not None:
        index = int(np.argmin(np.abs(traj.time - time)))
    if index is None:
        index = len(traj.time) - 1
    scene = _Scene(
        traj, trail=trail, length=length, figsize=figsize, dpi=dpi, ax=ax, title=title, elev=elev, azim=azim
    )
    scene.show(index)
    return scene.figure


def measure(run=None, repeats: int = 40) -> dict:
    """Milliseconds per frame on this machine: moving the artists, rendering, encoding (the widget's path).

    ``python -m nonholonomic.book.viewer`` prints the numbers for scenario A on the AUV.

    Parameters
    ----------
    run : see :func:`trajectory`, optional
        The run shown (default: scenario A on the AUV over 12 s).
    repeats : int, default 40
        Number of frames timed; the medians are reported.

    Returns
    -------
    dict
        Milliseconds per step of a frame, the number of frames, and the time and size of
        :func:`animation_html`.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 2.0, 5)
    >>> q = np.zeros((5, 6))
    >>> q[:, 0] = t  # 1 m/s along x
    >>> timing = measure((t, q), repeats=3)
    >>> timing["frames"], timing["one widget frame, wall [ms]"] > 0
    (5, True)
    """
    if run is None:
        from .scenarios import scenario_a

        run = scenario_a(t_final=12.0).run("original")
    v = show(run)
    scene = v._scene
    moves, draws, pngs, jpegs, frame_wall, frame_cpu = [], [], [], [], [], []
    for k in range(repeats):
        i = int(v.frames[k % len(v.frames)])
        t0 = _time.perf_counter()
        scene.show(i)
        t1 = _time.perf_counter()
        scene.draw()
        t2 = _time.perf_counter()
        scene.render("png")
        t3 = _time.perf_counter()
        scene.render("jpeg")
        t4 = _time.perf_counter()
        moves.append(t1 - t0)
        draws.append(t2 - t1)
        pngs.append(t3 - t2)
        jpegs.append(t4 - t3)
        w0, c0 = _time.perf_counter(), _time.process_time()
        v.set_frame(k % len(v.frames))  # the widget's whole path: move, blit, JPEG
        frame_wall.append(_time.perf_counter() - w0)
        frame_cpu.append(_time.process_time() - c0)
    t0 = _time.perf_counter()
    html = v.to_html()
    t_html = _time.perf_counter() - t0

    def ms(values):
        return 1e3 * float(np.median(values))

    return {
        "move the artists [ms]": ms(moves),
        "draw (blit) [ms]": ms(draws),
        "draw + PNG [ms]": ms(pngs),
        "draw + JPEG, one HTML frame [ms]": ms(jpegs),
        "one widget frame, wall [ms]": ms(frame_wall),
        "one widget frame, CPU [ms]": ms(frame_cpu),
        "frames": len(v.frames),
        "animation_html [s]": t_html,
        "animation_html [MB]": len(html) / 1e6,
    }


if __name__ == "__main__":  # pragma: no cover
    for key, value in measure().items():
        print(f"{key:36s} {value:.3g}")
