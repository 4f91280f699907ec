"""Closed loops: convergence, agreement between plants, exact linear output dynamics, events, batches."""

from __future__ import annotations

import re

import numpy as np
import pytest
import sympy as sp
from scipy.linalg import expm

import nonholonomic as nh
from nonholonomic import SingularConfigurationError
from nonholonomic.book.scenarios import scenario_a, scenario_b, scenario_c
from nonholonomic.control.controllers import ApproximateLinearization, DynamicExtension, PowerFormStabilizer
from nonholonomic.control.trajectories import sinusoid
from nonholonomic.sim.closed_loop import simulate_batch, simulate_closed_loop, wrap_angles


@pytest.fixture(scope="module")
def runs_a():
    s = scenario_a(t_final=12.0)
    return {plant: s.run(plant) for plant in ("chained", "original", "power")}


def test_scenario_a_converges_exponentially_at_the_pole_rate(runs_a):
    run = runs_a["chained"]
    assert run.completed
    e = np.linalg.norm(run.chained_error, axis=1)
    tail = (run.time > 6) & (e > 1e-9)
    slope = np.polyfit(run.time[tail], np.log(e[tail]), 1)[0]
    assert -2.6 < slope < -1.6  # poles at -2 (repeated poles add polynomial factors)
    assert e[-1] < 1e-6 * e[0]


def test_chained_original_and_power_plants_agree(runs_a):
    x = runs_a["chained"].chained_states
    for plant in ("original", "power"):
        assert np.abs(runs_a[plant].chained_states - x).max() < 1e-5
    q = runs_a["original"].original_states
    np.testing.assert_allclose(
        nh.forms.auv_chained().to_chained(q), runs_a["original"].chained_states, atol=1e-9
    )


def test_original_inputs_reproduce_the_chained_inputs(runs_a):
    run = runs_a["original"]
    u = nh.forms.auv_chained().inputs_to_chained(run.original_states, run.original_inputs)
    np.testing.assert_allclose(u, run.chained_inputs, atol=1e-9)


def test_dynamic_extension_output_error_is_exactly_linear():
    run = scenario_b(t_final=8.0).run("chained", rtol=1e-10, atol=1e-12)
    assert run.completed
    ctrl = run.controller
    e0 = run.output_error[0]
    zeta0 = run.states[0, 6:]
    # e' at t = 0 from z' = (zeta1, x2 zeta1, x4 zeta1, zeta2) minus z_d'
    x0 = run.chained_states[0]
    zdot0 = np.array([zeta0[0], x0[1] * zeta0[0], x0[3] * zeta0[0], zeta0[1]])
    ref = sinusoid()
    zd_dot0 = ref.signals(0.0)[14:18]
    de0 = zdot0 - zd_dot0
    for i in range(4):
        A = np.array([[0.0, 1.0], [-ctrl.kp[i], -ctrl.kv[i]]])
        predicted = np.array([(expm(A * t) @ [e0[i], de0[i]])[0] for t in run.time])
        np.testing.assert_allclose(run.output_error[:, i], predicted, atol=1e-6)


def test_compensator_singularity_stops_with_an_event():
    run = scenario_b(t_final=10.0, initial_compensator=(-0.5, 0.0)).run("chained")  # must cross 0
    assert run.status == "singular" and "zeta1" in run.message
    with pytest.raises(SingularConfigurationError, match="zeta1"):
        scenario_b(initial_compensator=(0.0, 0.0)).run("chained")


def test_original_plant_stops_at_gimbal_lock():
    """A reference diving ever more steeply (z = 400 t^2) pitches the vehicle towards theta = -pi/2."""
    t = nh.trajectories.TIME
    ref = nh.trajectories.FlatReference(t, 0 * t, 400 * t**2, 0 * t, name="dive")
    q0 = ref.original_states([0.0])[0]
    run = simulate_closed_loop(ApproximateLinearization(), "original", q0, 5.0, reference=ref)
    assert run.status == "singular"
    assert "cos(theta)" in run.message
    # cos(theta) = 1/sqrt(1 + (800 t)^2) reaches 1e-3 at t = sqrt(1e6 - 1)/800
    assert run.time[-1] == pytest.approx(np.sqrt(1e6 - 1) / 800, rel=1e-3)
    assert np.all(np.isfinite(run.states))


def test_scipy_path_stopping_before_the_first_output_time_reports_the_stop():
    """The dive meets gimbal lock at t = 1.25 s, before the first requested output time (2 s)."""
    t = nh.trajectories.TIME
    ref = nh.trajectories.FlatReference(t, 0 * t, 400 * t**2, 0 * t, name="dive")
    q0 = ref.original_states([0.0])[0]
    run = simulate_closed_loop(
        ApproximateLinearization(), "original", q0, 5.0, reference=ref, timepts=[2.0, 5.0], solver="scipy"
    )
    assert run.status == "singular" and "cos(theta)" in run.message
    assert run.time.shape == (1,) and run.time[0] == pytest.approx(np.sqrt(1e6 - 1) / 800, rel=1e-3)
    assert np.all(np.isfinite(run.states))


@pytest.mark.parametrize(
    ("q0", "quantity"), [((0, 0, 0, 0, 0, 2.5), "cos(psi)"), ((0, 0, 0, 0.3, -2.0, 0.1), "cos(theta)")]
)
def test_original_plant_refuses_a_start_outside_the_chained_domain(q0, quantity):
    """Outside cos(psi) > 0, cos(theta) > 0 the law would run on a mirrored branch of Phi: refused by name."""
    ctrl, ref, got = ApproximateLinearization(), sinusoid(), re.escape(quantity) + " = -"
    with pytest.raises(nh.errors.ArgumentError, match=rf"initial_state must be inside .*{got}"):
        simulate_closed_loop(ctrl, "original", q0, 1.0, reference=ref)
    with pytest.raises(nh.errors.ArgumentError, match=rf"initial_states .*{got}.* in row 1"):
        simulate_batch(ctrl, "original", np.array([[0, 0, 0, 0, 0, 0.2], q0]), 1.0, reference=ref)
    # the same state is legitimate on the chained plant (any finite x is)
    run = simulate_closed_loop(ctrl, "chained", q0, 1.0, reference=ref)
    assert run.status == "completed"


def test_point_stabilizer_seed_law_escapes_and_corrected_saturated_converges():
    seed = scenario_c(variant="seed", saturation=None, t_final=20.0).run("power")
    assert seed.status == "diverged"
    small = np.array([-5, -2, -7, -5, 1, 1]) * 0.05
    for variant, grows in (("seed", True), ("corrected", False)):
        run = simulate_closed_loop(PowerFormStabilizer(variant=variant), "power", small, 150.0)
        z = np.linalg.norm(run.states[:, 4:], axis=1)
        late = z[run.time > 50]
        assert (late[-1] > late[0]) == grows
    book = scenario_c(t_final=60.0).run("power")
    assert book.completed
    y = np.linalg.norm(book.states[:, :4], axis=1)
    assert y[-1] < 0.5 * y[0]


def test_point_stabilizer_on_original_plant_agrees_with_power_plant():
    s = scenario_c(t_final=30.0)
    a = s.run("power")
    b = s.run("original")
    assert b.completed
    assert np.abs(a.chained_states - b.chained_states).max() < 1e-5


def test_batch_equals_single_runs():
    ref = sinusoid()
    rng = np.random.default_rng(5)
    X0 = np.array([1, np.pi, 2, 0, 3, 0]) + 0.2 * rng.normal(size=(4, 6))
    batch = simulate_batch(
        ApproximateLinearization(), "chained", X0, 6.0, reference=ref, rtol=1e-10, atol=1e-12
    )
    for k in range(4):
        single = simulate_closed_loop(
            ApproximateLinearization(), "chained", X0[k], 6.0, reference=ref, rtol=1e-10, atol=1e-12
        )
        np.testing.assert_allclose(batch.states[k], single.states, atol=1e-7)
    assert list(batch.status) == ["completed"] * 4


def test_batch_freezes_singular_rows():
    X0 = np.array([[1, np.pi, 2, 0, 3, 0], [1, np.pi, 2, 0, 3, 0]], dtype=float)
    batch = simulate_batch(
        DynamicExtension(), "chained", X0, 8.0, reference=sinusoid(), initial_compensator=(-0.5, 0.0)
    )
    assert list(batch.status) == ["singular", "singular"]
    assert all("zeta1" in reason for reason in batch.stop_reason)
    assert np.all(np.isfinite(batch.states))


@pytest.mark.parametrize("solver", ["scipy", "auto"])
def test_batch_reports_a_diverging_row_and_completes_the_others(solver):
    """A row beyond the divergence bound stops as diverged (the scipy batch raised a RuntimeError before)."""
    X0 = np.array([[1, np.pi, 2, 0, 3, 0], [1e200, 0, 0, 0, 0, 0]], dtype=float)
    batch = simulate_batch(
        ApproximateLinearization(), "chained", X0, 2.0, reference=sinusoid(), solver=solver
    )
    assert [str(s) for s in batch.status] == ["completed", "diverged"], batch.message
    assert "diverged" in batch.message[1] and batch.stop_time[1] == pytest.approx(0.0, abs=1e-9)
    alone = simulate_closed_loop(
        ApproximateLinearization(), "chained", X0[0], 2.0, reference=sinusoid(), solver=solver
    )
    assert np.allclose(
        batch.states[0, -1], alone.states[-1], rtol=1e-6, atol=1e-8
    )  # the other row is unaffected


def test_results_convert_and_report(runs_a):
    run = runs_a["original"]
    response = run.to_response()
    assert response.states.shape == (6, len(run.time))
    norms = run.norm_at("chained_error", [0, 1, 12])
    assert norms[0] == pytest.approx(3.0) and norms[-1] < 1e-5
    with pytest.raises(ValueError, match="past the end"):
        run.norm_at("chained_error", [100])
    assert np.all(np.abs(run.original_error[:, 3:]) <= np.pi)


def test_bad_arguments():
    ctrl = ApproximateLinearization()
    with pytest.raises(ValueError, match="reference"):
        simulate_closed_loop(ctrl, "chained", np.zeros(6), 1.0)
    with pytest.raises(ValueError, match="plant"):
        simulate_closed_loop(ctrl, "boat", np.zeros(6), 1.0, reference=sinusoid())
    with pytest.raises(ValueError, match=r"initial_state must be .* 6 entries"):
        simulate_closed_loop(ctrl, "chained", np.zeros(5), 1.0, reference=sinusoid())
    with pytest.raises(ValueError, match="positive"):
        simulate_closed_loop(ctrl, "chained", np.zeros(6), -1.0, reference=sinusoid())
    t = nh.trajectories.TIME
    stopping = nh.trajectories.FlatReference(sp.sin(t), t, sp.Integer(0), sp.Integer(0))
    with pytest.raises(nh.errors.InadmissibleReferenceError, match=r"1\.5708"):
        simulate_closed_loop(ctrl, "chained", np.zeros(6), 5.0, reference=stopping)


def test_wrap_angles():
    a = np.linspace(-10, 10, 101)
    w = wrap_angles(a)
    assert np.all((w > -np.pi) & (w <= np.pi))
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
