"""AUV kinematics (seed §3.1): rotation, J1 and J2, the model (3.6)-(3.12), constraints, gimbal lock."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

import nonholonomic as nh
from nonholonomic.core.numeric import compile_matrix
from nonholonomic.core.symbolic import is_zero, trig_reduce
from nonholonomic.core.system import DEFAULT_SINGULAR_TOLERANCE
from nonholonomic.models.auv import vee

VEHICLE = nh.models.auv()
X, Y, Z, PHI, THETA, PSI = VEHICLE.states
ANGLES = (PHI, THETA, PSI)
R = nh.models.rotation_matrix()
J2 = nh.models.euler_rate_matrix()
R_NUM = compile_matrix(R, ANGLES)
# dR/d(phi), dR/d(theta), dR/d(psi), stacked: shape (3, 3, 3) after compiling
DR_NUM = [compile_matrix(R.diff(a), ANGLES) for a in ANGLES]

angle = st.floats(-np.pi, np.pi, allow_nan=False)
pitch = st.floats(-1.4, 1.4, allow_nan=False)  # |cos(theta)| >= 0.17: far from gimbal lock
position = st.floats(-3.0, 3.0, allow_nan=False)
states = st.tuples(position, position, position, angle, pitch, angle).map(np.array)
rate = st.floats(-2.0, 2.0, allow_nan=False)
inputs = st.tuples(rate, rate, rate, rate).map(np.array)


def skew_num(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def zero_matrix(M) -> bool:
    return all(is_zero(e) for e in sp.Matrix(M))


# ----------------------------------------------------------------------------- rotation (3.1)-(3.2)
def test_rotation_is_orthogonal_with_unit_determinant_symbolically():
    assert (R * R.T - sp.eye(3)).applyfunc(trig_reduce) == sp.zeros(3, 3)
    assert trig_reduce(R.det()) == 1


@given(angle, angle, angle)
def test_rotation_is_zyx_euler_rotation(phi, theta, psi):
    # independent construction: scipy's intrinsic z-y'-x'' sequence (yaw, pitch, roll)
    expected = Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix()
    M = R_NUM([phi, theta, psi])
    np.testing.assert_allclose(M, expected, atol=1e-12)
    np.testing.assert_allclose(M @ M.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(M) == pytest.approx(1.0, abs=1e-12)


def test_rotation_columns_are_body_axes():
    # R maps body axes to inertial ones: R e_x = n, and for zero roll/pitch, yaw rotates about Z
    M = R_NUM([0.0, 0.0, np.pi / 2])
    np.testing.assert_allclose(M @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(M @ [0.0, 0.0, 1.0], [0.0, 0.0, 1.0], atol=1e-15)


# ----------------------------------------------------------------------------- J1, J2 (3.3)-(3.5)
def test_J1_is_the_first_column_of_R():
    assert VEHICLE.fields[0][:3, 0] == R[:, 0]
    assert VEHICLE.fields[0][3:, 0] == sp.zeros(3, 1)


def test_J2_inverts_the_map_from_euler_rates_to_body_rates():
    W = sp.Matrix.hstack(*(vee(R.T * R.diff(a)) for a in ANGLES))
    assert (W * J2 - sp.eye(3)).applyfunc(trig_reduce) == sp.zeros(3, 3)
    assert trig_reduce(J2.det()) == 1 / sp.cos(THETA)


def test_J2_matches_seed_3_5():
    seed = sp.Matrix(
        [
            [1, sp.sin(PHI) * sp.tan(THETA), sp.cos(PHI) * sp.tan(THETA)],
            [0, sp.cos(PHI), -sp.sin(PHI)],
            [0, sp.sin(PHI) * sp.sec(THETA), sp.cos(PHI) * sp.sec(THETA)],
        ]
    )
    assert zero_matrix(J2 - seed)


@given(states, inputs)
def test_chain_rule_rate_of_R_along_the_model_is_R_S_omega(q, v):
    eta_dot = VEHICLE.rhs(q, v)[3:]
    R_dot = sum(d(q[3:]) * e for d, e in zip(DR_NUM, eta_dot))
    expected = R_NUM(q[3:]) @ skew_num(v[1:])
    np.testing.assert_allclose(R_dot, expected, atol=1e-9 * (1 + np.abs(expected).max()))


def test_rate_of_R_by_finite_differences_along_a_flow():
    # independent of any symbolic derivative: central differences of R along the simulated flow
    q0 = np.array([0.1, -0.2, 0.3, 0.4, -0.5, 0.6])
    v = np.array([1.3, -0.7, 0.4, 0.9])
    h = 1e-4
    ahead = nh.simulation.flow(VEHICLE, q0, v, h)
    behind = nh.simulation.flow(VEHICLE, q0, v, -h)
    R_dot = (R_NUM(ahead[3:]) - R_NUM(behind[3:])) / (2 * h)
    np.testing.assert_allclose(R_dot, R_NUM(q0[3:]) @ skew_num(v[1:]), atol=1e-7)
    p_dot = (ahead[:3] - behind[:3]) / (2 * h)
    np.testing.assert_allclose(p_dot, R_NUM(q0[3:]) @ [v[0], 0.0, 0.0], atol=1e-7)


# ----------------------------------------------------------------------------- the model (3.6)-(3.12)
def test_model_matches_seed_3_7_and_3_12():
    s, c, t, sec = sp.sin, sp.cos, sp.tan, sp.sec
    seed_G = sp.Matrix(
        [
            [c(THETA) * c(PSI), 0, 0, 0],
            [c(THETA) * s(PSI), 0, 0, 0],
            [-s(THETA), 0, 0, 0],
            [0, 1, s(PHI) * t(THETA), c(PHI) * t(THETA)],
            [0, 0, c(PHI), -s(PHI)],
            [0, 0, s(PHI) * sec(THETA), c(PHI) * sec(THETA)],
        ]
    )
    assert zero_matrix(VEHICLE.G - seed_G)
    assert VEHICLE.inputs == ("v", "wx", "wy", "wz")
    assert VEHICLE.state_names == ("x", "y", "z", "phi", "theta", "psi")


@given(states, inputs)
def test_speed_equals_surge_input(q, v):
    p_dot = VEHICLE.rhs(q, v)[:3]
    assert np.linalg.norm(p_dot) == pytest.approx(abs(v[0]), abs=1e-12)


def test_constraint_rows_are_s_and_a():
    assert VEHICLE.constraints[:, :3] == sp.Matrix.vstack(R[:, 1].T, R[:, 2].T)
    assert VEHICLE.constraints[:, 3:] == sp.zeros(2, 3)


def test_constraints_annihilate_the_fields_symbolically():
    assert zero_matrix(VEHICLE.constraints * VEHICLE.G)


CONSTRAINTS_NUM = compile_matrix(VEHICLE.constraints, VEHICLE.states)


@given(states, inputs)
def test_velocity_has_no_sway_or_heave(q, v):
    q_dot = VEHICLE.rhs(q, v)
    M = R_NUM(q[3:])
    s, a = M[:, 1], M[:, 2]
    assert abs(s @ q_dot[:3]) < 1e-12 * (1 + abs(v[0]))
    assert abs(a @ q_dot[:3]) < 1e-12 * (1 + abs(v[0]))
    np.testing.assert_allclose(CONSTRAINTS_NUM(q) @ q_dot, 0.0, atol=1e-12 * (1 + abs(v[0])))


@given(states)
def test_fields_span_the_whole_null_space_of_the_constraints(q):
    C = CONSTRAINTS_NUM(q)
    G = VEHICLE.G_numeric(q)
    assert np.linalg.matrix_rank(C) == 2
    assert np.linalg.matrix_rank(G) == 4 == VEHICLE.n - 2


# ----------------------------------------------------------------------------- trajectories
def screw_motion(q0, v, t):
    """Pose after time t under constant body velocities: g0 expm(t xi^) on SE(3)."""
    xi = np.zeros((4, 4))
    xi[:3, :3] = skew_num(v[1:])
    xi[:3, 3] = [v[0], 0.0, 0.0]
    g0 = np.eye(4)
    g0[:3, :3] = R_NUM(q0[3:])
    g0[:3, 3] = q0[:3]
    return g0 @ expm(t * xi)


@settings(max_examples=15)
@given(states, inputs)
def test_constant_inputs_give_the_screw_motion_of_se3(q0, v):
    t_final = 1.0
    result = nh.simulation.simulate(VEHICLE, q0, t_final, v, timepts=[0.0, t_final])
    assume(result.completed)  # runs that reach gimbal lock are tested below
    g = screw_motion(q0, v, t_final)
    q = result.states[-1]
    np.testing.assert_allclose(q[:3], g[:3, 3], atol=1e-6)
    np.testing.assert_allclose(R_NUM(q[3:]), g[:3, :3], atol=1e-6)


def test_level_turn_is_a_horizontal_circle():
    v, wz = 1.5, 0.5
    t = np.linspace(0.0, 10.0, 201)
    result = nh.simulation.simulate(VEHICLE, np.zeros(6), 10.0, [v, 0.0, 0.0, wz], timepts=t)
    assert result.completed
    radius = v / wz
    np.testing.assert_allclose(result.states[:, 0], radius * np.sin(wz * t), atol=1e-6)
    np.testing.assert_allclose(result.states[:, 1], radius * (1 - np.cos(wz * t)), atol=1e-6)
    np.testing.assert_allclose(result.states[:, 2], 0.0, atol=1e-12)
    np.testing.assert_allclose(result.states[:, 5], wz * t, atol=1e-8)


def test_positive_pitch_points_the_nose_towards_negative_z():
    # zyx convention: p' = R (v, 0, 0)^T has z' = -sin(theta) v
    q = np.array([0.0, 0.0, 0.0, 0.0, 0.3, 0.0])
    assert VEHICLE.rhs(q, [1.0, 0.0, 0.0, 0.0])[2] == pytest.approx(-np.sin(0.3))


# ----------------------------------------------------------------------------- gimbal lock
def test_singular_set_and_default_tolerance():
    assert [str(s.expression) for s in VEHICLE.singularities] == ["cos(theta)"]
    assert VEHICLE.singular_tolerance == DEFAULT_SINGULAR_TOLERANCE == 1e-6


@pytest.mark.parametrize("theta", [np.pi / 2, -np.pi / 2, np.pi / 2 + 5e-7, -np.pi / 2 - 9e-7, 3 * np.pi / 2])
@pytest.mark.parametrize("method", ["check_configuration", "G_numeric", "rhs", "linearize"])
def test_single_singular_state_is_refused(theta, method):
    q = np.array([0.0, 0.0, 0.0, 0.2, theta, -0.1])
    call = {
        "check_configuration": lambda: VEHICLE.check_configuration(q),
        "G_numeric": lambda: VEHICLE.G_numeric(q),
        "rhs": lambda: VEHICLE.rhs(q, [1.0, 0.0, 0.3, 0.0]),
        "linearize": lambda: VEHICLE.linearize(q, [1.0, 0.0, 0.3, 0.0]),
    }[method]
    with pytest.raises(nh.SingularConfigurationError, match=r"cos\(theta\) = 0") as info:
        call()
    assert info.value.states == ("theta",)
    assert info.value.reason == "cos(theta) = 0"
    assert info.value.row is None


def test_just_outside_the_tolerance_is_evaluated_and_large():
    theta = np.pi / 2 - 2e-6  # |cos(theta)| = 2e-6 > 1e-6
    G = VEHICLE.G_numeric([0.0, 0.0, 0.0, 0.0, theta, 0.0])
    assert np.all(np.isfinite(G))
    assert abs(G[5, 3]) == pytest.approx(1 / np.cos(theta))  # sec(theta) ~ 5e5
    assert abs(G[5, 3]) > 4e5


@settings(max_examples=25)
@given(st.integers(1, 12), st.data())
def test_batch_reports_the_first_singular_row(count, data):
    rng = np.random.default_rng(count)
    batch = VEHICLE.sample_states(rng, count)
    bad = sorted(set(data.draw(st.lists(st.integers(0, count - 1), min_size=1, max_size=3))))
    for k in bad:
        batch[k, 4] = data.draw(st.sampled_from([np.pi / 2, -np.pi / 2]))
    for call in (VEHICLE.check_configuration, VEHICLE.G_numeric, lambda q: VEHICLE.rhs(q, np.ones(4))):
        with pytest.raises(nh.SingularConfigurationError) as info:
            call(batch)
        assert info.value.row == bad[0]
        assert f"row {bad[0]}" in str(info.value)


def test_batch_row_is_the_flat_index_of_a_nested_batch():
    batch = VEHICLE.sample_states(np.random.default_rng(1), 6).reshape(2, 3, 6)
    batch[1, 1, 4] = -np.pi / 2
    with pytest.raises(nh.SingularConfigurationError) as info:
        VEHICLE.G_numeric(batch)
    assert info.value.row == 4


def test_regular_batch_is_evaluated_like_single_states():
    batch = VEHICLE.sample_states(np.random.default_rng(2), 8)
    v = np.array([1.0, 0.2, -0.3, 0.4])
    np.testing.assert_allclose(VEHICLE.rhs(batch, v), [VEHICLE.rhs(q, v) for q in batch], atol=1e-14)


@pytest.mark.parametrize(
    ("q0", "v", "limit"),
    [
        ([0, 0, 0, 0, 0, 0], [1.0, 0.0, 1.0, 0.0], np.pi / 2),  # pitch up
        ([0, 0, 0, 0, 0, 0], [1.0, 0.0, -0.5, 0.0], -np.pi / 2),  # pitch down
        ([0, 0, 0, np.pi / 2, 0, 0], [1.0, 0.0, 0.0, -1.0], np.pi / 2),  # rolled 90 deg, yaw rate pitches
    ],
)
def test_simulation_that_reaches_gimbal_lock_stops_with_an_event(q0, v, limit):
    rate = abs(v[2]) + abs(v[3])
    result = nh.simulation.simulate(VEHICLE, q0, 10.0, v)
    assert result.status == "singular"
    assert not result.completed
    assert "cos(theta) = 0" in result.message
    t_stop = (np.pi / 2 - np.arcsin(1e-3)) / rate  # theta = rate t until |cos(theta)| = 1e-3
    assert result.time[-1] == pytest.approx(t_stop, rel=1e-6)
    assert f"{t_stop:.5g}" in result.message
    assert np.all(np.isfinite(result.states))
    assert abs(np.cos(result.states[-1, 4])) == pytest.approx(1e-3, rel=1e-6)
    assert np.sign(result.states[-1, 4]) == np.sign(limit)


def test_simulation_away_from_gimbal_lock_completes():
    result = nh.simulation.simulate(VEHICLE, np.zeros(6), 5.0, [1.0, 0.5, 0.2, 0.3])
    assert result.status == "completed"
    assert np.abs(np.cos(result.states[:, 4])).min() > 1e-3
