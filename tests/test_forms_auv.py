"""The AUV's chained-form transformation (seed eq. (3.21)-(3.25)): identities, inverses, domain."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import nonholonomic as nh
from nonholonomic import forms
from nonholonomic.core.symbolic import is_zero

T = forms.auv_chained()
X, Y, Z, PHI, THETA, PSI = T.states

coordinate = st.floats(-5.0, 5.0, allow_nan=False)
tilt = st.floats(-1.45, 1.45, allow_nan=False)  # |theta|, |psi| < pi/2 with a margin
roll = st.floats(-np.pi, np.pi, allow_nan=False)


def _far_from_boundary(q, margin=0.05):
    return bool(np.all(T.domain_margins(q) > margin))


states = (
    st.tuples(coordinate, coordinate, coordinate, roll, tilt, tilt).map(np.array).filter(_far_from_boundary)
)
inputs = st.lists(st.floats(-3.0, 3.0, allow_nan=False), min_size=4, max_size=4).map(np.array)
chained_points = st.lists(st.floats(-5.0, 5.0, allow_nan=False), min_size=6, max_size=6).map(np.array)


def wrapped(angle):
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


# ---------------------------------------------------------------------- exact (symbolic) identities
def test_f1_and_coordinates_are_the_seed_ones():
    assert T.f1.T == sp.Matrix(
        [[1, sp.sin(PSI) / sp.cos(PSI), -sp.sin(THETA) / (sp.cos(PSI) * sp.cos(THETA)), 0, 0, 0]]
    )
    R = nh.models.rotation_matrix()
    expected = [X, sp.tan(PSI), Y, -sp.tan(THETA) * sp.sec(PSI), Z, (R[2, 1] - R[1, 2]) / (1 + R.trace())]
    assert all(is_zero(a - b) for a, b in zip(T.map, expected))
    # x2 and x4 are the slopes r21/r11 and r31/r11 of the body x axis
    assert is_zero(T.map[1] - R[1, 0] / R[0, 0]) and is_zero(T.map[3] - R[2, 0] / R[0, 0])


def test_chained_vector_field_identity_exactly():
    """(dPhi/dq) G(q) = G_chained(Phi(q)) beta(q): d/dt Phi(q(t)) is the chained field (3.24)."""
    lhs = T.jacobian * T.system.G
    substitution = dict(zip(T.chained.states, T.map))
    rhs = T.chained.G.xreplace(substitution) * T.beta
    for a, b in zip(lhs, rhs):
        assert is_zero(a - b)


def test_input_maps_derived_and_inverse_exactly():
    for a, b in zip(T.beta_derived, T.beta):
        assert is_zero(a - b)
    product = T.beta * T.beta_inverse
    for (i, j), entry in np.ndenumerate(np.array(product, dtype=object)):
        assert is_zero(entry - (1 if i == j else 0))
    R = T.rotation
    assert is_zero(T.beta.det() - (1 + R[0, 0]) / ((1 + R.trace()) * R[0, 0] ** 2))


def test_inverse_input_map_compact_form():
    R = T.rotation
    r = lambda i, j: R[i - 1, j - 1]  # noqa: E731
    u = sp.symbols("u1:5")
    wy = -r(1, 1) * (r(2, 3) * u[1] + r(3, 3) * u[2])
    wz = r(1, 1) * (r(2, 2) * u[1] + r(3, 2) * u[2])
    wx = ((1 + R.trace()) * u[3] - r(1, 2) * wy - r(1, 3) * wz) / (1 + r(1, 1))
    compact = sp.Matrix([u[0] / r(1, 1), wx, wy, wz]).jacobian(u)
    assert all(is_zero(a - b) for a, b in zip(compact, T.beta_inverse))


def test_jacobian_determinant_closed_form():
    assert is_zero(T.jacobian.det() - T.jacobian_determinant)


def test_x6_is_a_half_angle_tangent_and_monotone_in_phi():
    """x6 = (t_phi - t_theta t_psi)/(1 + t_phi t_theta t_psi), t_a = tan(a/2): x6 = tan((phi - alpha)/2)."""
    t = sp.symbols("t_phi t_theta t_psi", real=True)
    half_angle = {}
    for angle, ta in zip((PHI, THETA, PSI), t):
        half_angle[sp.sin(angle)] = 2 * ta / (1 + ta**2)
        half_angle[sp.cos(angle)] = (1 - ta**2) / (1 + ta**2)
    x6 = T.map[5].xreplace(half_angle)
    assert sp.cancel(x6 - (t[0] - t[1] * t[2]) / (1 + t[0] * t[1] * t[2])) == 0
    # d x6 / d phi = (1 + x6^2)/2 > 0: no critical point on the branch
    assert is_zero(sp.diff(T.map[5], PHI) - (1 + T.map[5] ** 2) / 2)


def test_symbolic_round_trip_phi_of_inverse_is_identity():
    back = T.map.xreplace(dict(zip(T.states, T.inverse_map)))
    Xs = T.chained_states
    for i in range(5):
        assert sp.simplify(back[i] - Xs[i]) == 0
    # x6: with w = tan(theta/2) tan(psi/2), phi/2 = atan(x6) + atan(w), so by the half-angle form
    # tan(phi/2) = (x6 + w)/(1 - x6 w) and x6(phi) = (tan(phi/2) - w)/(1 + tan(phi/2) w) = x6.
    w, x6 = sp.symbols("w x6", real=True)
    t_phi = sp.expand_trig(sp.tan(sp.atan(x6) + sp.atan(w)))
    assert sp.cancel((t_phi - w) / (1 + t_phi * w) - x6) == 0
    alpha_x = T.alpha.xreplace({THETA: T.inverse_map[4], PSI: T.inverse_map[5]})
    assert sp.simplify(T.inverse_map[3] - 2 * sp.atan(Xs[5]) - alpha_x) == 0


# ---------------------------------------------------------------------- numeric properties
@given(states)
def test_round_trip_q_x_q(q):
    x = T.to_chained(q)
    back = T.from_chained(x)
    assert np.allclose(back[:3], q[:3], rtol=0, atol=1e-12)
    assert np.allclose(wrapped(back[3:] - q[3:]), 0.0, atol=1e-12)


@given(chained_points)
def test_round_trip_x_q_x(x):
    q = T.from_chained(x)
    assert T.in_domain(q)
    assert -np.pi < q[3] <= np.pi and abs(q[4]) < np.pi / 2 and abs(q[5]) < np.pi / 2
    assert np.allclose(T.to_chained(q), x, rtol=1e-12, atol=1e-12)


@given(chained_points)
def test_unwrapped_branch_contains_phi_zero(x):
    q = T.from_chained(x, wrap=False)
    alpha = 2 * np.arctan(np.tan(q[4] / 2) * np.tan(q[5] / 2))
    assert abs(alpha) < np.pi / 2
    assert alpha - np.pi < q[3] < alpha + np.pi


@given(states)
def test_x6_is_the_first_gibbs_parameter(q):
    rotvec = Rotation.from_euler("ZYX", [q[5], q[4], q[3]]).as_rotvec()  # R = Rz Ry Rx
    angle = np.linalg.norm(rotvec)
    gibbs = rotvec / angle * np.tan(angle / 2) if angle > 1e-12 else rotvec / 2
    assert np.isclose(T.to_chained(q)[5], gibbs[0], rtol=1e-9, atol=1e-9)


@given(states, inputs)
def test_chained_field_along_the_auv_numerically(q, v):
    """Central differences of Phi along G(q) v equal the chained field at Phi(q) with u = beta(q) v."""
    u = T.inputs_to_chained(q, v)
    field = T.chained.rhs(T.to_chained(q), u)
    qdot = T.system.rhs(q, v)
    assert np.allclose(T.jacobian_at(q) @ qdot, field, rtol=1e-10, atol=1e-10)
    h = 1e-6
    difference = (T.to_chained(q + h * qdot) - T.to_chained(q - h * qdot)) / (2 * h)
    assert np.allclose(difference, field, rtol=1e-5, atol=1e-5)


@given(states, inputs)
def test_input_round_trips(q, v):
    u = T.inputs_to_chained(q, v)
    assert np.allclose(T.inputs_from_chained(q, u), v, rtol=1e-12, atol=1e-12)
    assert np.allclose(T.inputs_to_chained(q, T.inputs_from_chained(q, v)), v, rtol=1e-12, atol=1e-12)


def test_trajectories_correspond():
    """The AUV driven by v(t) and the chained form driven by u = beta(q) v(t) stay related by Phi."""
    q0 = np.array([0.5, -0.3, 0.2, 0.4, -0.3, 0.2])

    def v_of(t):
        return np.array([1.0, 0.3 * np.sin(t), 0.2 * np.cos(2 * t), -0.25])

    auv_run = nh.simulation.simulate(
        T.system, q0, 2.0, lambda t, q: v_of(t), timepts=np.linspace(0, 2, 21), rtol=1e-11, atol=1e-12
    )
    chained_run = nh.simulation.simulate(
        T.chained,
        T.to_chained(q0),
        2.0,
        lambda t, x: T.inputs_to_chained(T.from_chained(x), v_of(t)),
        timepts=np.linspace(0, 2, 21),
        rtol=1e-11,
        atol=1e-12,
    )
    assert auv_run.status == chained_run.status == "completed"
    assert np.allclose(T.to_chained(auv_run.states), chained_run.states, atol=1e-8)


def test_batches_match_single_evaluations():
    rng = np.random.default_rng(3)
    q = np.column_stack([rng.uniform(-2, 2, (8, 3)), rng.uniform(-1.2, 1.2, (8, 3))])
    v = rng.uniform(-1, 1, (8, 4))
    x = T.to_chained(q)
    assert x.shape == (8, 6)
    assert np.allclose(x, [T.to_chained(row) for row in q])
    assert np.allclose(T.from_chained(x), [T.from_chained(row) for row in x])
    u = T.inputs_to_chained(q, v)
    assert np.allclose(u, [T.inputs_to_chained(a, b) for a, b in zip(q, v)])
    assert T.inputs_to_chained(q, v[0]).shape == (8, 4)  # one input for every state
    assert T.inputs_from_chained(q[0], v).shape == (8, 4)  # one state, many inputs
    assert T.jacobian_at(q).shape == (8, 6, 6)


def test_equivalent_euler_triples_share_chained_coordinates():
    """Why the domain needs cos(psi) > 0 and cos(theta) > 0, not just cos(psi) cos(theta) != 0."""
    q = np.array([0.0, 0.0, 0.0, 0.3, 0.2, 0.1])
    twin = np.array([0.0, 0.0, 0.0, 0.3 + np.pi, np.pi - 0.2, 0.1 + np.pi])  # same rotation matrix
    R = nh.numeric.compile_matrix(T.rotation, T.states)
    assert np.allclose(R(q), R(twin))
    assert np.allclose(T._map(twin)[..., 0], T.to_chained(q))  # the raw map cannot tell them apart
    with pytest.raises(nh.SingularConfigurationError, match="cos"):
        T.to_chained(twin)


# ---------------------------------------------------------------------- domain and errors
@pytest.mark.parametrize(
    ("q", "condition"),
    [
        ([0, 0, 0, 0.1, 0.2, np.pi / 2], "cos(psi)"),
        ([0, 0, 0, 0.1, 0.2, 2.0], "cos(psi)"),
        ([0, 0, 0, 0.1, -np.pi / 2, 0.3], "cos(theta)"),
        ([0, 0, 0, np.pi, 0.0, 0.0], "1 + trace(R)"),
    ],
)
def test_refuses_states_outside_the_domain(q, condition):
    for call in (
        T.to_chained,
        T.check_domain,
        T.jacobian_at,
        lambda q: T.inputs_to_chained(q, np.ones(4)),
        lambda q: T.inputs_from_chained(q, np.ones(4)),
    ):
        with pytest.raises(nh.SingularConfigurationError) as info:
            call(q)
        assert condition in str(info.value) and info.value.row is None
        assert condition in info.value.reason


def test_roll_boundary_is_phi_equal_alpha_plus_pi():
    theta, psi = 0.7, -0.9
    alpha = 2 * np.arctan(np.tan(theta / 2) * np.tan(psi / 2))
    with pytest.raises(nh.SingularConfigurationError, match="trace"):
        T.to_chained([0, 0, 0, alpha + np.pi, theta, psi])
    assert T.in_domain([0, 0, 0, alpha + np.pi - 1e-2, theta, psi])  # 1 + tr R ~ (distance)^2


def test_batch_error_names_the_row():
    q = np.zeros((5, 6))
    q[3, 4] = np.pi / 2
    with pytest.raises(nh.SingularConfigurationError, match="row 3") as info:
        T.to_chained(q)
    assert info.value.row == 3 and info.value.states == ("theta",)
    with pytest.raises(nh.SingularConfigurationError, match="row 3") as info:
        T.inputs_to_chained(q, np.ones(4))
    assert info.value.row == 3
    x = np.zeros((4, 6))
    x[2, 1] = 1e20  # psi = atan(1e20) is pi/2 in floating point
    with pytest.raises(nh.SingularConfigurationError, match="row 2") as info:
        T.from_chained(x)
    assert info.value.row == 2


@pytest.mark.parametrize("bad", [np.zeros(5), np.zeros((2, 2, 6)), np.zeros((3, 7)), [[1, 2]], "abc"])
def test_wrong_state_shapes(bad):
    for call in (T.to_chained, T.from_chained, T.domain_margins):
        with pytest.raises(ValueError):
            call(bad)


def test_wrong_input_shapes_and_values():
    q = np.zeros(6)
    with pytest.raises(ValueError, match="shape"):
        T.inputs_to_chained(q, np.ones(3))
    with pytest.raises(ValueError, match="shape"):
        T.inputs_from_chained(q, np.ones((2, 2, 4)))
    with pytest.raises(ValueError, match="paired"):
        T.inputs_to_chained(np.zeros((3, 6)), np.ones((2, 4)))
    with pytest.raises(ValueError, match="non-finite"):
        T.to_chained([0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match="tolerance"):
        forms.AUVChainedTransform(tolerance=-1.0)


def test_cached_and_described():
    assert forms.auv_chained() is T
    assert len(T.singular_conditions) == 3
    assert "seed eq. (3.23)" in repr(T)
