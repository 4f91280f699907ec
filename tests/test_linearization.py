"""Linearization along a reference (seed §3.2.2, eq. (3.17)-(3.18)): A(t), B(t), rank tests, Gramian."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import nonholonomic as nh
from nonholonomic import linearization as lin
from nonholonomic.core.lie import bracket
from nonholonomic.core.numeric import compile_matrix
from nonholonomic.core.symbolic import is_zero

VEHICLE = nh.models.auv()
Q_D, V_D = lin.reference_symbols(VEHICLE)
X_D, Y_D, Z_D, PHI_D, THETA_D, PSI_D = Q_D
V1, V2, V3, V4 = V_D
A_SYM, B_SYM = lin.symbolic_matrices(VEHICLE)
FROZEN = lin.frozen_kalman_condition(VEHICLE)

angle = st.floats(-np.pi, np.pi, allow_nan=False)
pitch = st.floats(-1.4, 1.4, allow_nan=False)
position = st.floats(-3.0, 3.0, allow_nan=False)
states = st.tuples(position, position, position, angle, pitch, angle).map(np.array)
rate = st.floats(-2.0, 2.0, allow_nan=False)
inputs = st.tuples(rate, rate, rate, rate).map(np.array)
speed = st.floats(0.05, 2.0, allow_nan=False) | st.floats(-2.0, -0.05, allow_nan=False)


def zero_matrix(M) -> bool:
    return all(is_zero(e) for e in sp.Matrix(M))


def constant(value):
    value = np.asarray(value, dtype=float)
    return lambda t: value


# ----------------------------------------------------------------------------- symbolic A, B (3.18)
def test_reference_symbols_follow_the_seed_names():
    assert [str(s) for s in Q_D] == ["x_d", "y_d", "z_d", "phi_d", "theta_d", "psi_d"]
    assert [str(s) for s in V_D] == ["v_d1", "v_d2", "v_d3", "v_d4"]


def test_A_is_the_sum_of_field_jacobians_and_B_is_G():
    g = [lin.to_reference(VEHICLE, f) for f in VEHICLE.fields]
    expected = sum((gi.jacobian(Q_D) * vi for gi, vi in zip(g, V_D)), sp.zeros(6, 6))
    assert zero_matrix(A_SYM - expected)
    assert zero_matrix(B_SYM - lin.to_reference(VEHICLE, VEHICLE.G))


def test_block_structure_and_the_seed_block_A1():
    s, c = sp.sin, sp.cos
    assert A_SYM[:, :3] == sp.zeros(6, 3)  # translations do not enter: O_{3x3} blocks
    seed_A1 = sp.Matrix(
        [
            [0, -c(PSI_D) * s(THETA_D) * V1, -s(PSI_D) * c(THETA_D) * V1],
            [0, -s(PSI_D) * s(THETA_D) * V1, c(PSI_D) * c(THETA_D) * V1],
            [0, -c(THETA_D) * V1, 0],
        ]
    )
    assert zero_matrix(A_SYM[:3, 3:] - seed_A1)


def test_block_A2_is_nonzero_and_depends_on_pitch_and_yaw_rates_only():
    A2 = A_SYM[3:, 3:]
    assert not zero_matrix(A2)  # the seed omits it
    assert A2.free_symbols & set(V_D) == {V3, V4}
    assert zero_matrix(A2 - (A2.diff(V3) * V3 + A2.diff(V4) * V4))  # linear in v_d3, v_d4
    assert A2[:, 2] == sp.zeros(3, 1)  # nothing depends on the yaw angle


FD_STEP = 1e-6


@given(states, inputs)
def test_A_is_the_jacobian_of_the_right_hand_side(q, v):
    A, B = VEHICLE.linearize(q, v)
    columns = [
        (VEHICLE.rhs(q + FD_STEP * e, v) - VEHICLE.rhs(q - FD_STEP * e, v)) / (2 * FD_STEP) for e in np.eye(6)
    ]
    np.testing.assert_allclose(A, np.stack(columns, axis=-1), atol=1e-6 * (1 + np.abs(A).max()))
    np.testing.assert_allclose(B, VEHICLE.G_numeric(q), atol=0)


A_COMPILED = compile_matrix(A_SYM, (*Q_D, *V_D))


@settings(max_examples=20)
@given(states, inputs, st.floats(0.0, 5.0, allow_nan=False))
def test_along_reference_evaluates_the_symbolic_matrices(q, v, t):
    A, B = lin.along_reference(VEHICLE, constant(q), constant(v))
    np.testing.assert_allclose(A(t), A_COMPILED(np.concatenate([q, v])), atol=1e-12)
    np.testing.assert_allclose(B(t), VEHICLE.G_numeric(q), atol=0)


def test_linearization_predicts_first_order_perturbations():
    # reference: a smooth manoeuvre; perturb the initial state and the inputs by eps
    def v_ref(t):
        return np.array([1.0 + 0.3 * np.sin(t), 0.2 * np.cos(t), 0.3 * np.sin(0.7 * t), 0.4])

    q0 = np.array([0.0, 0.0, 1.0, 0.1, -0.2, 0.3])
    dq0 = np.array([0.3, -0.2, 0.1, 0.2, -0.1, 0.3])
    dv = np.array([0.5, -0.3, 0.2, 0.1])
    T = 3.0
    times = np.linspace(0.0, T, 31)
    reference = nh.simulation.simulate(VEHICLE, q0, T, lambda t, q: v_ref(t), timepts=times)
    q_ref, _ = lin.reference_from_simulation(reference, inputs=v_ref)
    A, B = lin.along_reference(VEHICLE, q_ref, v_ref)
    linear = solve_ivp(lambda t, e: A(t) @ e + B(t) @ dv, (0.0, T), dq0, t_eval=times, rtol=1e-10, atol=1e-12)
    errors = []
    for eps in (1e-2, 5e-3):

        def law(t, q, eps=eps):
            return v_ref(t) + eps * dv

        run = nh.simulation.simulate(VEHICLE, q0 + eps * dq0, T, law, timepts=times)
        errors.append(np.abs((run.states - reference.states) / eps - linear.y.T).max())
    assert errors[1] < 0.02
    assert errors[1] == pytest.approx(errors[0] / 2, rel=0.1)  # the remainder is O(eps)


# ----------------------------------------------------------------------------- symbolic Kalman matrix
def test_symbolic_kalman_matrix_matches_ctrb_at_a_point():
    import control

    blocks = lin.default_blocks(VEHICLE)  # n - m + 1 = 3 blocks already carry the full rank
    assert blocks == 3
    K = lin.kalman_matrix(A_SYM, B_SYM, blocks)
    assert K.shape == (6, 12)
    point = np.array([0.3, -0.1, 0.5, 0.4, -0.6, 1.1, 0.8, -0.4, 0.3, 0.7])
    numeric = compile_matrix(K, (*Q_D, *V_D))(point)
    A, B = VEHICLE.linearize(point[:6], point[6:])
    np.testing.assert_allclose(numeric, control.ctrb(A, B)[:, :12], atol=1e-10)


def test_kalman_matrix_rejects_bad_shapes():
    with pytest.raises(ValueError, match="square"):
        lin.kalman_matrix(sp.ones(2, 3), sp.ones(2, 1))
    with pytest.raises(ValueError, match="at least one block"):
        lin.kalman_matrix(sp.eye(2), sp.ones(2, 1), blocks=0)


# ----------------------------------------------------------------------------- the exact frozen condition
def test_frozen_kalman_condition_is_exactly_nonzero_surge():
    assert FROZEN.rank == 6 and FROZEN.blocks == 2
    assert FROZEN.columns == ("B[v]", "B[wx]", "B[wy]", "B[wz]", "AB[wy]", "AB[wz]")
    assert sp.simplify(FROZEN.determinant - V1**2 / sp.cos(THETA_D)) == 0
    assert FROZEN.vanishing == (V1,)
    assert FROZEN.undefined == (sp.cos(THETA_D),)
    assert FROZEN.rank_where_vanishing == {V1: 4}
    assert FROZEN.exact
    assert FROZEN.conditions() == ["v_d1 != 0", "cos(theta_d) != 0 (model defined)"]


@given(states, inputs)
def test_the_minor_determinant_numerically(q, v):
    A, B = VEHICLE.linearize(q, v)
    minor = np.concatenate([B, (A @ B)[:, 2:]], axis=-1)
    assert np.linalg.det(minor) == pytest.approx(v[0] ** 2 / np.cos(q[4]), rel=1e-8, abs=1e-10)


@given(states, speed, rate, rate, rate)
def test_frozen_rank_is_six_for_any_nonzero_surge(q, v1, v2, v3, v4):
    A, B = VEHICLE.linearize(q, [v1, v2, v3, v4])
    assert nh.controllability.kalman_rank(A, B) == 6
    assert FROZEN.holds(q, [v1, v2, v3, v4])


@given(states, rate, rate, rate)
def test_frozen_rank_is_four_without_surge(q, v2, v3, v4):
    A, B = VEHICLE.linearize(q, [0.0, v2, v3, v4])
    assert nh.controllability.kalman_rank(A, B) == 4
    assert not FROZEN.holds(q, [0.0, v2, v3, v4])
    # the reason: with v_d1 = 0 the block A1 vanishes, so no column beyond B reaches p
    assert np.all(A[:3] == 0)


def test_seed_condition_v1_equals_v3_equals_v4_is_not_needed():
    q = np.array([0.0, 0.0, 0.0, 0.2, 0.3, -0.4])
    for v in ([1.0, 0.0, 0.0, 0.0], [1.0, -0.5, 0.3, -0.2], [-0.5, 0.0, 2.0, 0.0]):
        A, B = VEHICLE.linearize(q, v)
        assert nh.controllability.kalman_rank(A, B) == 6


def test_condition_can_be_restricted_to_a_subset_of_references():
    rest = lin.frozen_kalman_condition(VEHICLE, fixed={"v_d1": 0})
    assert rest.rank == 4 and rest.fixed == {V1: 0.0}
    with pytest.raises(ValueError, match="not a reference symbol"):
        lin.frozen_kalman_condition(VEHICLE, fixed={"speed": 0})


# ----------------------------------------------------------------------------- Silverman-Meadows
def test_first_silverman_block_is_minus_brackets_with_the_reference_field():
    M = lin.silverman_matrix(VEHICLE, blocks=2)
    f = sum((g * v for g, v in zip(VEHICLE.fields, VEHICLE.input_symbols)), sp.zeros(6, 1))
    for j, g in enumerate(VEHICLE.fields):
        expected = lin.to_reference(VEHICLE, -bracket(f, g, VEHICLE.states, simplify=False))
        assert zero_matrix(M[:, 4 + j] - expected)


def test_silverman_condition_for_constant_reference_inputs():
    general = lin.silverman_condition(VEHICLE)
    assert general.rank == 6
    assert sp.simplify(general.determinant - V1**2 / sp.cos(THETA_D)) == 0
    assert general.rank_where_vanishing == {V1: 6}  # not necessary: the LTV test is finer
    at_rest = lin.silverman_condition(VEHICLE, fixed={"v_d1": 0})
    assert at_rest.rank == 6 and at_rest.blocks == 3
    assert sp.simplify(at_rest.determinant + V2 * (V3**2 + V4**2) / sp.cos(THETA_D)) == 0
    assert at_rest.exact
    assert at_rest.rank_where_vanishing == {V2: 5, V3**2 + V4**2: 4}


# ----------------------------------------------------------------------------- Gramian over windows
Q0 = np.array([0.0, 0.0, 1.0, 0.2, 0.3, -0.4])


def rotating_in_place(v):
    """A constant-input reference from Q0 (exact, by simulation on a fine grid)."""
    run = nh.simulation.simulate(VEHICLE, Q0, 4.0, v, timepts=np.linspace(0.0, 4.0, 401))
    assert run.completed
    q_ref, _ = lin.reference_from_simulation(run, inputs=lambda t: np.asarray(v, dtype=float))
    return lin.along_reference(VEHICLE, q_ref, constant(v))


def test_gramian_is_full_rank_for_a_rotating_reference_at_rest_although_the_frozen_rank_is_four():
    ltv = rotating_in_place([0.0, 0.5, 0.0, 0.5])
    assert set(ltv.frozen_kalman_ranks(np.linspace(0.0, 3.0, 7))) == {4}
    eig = ltv.sliding_gramian_eigenvalues([0.0, 1.0], 2.0)
    assert np.all(eig[:, 0] > 1e-3)


@pytest.mark.parametrize(
    ("v", "rank"), [([0.0, 0.0, 0.0, 0.5], 5), ([0.0, 0.5, 0.0, 0.0], 4), ([0.0] * 4, 4)]
)
def test_gramian_is_singular_when_the_surge_axis_sweeps_less_than_space(v, rank):
    ltv = rotating_in_place(v)
    W = ltv.gramian(0.0, 3.0)
    eig = np.linalg.eigvalsh(W)
    assert int(np.sum(eig > 1e-8 * eig[-1])) == rank


def seed_sinusoid(amplitude=1.0, omega=np.pi, t_final=2.0):
    """The reference of seed (4.7): x = t, y = a sin(omega t), z = 1, built by simulation."""

    def law(t, q=None):
        slope = amplitude * omega * np.cos(omega * t)
        turn = -amplitude * omega**2 * np.sin(omega * t) / (1 + slope**2)
        return np.array([np.hypot(1.0, slope), 0.0, 0.0, turn])

    q0 = [0.0, 0.0, 1.0, 0.0, 0.0, np.arctan(amplitude * omega)]
    times = np.linspace(0.0, t_final, 201)
    run = nh.simulation.simulate(VEHICLE, q0, t_final, law, timepts=times, rtol=1e-10, atol=1e-12)
    return run, law


def test_seed_sinusoid_reference_and_its_gramian():
    run, law = seed_sinusoid()
    assert run.completed
    np.testing.assert_allclose(run.states[:, 0], run.time, atol=1e-7)
    np.testing.assert_allclose(run.states[:, 1], np.sin(np.pi * run.time), atol=1e-7)
    np.testing.assert_allclose(run.states[:, 2], 1.0, atol=1e-12)
    q_ref, v_ref = lin.reference_from_simulation(run, inputs=lambda t: law(t))
    ltv = lin.along_reference(VEHICLE, q_ref, v_ref)
    assert set(ltv.frozen_kalman_ranks(np.linspace(0.0, 2.0, 9))) == {6}
    W1 = ltv.gramian(0.0, 0.5)
    W2 = ltv.gramian(0.0, 1.0)
    np.testing.assert_allclose(W1, W1.T, atol=0)
    assert np.linalg.eigvalsh(W1)[0] > 1e-5
    assert np.linalg.eigvalsh(W2 - W1)[0] > -1e-10  # the Gramian grows with the window


# ----------------------------------------------------------------------------- input checking
def test_reference_from_simulation_interpolates_and_refuses_extrapolation():
    run = nh.simulation.simulate(VEHICLE, Q0, 2.0, [1.0, 0.1, 0.2, 0.3])
    q_ref, v_ref = lin.reference_from_simulation(run)
    np.testing.assert_allclose(q_ref(run.time[37]), run.states[37], atol=1e-12)
    np.testing.assert_allclose(v_ref(0.77), [1.0, 0.1, 0.2, 0.3], atol=1e-12)
    end = nh.simulation.flow(VEHICLE, Q0, [1.0, 0.1, 0.2, 0.3], 1.2345)
    np.testing.assert_allclose(q_ref(1.2345), end, atol=1e-7)
    with pytest.raises(ValueError, match="outside the simulated interval"):
        q_ref(2.5)
    short = nh.simulation.simulate(VEHICLE, Q0, 1.0, np.ones(4), timepts=[0.0, 0.5, 1.0])
    with pytest.raises(ValueError, match="at least 4"):
        lin.reference_from_simulation(short)


def test_along_reference_checks_its_arguments():
    with pytest.raises(TypeError, match="callable"):
        lin.along_reference(VEHICLE, Q0, constant(np.ones(4)))
    with pytest.raises(TypeError, match="DriftlessSystem"):
        lin.along_reference("auv", constant(Q0), constant(np.ones(4)))
    ltv = lin.along_reference(VEHICLE, constant(Q0[:5]), constant(np.ones(4)))
    with pytest.raises(ValueError, match=r"q_ref\(0\) has shape"):
        ltv.A(0.0)
    ltv = lin.along_reference(VEHICLE, constant(Q0), constant(np.ones(3)))
    with pytest.raises(ValueError, match=r"v_ref\(0\) has shape"):
        ltv.B(0.0)
    ltv = lin.along_reference(VEHICLE, constant(Q0), constant(np.ones(4)))
    with pytest.raises(ValueError, match="window must be positive"):
        ltv.sliding_gramian_eigenvalues([0.0], 0.0)


def test_singular_reference_is_refused_with_its_time():
    def q_ref(t):
        return np.array([0.0, 0.0, 0.0, 0.0, t, 0.0])  # pitches through pi/2 at t = pi/2

    ltv = lin.along_reference(VEHICLE, q_ref, constant([1.0, 0.0, 1.0, 0.0]))
    assert ltv.frozen_kalman_rank(1.0) == 6
    with pytest.raises(nh.SingularConfigurationError, match=r"t = 1\.5708 s") as info:
        ltv.A(np.pi / 2)
    assert info.value.time == pytest.approx(np.pi / 2)
    assert info.value.states == ("theta",)
