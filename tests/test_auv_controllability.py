"""Controllability of the AUV about a point (seed §3.2.1): LARC, singular set, nilpotency."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic.core.lie import ad, bracket
from nonholonomic.core.numeric import compile_matrix
from nonholonomic.core.symbolic import is_zero, trig_reduce

VEHICLE = nh.models.auv()
X, Y, Z, PHI, THETA, PSI = VEHICLE.states
R = nh.models.rotation_matrix()
N_AXIS, S_AXIS, A_AXIS = (R[:, k] for k in range(3))
ACC = nh.controllability.accessibility(VEHICLE)
ZERO3 = sp.zeros(3, 1)

angle = st.floats(-np.pi, np.pi, allow_nan=False)
pitch = st.floats(-1.4, 1.4, allow_nan=False)
position = st.floats(-3.0, 3.0, allow_nan=False)
states = st.tuples(position, position, position, angle, pitch, angle).map(np.array)


def zero_matrix(M) -> bool:
    return all(is_zero(e) for e in sp.Matrix(M))


def field(name: str) -> sp.Matrix:
    return next(b.field for b in ACC.candidates if b.label == name)


# ----------------------------------------------------------------------------- LARC (3.15)
def test_growth_vector_and_basis():
    assert ACC.growth_vector == (4, 6)
    assert ACC.degree == 2
    assert ACC.rank == 6 and ACC.controllable
    assert ACC.labels == ("g1", "g2", "g3", "g4", "[g1,g3]", "[g1,g4]")


def test_brackets_are_the_body_z_and_minus_body_y_axes():
    # [g1,g3] = a (third column of R), [g1,g4] = -s (minus the second column): heave and sway
    assert zero_matrix(field("[g1,g3]") - sp.Matrix.vstack(A_AXIS, ZERO3))
    assert zero_matrix(field("[g1,g4]") + sp.Matrix.vstack(S_AXIS, ZERO3))
    assert bracket(VEHICLE.fields[0], VEHICLE.fields[1], VEHICLE.states) == sp.zeros(6, 1)


def test_seed_printed_brackets_and_controllability_matrix_are_correct():
    s, c, t, sec = sp.sin, sp.cos, sp.tan, sp.sec
    seed_g13 = sp.Matrix(
        [
            c(PSI) * s(THETA) * c(PHI) + s(PSI) * s(PHI),
            s(PSI) * s(THETA) * c(PHI) - c(PSI) * s(PHI),
            c(THETA) * c(PHI),
            0,
            0,
            0,
        ]
    )
    seed_g14 = sp.Matrix(
        [
            -c(PSI) * s(THETA) * s(PHI) + s(PSI) * c(PHI),
            -s(PSI) * s(THETA) * s(PHI) - c(PSI) * c(PHI),
            -c(THETA) * s(PHI),
            0,
            0,
            0,
        ]
    )
    assert zero_matrix(field("[g1,g3]") - seed_g13)
    assert zero_matrix(field("[g1,g4]") - seed_g14)
    seed_Cc = sp.Matrix.hstack(
        sp.Matrix([c(PSI) * c(THETA), s(PSI) * c(THETA), -s(THETA), 0, 0, 0]),
        sp.Matrix([0, 0, 0, 1, 0, 0]),
        sp.Matrix([0, 0, 0, s(PHI) * t(THETA), c(PHI), s(PHI) * sec(THETA)]),
        sp.Matrix([0, 0, 0, c(PHI) * t(THETA), -s(PHI), c(PHI) * sec(THETA)]),
        seed_g13,
        seed_g14,
    )
    assert zero_matrix(ACC.matrix - seed_Cc)


def test_determinant_is_sec_theta_in_closed_form():
    assert sp.simplify(ACC.singular_set.determinant - 1 / sp.cos(THETA)) == 0
    # independently: columns (n, J2, a, -s) -> det = det[n, a, -s] * det J2 (an even permutation)
    frame = sp.Matrix.hstack(N_AXIS, A_AXIS, -S_AXIS)
    assert trig_reduce(frame.det()) == 1
    assert trig_reduce(nh.models.euler_rate_matrix().det()) == 1 / sp.cos(THETA)
    assert trig_reduce(ACC.matrix.det(method="berkowitz")) == 1 / sp.cos(THETA)


MATRIX_NUM = compile_matrix(ACC.matrix, VEHICLE.states)


@given(states)
def test_numeric_determinant_and_rank(q):
    assert np.linalg.det(MATRIX_NUM(q)) == pytest.approx(1 / np.cos(q[4]), rel=1e-9)
    assert nh.controllability.rank_at(VEHICLE, q) == 6


def test_singular_set_is_exactly_gimbal_lock_and_never_a_rank_drop():
    singular = ACC.singular_set
    assert singular.rank_drop == ()  # the determinant 1/cos(theta) has no zeros
    assert singular.undefined == (sp.cos(THETA),)
    assert singular.solutions[sp.cos(THETA)] == sp.FiniteSet(-sp.pi / 2, sp.pi / 2)
    assert singular.conditions() == ["cos(theta) = 0 (fields undefined)"]


@pytest.mark.parametrize("theta", [np.pi / 2 - 1e-3, -np.pi / 2 + 1e-5, 1.0, -1.5])
def test_rank_is_full_arbitrarily_close_to_gimbal_lock(theta):
    assert nh.controllability.rank_at(VEHICLE, [0.0, 0.0, 0.0, 0.3, theta, -0.4]) == 6


@pytest.mark.parametrize("theta", [np.pi / 2, -np.pi / 2])
def test_rank_at_gimbal_lock_is_refused(theta):
    with pytest.raises(nh.SingularConfigurationError, match=r"cos\(theta\) = 0"):
        nh.controllability.rank_at(VEHICLE, [0.0, 0.0, 0.0, 0.3, theta, -0.4])


def test_linearization_at_an_equilibrium_has_rank_four():
    # seed (3.14): at v = 0, A = 0 and B = G(q_e): Kalman rank 4 < 6
    A, B = VEHICLE.linearize([0.3, -0.2, 1.0, 0.1, 0.4, -0.7], np.zeros(4))
    assert np.all(A == 0)
    assert nh.controllability.kalman_rank(A, B) == 4


@pytest.mark.parametrize(("i", "j", "name"), [(0, 2, "[g1,g3]"), (0, 3, "[g1,g4]")])
def test_bracket_motion_moves_along_the_bracket(i, j, name):
    q0 = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    expected = compile_matrix(field(name), VEHICLE.states)(q0)[:, 0]
    errors = []
    for eps in (2e-2, 1e-2):
        d = nh.simulation.bracket_motion(VEHICLE, i, j, eps, q0)
        errors.append(np.linalg.norm(d / eps**2 - expected))
    assert errors[1] < 0.02
    assert errors[1] < 0.6 * errors[0]  # the error of d / eps^2 is O(eps)


# ----------------------------------------------------------------------------- nilpotency
def test_lie_algebra_is_not_nilpotent():
    report = nh.controllability.nilpotency(VEHICLE, max_length=4)
    assert report.order is None and report.is_nilpotent is None
    for length in (2, 3, 4):
        assert report.nonzero[length], f"no non-zero bracket of length {length}"
    assert {"[g1,g3]", "[g1,g4]", "[g2,g3]", "[g2,g4]", "[g3,g4]"} == set(report.nonzero[2])
    assert "[g1,g2]" not in report.nonzero[2]


def test_angular_fields_close_like_so3():
    _, g2, g3, g4 = VEHICLE.fields
    q = VEHICLE.states
    assert zero_matrix(bracket(g2, g3, q) - g4)
    assert zero_matrix(bracket(g3, g4, q) - g2)
    assert zero_matrix(bracket(g4, g2, q) - g3)
    # so ad_{g2}^k g3 cycles through g4, -g3, -g4, g3 and never vanishes
    assert zero_matrix(ad(g2, g3, q, 2) + g3)
    assert zero_matrix(ad(g2, g3, q, 4) - g3)


def se3_element(omega, velocity) -> np.ndarray:
    """The 4 x 4 twist [[S(omega), velocity], [0, 0]] of se(3)."""
    xi = np.zeros((4, 4))
    xi[:3, :3] = [[0, -omega[2], omega[1]], [omega[2], 0, -omega[0]], [-omega[1], omega[0], 0]]
    xi[:3, 3] = velocity
    return xi


def test_the_six_fields_form_a_copy_of_se3():
    # Every bracket of two basis fields is a combination of the basis with constant coefficients,
    # and the coefficients are the structure constants of se(3) for the left-invariant fields
    # g1 <-> surge e_x, g2..g4 <-> body rotations, [g1,g3] <-> heave e_z, [g1,g4] <-> minus sway.
    # A finite-dimensional algebra, but not nilpotent (it contains so(3)).
    e = np.eye(3)
    twists = [
        se3_element([0, 0, 0], e[0]),
        se3_element(e[0], [0, 0, 0]),
        se3_element(e[1], [0, 0, 0]),
        se3_element(e[2], [0, 0, 0]),
        se3_element([0, 0, 0], e[2]),
        se3_element([0, 0, 0], -e[1]),
    ]
    flat = np.stack([t.ravel() for t in twists], axis=-1)  # (16, 6)
    basis = [b.field for b in ACC.basis]
    pairs = list(itertools.combinations(range(6), 2))
    brackets = sp.Matrix.hstack(
        *(bracket(basis[i], basis[j], VEHICLE.states, simplify=False) for i, j in pairs)
    )
    points = VEHICLE.sample_states(np.random.default_rng(7), 5)
    coefficients = np.linalg.solve(MATRIX_NUM(points), compile_matrix(brackets, VEHICLE.states)(points))
    expected = np.stack(
        [
            np.linalg.lstsq(flat, (twists[i] @ twists[j] - twists[j] @ twists[i]).ravel(), rcond=None)[0]
            for i, j in pairs
        ],
        axis=-1,
    )
    for c in coefficients:  # the same constants at every configuration
        np.testing.assert_allclose(c, expected, atol=1e-9)
    vanishing = [p for p, column in zip(pairs, expected.T) if not column.any()]
    # translations commute, and a rotation commutes with the translation along its own axis
    assert vanishing == [(0, 1), (0, 4), (0, 5), (2, 5), (3, 4), (4, 5)]
