"""The pictures: drawn from the library's objects, with the facts they show checked."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest
import sympy as sp

import nonholonomic as nh
import nonholonomic.book.pictures as pictures
import nonholonomic.book.viewer  # nh.viewer below


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def test_field_values_are_the_models_fields_and_their_bracket():
    uni = nh.models.unicycle()
    rng = np.random.default_rng(3)
    q = rng.uniform(-2, 2, (20, 3))
    values = pictures.field_values(uni, q)
    theta = q[:, 2]
    assert np.allclose(values["g1"], np.column_stack([np.cos(theta), np.sin(theta), 0 * theta]))
    assert np.allclose(values["g2"], np.tile([0.0, 0.0, 1.0], (20, 1)))
    # seed eq. (2.10): [g1, g2] = (sin theta, -cos theta, 0) for the unicycle (notebook 02.02)
    assert np.allclose(values["[g1,g2]"], np.column_stack([np.sin(theta), -np.cos(theta), 0 * theta]))


def test_the_car_gets_its_length_three_bracket_the_sideways_direction():
    car = nh.models.kinematic_car(wheelbase=1.0)
    q = np.array([[0.0, 0.0, 0.4, 0.3]])
    values = pictures.field_values(car, q)
    assert list(values) == ["g1", "g2", "[g1,g2]", "[g1,[g1,g2]]"]
    b = values["[g1,g2]"][0]
    assert np.allclose(b[:2], 0) and np.isclose(b[2], -1 / np.cos(0.3) ** 2), "[g1,g2] turns the car only"
    side = values["[g1,[g1,g2]]"][0]
    heading = np.array([np.cos(0.4), np.sin(0.4)])
    assert abs(side[:2] @ heading) < 1e-12 and np.linalg.norm(side[:2]) > 0.5, "[g1,[g1,g2]] is sideways"
    with pytest.raises(nh.SingularConfigurationError):
        pictures.field_values(car, [[0.0, 0.0, 0.0, np.pi / 2]])


def test_vector_fields_draw_one_panel_per_field_and_the_loop():
    fig = pictures.vector_fields("unicycle", theta=0.5, loop_eps=0.3)
    assert [ax.get_title().splitlines()[0] for ax in fig.axes] == ["g1", "g2", "[g1,g2]"]
    assert "pure rotation" in " ".join(t.get_text() for t in fig.axes[1].texts), "g2 does not move (x, y)"
    legend = fig.axes[-1].get_legend()
    assert legend is not None and any("loop" in t.get_text() for t in legend.get_texts())
    assert len(pictures.vector_fields("car", loop_eps=None).axes) == 4


def test_auv_frames_draws_the_body_axes_of_the_model():
    q = np.array([1.0, 0.5, 2.0, 0.4, -0.2, 0.7])
    fig = pictures.auv_frames(q, length=1.0)
    ax = fig.axes[0]
    labels = {t.get_text() for t in ax.texts}
    assert {"n", "s", "a", "X (north)", "Y (east)", "Z (down)"} <= labels
    assert ax.get_zlim()[0] > ax.get_zlim()[1] and ax.get_ylim()[0] > ax.get_ylim()[1], "NED, not mirrored"
    R = np.array(nh.models.rotation_matrix(*map(sp.Float, q[3:])), dtype=float)
    from matplotlib.colors import same_color

    n_line = next(line for line in ax.lines if same_color(line.get_color(), nh.viewer.AXIS_COLORS["n"]))
    x, y, z = (np.asarray(v) for v in n_line.get_data_3d())
    direction = np.array([x[1] - x[0], y[1] - y[0], z[1] - z[0]])
    assert np.allclose(direction / np.linalg.norm(direction), R[:, 0]), "the n arrow is the first column of R"


def test_car_geometry_uses_the_models_constraints():
    fig = pictures.car_geometry((0.0, 0.0, 0.5, 0.6), wheelbase=2.0)
    ax = fig.axes[0]
    texts = " ".join(t.get_text() for t in ax.texts)
    assert "θ" in texts and "φ" in texts and "l = 2 m" in texts
    legend = " ".join(t.get_text() for t in ax.get_legend().get_texts())
    assert f"{2.0 / np.tan(0.6):.2f} m" in legend, "the turning centre is at l / tan(phi)"


def test_pd_phase_portrait_marks_the_singular_line():
    fig = pictures.pd_phase_portrait(kp=4.0, kv=4.0, singular_rate=-1.0)
    ax = fig.axes[0]
    assert "poles -2, -2" in ax.get_title()
    legend = " ".join(t.get_text() for t in ax.get_legend().get_texts())
    assert "zeta1" in legend
    complex_poles = pictures.pd_phase_portrait(kp=5.0, kv=2.0, singular_rate=None)
    assert "-1-2j" in complex_poles.axes[0].get_title()


def test_power_phase_portrait_follows_the_averaged_flow():
    fig = pictures.power_phase_portrait(starts=2, horizon=4 * np.pi, radius=0.4)
    ax = fig.axes[0]
    runs = [line for line in ax.lines if line.get_marker() == "o" and len(line.get_xdata()) > 1]
    assert len(runs) == 2
    for line in runs:
        z = np.column_stack([line.get_xdata(), line.get_ydata()])
        assert np.all(np.diff(np.linalg.norm(z, axis=1)) < 0), (
            "the corrected law brings |z| in, period by period"
        )
    seed = pictures.power_phase_portrait(variant="seed", simulate=False)
    assert "+c ρ z / 4" in seed.axes[0].get_title()


def test_pole_plot_shades_the_stable_half_plane_and_counts_repeated_poles():
    fig = pictures.pole_plot({"tracker": nh.controllers.ApproximateLinearization(), "printed": [2, 2, -2]})
    ax = fig.axes[0]
    assert ax.get_xlabel() == "Re s [1/s]" and ax.get_ylabel() == "Im s [1/s]"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[0] == "stable: Re s < 0" and "tracker: 6 poles" in labels
    assert {"×6", "×2"} <= {t.get_text() for t in ax.texts}
    assert ax.get_xlim()[1] > 2, "a pole in the right half-plane stays in view"
