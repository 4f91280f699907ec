"""The vehicle viewer: body axes from the model, a picture that is not mirrored, frames that advance, an
offline HTML animation, and every kind of run it accepts."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
import sympy as sp
from mpl_toolkits.mplot3d import proj3d

import nonholonomic as nh
import nonholonomic.book.viewer as viewer
from nonholonomic.core.errors import ArgumentError
from nonholonomic.models.auv import rotation_matrix

RNG = np.random.default_rng(1010)


def random_states(count: int) -> np.ndarray:
    return np.column_stack(
        [
            RNG.uniform(-3, 3, (count, 3)),
            RNG.uniform(-np.pi, np.pi, count),
            RNG.uniform(-1.4, 1.4, count),
            RNG.uniform(-np.pi, np.pi, count),
        ]
    )


def helix(samples: int = 61) -> tuple[np.ndarray, np.ndarray]:
    t = np.linspace(0.0, 6.0, samples)
    q = np.column_stack([t, np.sin(t), 1 + 0.2 * t, 0.5 * t, 0.2 * np.sin(t), np.cos(t)])
    return t, q


# ------------------------------------------------------------------------------------------ body axes
def test_body_axes_are_the_columns_of_the_models_rotation_matrix():
    phi, theta, psi = sp.symbols("phi theta psi", real=True)
    R = rotation_matrix(phi, theta, psi)
    for q in random_states(20):
        expected = np.array(R.subs({phi: q[3], theta: q[4], psi: q[5]}), dtype=float)
        got = viewer.body_axes(q)
        assert np.allclose(got, expected, atol=1e-12), f"body axes at {q}: {got} instead of {expected}"
        assert np.allclose(got.T @ got, np.eye(3), atol=1e-12) and np.isclose(np.linalg.det(got), 1.0)


def test_body_axes_agree_with_the_auv_model_fields_and_constraints():
    """n is the surge direction of g1 (J1, seed eq. (3.3)); s and a are the constraint rows (3.8)."""
    auv = nh.models.auv()
    q = random_states(50)
    axes = viewer.body_axes(q)
    G = auv.G_numeric(q)
    C = auv.constraints_numeric(q)
    assert np.allclose(axes[:, :, 0], G[:, :3, 0], atol=1e-12), "n differs from the surge field g1"
    assert np.allclose(axes[:, :, 1], C[:, 0, :3], atol=1e-12), "s differs from the first constraint row"
    assert np.allclose(axes[:, :, 2], C[:, 1, :3], atol=1e-12), "a differs from the second constraint row"


def test_the_drawn_vehicle_points_its_nose_along_n_and_its_sail_along_minus_a():
    for q in random_states(10):
        R = viewer.body_axes(q)
        faces = viewer.vehicle_faces(q, length=2.0)
        offsets = faces.reshape(-1, 3) - q[:3]
        along_n = offsets @ R[:, 0]
        assert np.isclose(along_n.max(), 1.0, atol=1e-9), (
            f"the nose is {along_n.max()} m ahead, not L/2 = 1 m"
        )
        hull_faces, fins = viewer.hull(2.0)
        sail = faces[len(hull_faces)]  # the first fin is the sail
        assert np.all((sail - q[:3]) @ R[:, 2] < 0), "the sail must stand on the back (towards -a, up)"


def test_the_picture_is_not_mirrored_and_depth_grows_downwards():
    t, q = helix()
    fig = viewer.frame((t, q))
    ax = fig.axes[0]
    assert ax.get_zlim()[0] > ax.get_zlim()[1], f"z (depth) must grow downwards; zlim = {ax.get_zlim()}"
    assert ax.get_ylim()[0] > ax.get_ylim()[1], f"y must be inverted with z; ylim = {ax.get_ylim()}"

    def handedness(axes) -> float:
        o = np.array(proj3d.proj_transform(0, 0, 0, axes.get_proj()))
        e = [np.array(proj3d.proj_transform(*v, axes.get_proj())) - o for v in np.eye(3) * 0.5 + [0, 0, 0]]
        return float(np.sign(np.linalg.det(np.array(e))))

    import matplotlib.pyplot as plt

    plain = plt.figure().add_subplot(projection="3d")  # matplotlib's own, right-handed with z up
    plain.set_xlim(ax.get_xlim()[0], ax.get_xlim()[1])
    plain.set_ylim(min(ax.get_ylim()), max(ax.get_ylim()))
    plain.set_zlim(min(ax.get_zlim()), max(ax.get_zlim()))
    plain.set_box_aspect(ax.get_box_aspect())
    plain.view_init(elev=ax.elev, azim=ax.azim)
    fig.canvas.draw()
    plain.figure.canvas.draw()
    assert handedness(ax) == handedness(plain), (
        "the (x, y, z-down) frame must be drawn with the handedness of a right-handed frame "
        f"(got {handedness(ax)}, a right-handed frame gives {handedness(plain)})"
    )
    plt.close("all")


# ------------------------------------------------------------------------------------------ frames
def test_frames_advance_and_the_picture_changes():
    t, q = helix()
    v = viewer.show((t, q), reference=q + np.array([0.0, 0.5, 0.0, 0.0, 0.0, 0.0]), every=5)
    assert v.frames[0] == 0 and v.frames[-1] == len(t) - 1, "the frames start at 0 and end on the last sample"
    assert np.all(np.diff(v.frames) > 0)
    first = v.image()
    seen = {first}
    for k in (1, len(v.frames) // 2, len(v.frames) - 1):
        v.set_frame(k)
        assert v.frame_index == k and np.isclose(v.time, t[v.frames[k]])
        seen.add(v.image())
    assert len(seen) == 4, "every frame shown must be a different picture"
    assert v.set_frame(0).image() == first, "going back to frame 0 must redraw the same picture"
    assert v.frame_ms > 0
    with pytest.raises(IndexError, match="out of range"):
        v.set_frame(len(v.frames))


def test_the_direction_of_motion_lies_on_the_nose_unless_the_vehicle_slips():
    run = nh.simulation.simulate(nh.models.auv(), [0, 0, 1, 0.2, 0.3, 0.1], 3.0, [1.0, 0.3, 0.2, 0.4],
                                 timepts=np.linspace(0, 3, 301))  # fmt: skip
    v = viewer.show(run, every=10)
    scene = v._scene  # the test reads the drawn line
    for k in (1, len(v.frames) // 2, len(v.frames) - 2):
        v.set_frame(k)
        tip = np.array(scene.velocity_line.get_data_3d())[:, 1]
        nose = viewer.body_axes(run.states[v.frames[k]])[:, 0]
        angle = np.arccos(np.clip(tip @ nose / np.linalg.norm(tip), -1, 1))
        assert angle < 2e-3, f"a kinematic AUV moves along its nose; the drawn motion is {angle:.2g} rad off"
    # a vehicle that points along x while it moves along y slips by 90 degrees, and the picture says so
    t = np.linspace(0, 1, 11)
    sideways = np.column_stack([np.zeros(11), t, np.ones(11), np.zeros((11, 3))])
    v = viewer.show((t, sideways), every=1)
    v.set_frame(5)
    tip = np.array(v._scene.velocity_line.get_data_3d())[:, 1]
    assert np.allclose(tip / np.linalg.norm(tip), [0, 1, 0]), f"expected the motion along y; drew {tip}"


def test_the_widget_plays_and_scrubs():
    import ipywidgets as widgets

    t, q = helix()
    v = viewer.show((t, q), every=6)
    w = v.widget
    assert isinstance(w, widgets.VBox)
    assert v._play.max == v._slider.max == len(v.frames) - 1
    before = v._image.value
    v._slider.value = 3  # what the Play button does through jslink, and a reader dragging the slider
    assert v.frame_index == 3 and v._image.value != before, "moving the slider must show another frame"
    assert "frame 4/" in v._clock.value and "t = " in v._clock.value
    v.set_frame(5)
    assert v._slider.value == 5, "set_frame must move the slider too"
    assert v._play.interval >= 1000 / v.fps


def test_mimebundle_has_the_widget_the_offline_animation_and_a_picture():
    t, q = helix(31)
    v = viewer.show((t, q), every=3)
    bundle = v._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in bundle
    assert "image/png" in bundle, "scripts/build_html.py drops the widget view only when image/png is present"
    assert bundle["text/html"] == v.to_html()


def test_animation_html_is_self_contained():
    t, q = helix()
    html = viewer.animation_html((t, q), every=6, reference=q + np.array([0.0, 0.5, 0.0, 0.0, 0.0, 0.0]))
    assert not re.search(r"https?:|//cdn|<link", html), (
        "the animation must not load anything from the network"
    )
    frames = json.loads(re.search(r"var frames = (\[.*?\]);", html, re.S).group(1))
    assert len(frames) == len(viewer._frames(len(t), 6)), f"{len(frames)} frames embedded"
    assert all(f.startswith("/9j/") for f in frames), "every frame is a JPEG (FF D8 FF is '/9j/' in base64)"
    assert "<script>" in html and "data:image/jpeg;base64," in html
    assert "from the reference" in html, "the readout names the distance to the reference"


# ------------------------------------------------------------------------------------------ runs
def test_an_open_loop_run_of_the_auv():
    run = nh.simulation.simulate(nh.models.auv(), [0, 0, 1, 0, 0, 0], 2.0, [1.0, 0.3, 0.1, 0.2])
    traj = viewer.trajectory(run)
    assert traj.states.shape == run.states.shape and traj.reference is None
    v = viewer.show(run)
    assert v.trajectory.label == "auv"


def test_a_closed_loop_tracking_run_brings_its_reference():
    run = nh.scenarios.scenario_a(t_final=2.0).run("chained")
    traj = viewer.trajectory(run)
    assert np.allclose(traj.states, run.original_states) and np.allclose(
        traj.reference, run.reference_original_states
    )
    assert "approximate linearization" in traj.label


def test_a_point_stabilization_run_has_the_origin_as_target():
    scenario = nh.scenarios.scenario_c(t_final=2.0)
    run = nh.closed_loop.simulate_closed_loop(
        scenario.controller, "power", scenario.initial_state_for("power"), 2.0, timepts=np.linspace(0, 2, 41)
    )
    traj = viewer.trajectory(run)
    assert np.allclose(traj.reference, 0.0) and traj.reference_label.startswith("target")
    assert "target" in viewer.show(run, every=20).readout()


def test_a_batch_row_in_chained_coordinates_is_mapped_back_to_the_vehicle():
    scenario = nh.scenarios.scenario_a(t_final=2.0)
    x0 = np.array([scenario.initial_state_for("chained"), scenario.reference.chained_states(0.0)[0]])
    batch = nh.closed_loop.simulate_batch(
        scenario.controller, "chained", x0, 2.0, reference=scenario.reference, timepts=np.linspace(0, 2, 21)
    )
    traj = viewer.trajectory(batch, row=0, reference=scenario.reference)
    expected = nh.forms.auv_chained().from_chained(batch.states[0][:, :6])
    assert np.allclose(traj.states, expected)
    assert np.allclose(traj.reference, scenario.reference.original_states(batch.time), atol=1e-12)
    with pytest.raises(ArgumentError, match="row must be the row to draw"):
        viewer.trajectory(batch)


def test_wrong_inputs_are_refused_with_a_reason():
    t, q = helix()
    with pytest.raises(ArgumentError, match=r"states must be shape \(T, 6\)"):
        viewer.trajectory((t, q[:, :4]))
    with pytest.raises(ArgumentError, match=r"run must be times of shape \(61,\)"):
        viewer.trajectory((t[:-1], q))
    run = nh.simulation.simulate(nh.models.unicycle(), [0, 0, 0], 1.0, [1.0, 0.0])
    with pytest.raises(ArgumentError, match="run must be a run of the AUV; got unicycle"):
        viewer.trajectory(run)
    with pytest.raises(TypeError, match="run must be"):
        viewer.trajectory("a run")
    with pytest.raises(ArgumentError, match="every must be a positive integer"):
        viewer.show((t, q), every=0)


def test_frame_draws_into_a_given_axes():
    import matplotlib.pyplot as plt

    t, q = helix()
    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    assert viewer.frame((t, q), ax=ax, time=3.0) is fig
    assert len(fig.axes) == 1 and ax.collections, "the vehicle is drawn into the given axes"
    plt.close(fig)
