"""Simulation: agreement with closed forms, singularity events, and the eps^2 law of brackets."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic import SingularConfigurationError
from nonholonomic.analysis.controllability import accessibility
from nonholonomic.core.numeric import compile_matrix
from nonholonomic.sim.simulation import bracket_motion, flow, simulate


def test_unicycle_circle_matches_closed_form(unicycle):
    v, w = 1.5, 0.5
    result = simulate(unicycle, [0.0, 0.0, 0.0], 6.0, [v, w], rtol=1e-10, atol=1e-12)
    t = result.time
    exact = np.c_[v / w * np.sin(w * t), v / w * (1 - np.cos(w * t)), w * t]
    np.testing.assert_allclose(result.states, exact, atol=1e-8)
    assert result.completed and result.inputs.shape == (len(t), 2)
    response = result.to_response()
    assert response.outputs.shape == (3, len(t))


def test_feedback_law_receives_the_state(unicycle):
    result = simulate(unicycle, [1.0, 0.0, 0.0], 3.0, lambda t, q: np.array([-q[0], 0.0]))
    np.testing.assert_allclose(result.states[-1, 0], np.exp(-3.0), rtol=1e-6)


def test_pitch_up_stops_at_gimbal_lock_with_a_message(auv):
    rate = 0.8
    result = simulate(auv, np.zeros(6), 10.0, [1.0, 0.0, rate, 0.0])
    assert result.status == "singular"
    # theta = rate * t, and the event fires at cos(theta) = 1e-3
    assert result.time[-1] == pytest.approx(np.arccos(1e-3) / rate, rel=1e-6)
    assert "cos(theta) = 0" in result.message and f"{result.time[-1]:.5g}" in result.message
    assert np.all(np.isfinite(result.states))


def test_car_steering_into_singularity_stops(car):
    result = simulate(car, [0, 0, 0, 0], 5.0, [1.0, 1.0])
    assert result.status == "singular"
    assert abs(np.cos(result.states[-1, 3])) == pytest.approx(1e-3, rel=1e-6)


def test_scipy_stop_before_the_first_output_time_is_reported(car):
    """Steering into phi = pi/2 stops at t = 0.0698 s, before the first output time requested (4 s)."""
    result = simulate(car, [0, 0, 0, 1.5], 5.0, lambda t, q: np.array([1.0, 1.0]), timepts=[4.0, 5.0])
    assert result.status == "singular"
    assert result.time.shape == (1,) and 0.0 < result.time[0] < 0.1
    assert np.cos(result.states[-1, 3]) == pytest.approx(1e-3, rel=1e-2)


def test_a_finite_time_escape_is_reported_as_diverged(unicycle):
    """v = 1 / (1 - t) escapes at t = 1: scipy gives up just before it; reported, not raised (issue 11)."""

    def law(t, q):
        return np.array([1.0 / (1.0 - t) if t < 1.0 else 1e300, 0.0])

    result = simulate(unicycle, [0, 0, 0], 5.0, law)
    assert result.status == "diverged" and "gave up" in result.message, result.message
    assert 0.9 < result.time[-1] < 1.0 and np.all(np.isfinite(result.states))


def test_bad_arguments(unicycle, auv):
    with pytest.raises(ValueError, match="positive"):
        simulate(unicycle, [0, 0, 0], 0.0, [1, 0])
    with pytest.raises(ValueError, match="shape"):
        simulate(unicycle, [0, 0, 0], 1.0, [1, 0, 0])
    with pytest.raises(SingularConfigurationError):
        simulate(auv, [0, 0, 0, 0, np.pi / 2, 0], 1.0, [1, 0, 0, 0])
    with pytest.raises(ValueError, match="timepts"):
        simulate(unicycle, [0, 0, 0], 1.0, [1, 0], timepts=[0.0, 2.0])


@pytest.mark.parametrize(
    ("name", "i", "j"), [("unicycle", 0, 1), ("car", 0, 1), ("auv", 0, 2), ("auv", 2, 3)]
)
def test_bracket_motion_follows_eps_squared_law(models, name, i, j):
    system = models[name]
    q0 = system.sample_states(np.random.default_rng(7), 1, margin=0.3)[0]
    field = nh.lie.bracket(system.fields[i], system.fields[j], system.states)
    predicted = compile_matrix(field, system.arguments)(system.numerics.arguments(q0))[:, 0]
    eps = np.array([0.02, 0.04, 0.08])
    errors = [np.linalg.norm(bracket_motion(system, i, j, e, q0) - e**2 * predicted) for e in eps]
    slope = np.polyfit(np.log(eps), np.log(errors), 1)[0]
    assert 2.6 < slope < 3.4  # the error is O(eps^3): the leading term is eps^2 [g_i, g_j]
    assert errors[0] < 0.05 * eps[0] ** 2 * np.linalg.norm(predicted)


@given(st.floats(-2, 2), st.floats(-2, 2), st.floats(-3, 3), st.floats(0.05, 1.0))
def test_flow_backwards_undoes_flow(x, y, th, duration):
    uni = nh.models.unicycle()
    q0 = np.array([x, y, th])
    forward = flow(uni, q0, [1.0, 0.7], duration)
    np.testing.assert_allclose(flow(uni, forward, [1.0, 0.7], -duration), q0, atol=1e-9)


def test_accessibility_is_used_by_rank(car):
    assert accessibility(car).rank == 4
