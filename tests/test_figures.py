"""The seed's figures 4.1-4.34: readable transients, legends off the data, no hidden curves, the arrival."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from nonholonomic import diagnostics, figures, plotting, scenarios


@pytest.fixture(scope="module")
def runs():
    return {
        "A": scenarios.scenario_a().run("original"),
        "B": scenarios.scenario_b().run("original"),
        "C": scenarios.scenario_c().run("original"),
    }


def draw(number, run):
    fig = figures.make_figure(number, run)
    fig.canvas.draw()
    return fig, fig.axes[0]


@pytest.mark.parametrize("number", sorted(figures.FIGURES, key=lambda n: int(n.split(".")[1])))
def test_every_figure_says_its_horizon_and_keeps_its_legend_off_the_axes(runs, number):
    spec = figures.FIGURES[number]
    fig, ax = draw(number, runs[spec.scenario])
    try:
        title = ax.get_title()
        t_final = runs[spec.scenario].time[-1]
        assert f"{t_final:g} s" in title, title
        legend = ax.get_legend()
        assert legend is not None
        box, frame = legend.get_window_extent(), ax.get_window_extent()
        assert box.x0 >= frame.x1 - 1, f"figure {number}: the legend overlaps the axes"
        assert ax.get_xlabel().startswith("time [s]") and "[" in ax.get_ylabel()
    finally:
        plt.close(fig)


def test_tracking_figures_focus_on_the_transient_and_say_what_follows(runs):
    window = figures.focus_window(runs["A"])
    assert window[0] == 0.0 and 4.0 <= window[1] <= 10.0, window
    fig, ax = draw("4.1", runs["A"])
    try:
        assert ax.get_xlim() == pytest.approx(window)
        assert f"first {window[1]:g} s of 20 s; afterwards every |error| <" in ax.get_title()
    finally:
        plt.close(fig)


def test_a_curve_equal_to_another_is_drawn_dotted_over_it_and_named(runs):
    # scenario B: the y and z errors are the same solution of the same linear error law
    fig, ax = draw("4.17", runs["B"])
    try:
        labels = [line.get_label() for line in ax.get_lines()]
        assert "z - zd = y - yd (dotted over it)" in labels, labels
    finally:
        plt.close(fig)


def test_point_stabilization_figures_show_the_whole_run_the_target_and_the_arrival(runs):
    run = runs["C"]
    arrival = figures.arrival_time(run)
    assert 1500 < arrival < 1750, arrival
    fig, ax = draw("4.30", run)  # the roll, as integrated: from q(0) to 2 pi, the attitude 0
    try:
        assert ax.get_xscale() == "symlog" and ax.get_xlim()[1] == pytest.approx(run.time[-1])
        roll, target, marker = ax.get_lines()[:3]
        assert roll.get_ydata()[0] == pytest.approx(run.original_states[0, 3])
        assert target.get_ydata()[0] == pytest.approx(2 * np.pi)
        assert marker.get_xdata()[0] == pytest.approx(arrival)
    finally:
        plt.close(fig)
    fig = figures.make_arrival_figure({"seed's levels": run})
    plt.close(fig)


def test_coinciding_columns_and_settling_time():
    t = np.linspace(0, 1, 11)
    assert plotting.coinciding_columns(np.c_[t, 2 * t, t + 1e-9]) == [None, None, 0]
    assert plotting.coinciding_columns(np.c_[t, t], groups=["a", "b"]) == [None, None]
    assert diagnostics.settling_time(t, np.r_[np.ones(5), np.zeros(6)], 0.5) == pytest.approx(0.5)
    middle, peak = diagnostics.period_envelope(np.linspace(0, 10, 101), np.ones(101), period=2.0)
    assert len(middle) == 5 and np.all(peak == 1)
