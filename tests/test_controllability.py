"""Chow's theorem in practice: growth vectors, ranks, singular sets, nilpotency, linear tests."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st
from strategies import states_for

import nonholonomic as nh
from nonholonomic import SingularConfigurationError
from nonholonomic.analysis.controllability import (
    accessibility,
    is_involutive,
    kalman_matrix_numeric,
    kalman_rank,
    ltv_gramian,
    nilpotency,
    rank_at,
)
from nonholonomic.core.lie import bracket
from nonholonomic.core.symbolic import is_zero


def test_known_growth_vectors(unicycle, car, auv):
    assert accessibility(unicycle).growth_vector == (2, 3)
    assert accessibility(car).growth_vector == (2, 3, 4)
    assert accessibility(auv).growth_vector == (4, 6)
    assert accessibility(car).degree == 3
    assert accessibility(car).labels == ("g1", "g2", "[g1,g2]", "[g1,[g1,g2]]")
    assert all(accessibility(s).controllable for s in (unicycle, car, auv))


def test_basis_brackets_are_the_brackets_they_are_labelled(car):
    acc = accessibility(car)
    g1, g2 = car.fields
    s = car.states
    expected = {"[g1,g2]": bracket(g1, g2, s), "[g1,[g1,g2]]": bracket(g1, bracket(g1, g2, s), s)}
    for term in acc.brackets:
        assert all(is_zero(e) for e in term.field - expected[term.label])
        assert term.length == term.label.count("g")


def test_singular_sets_in_closed_form(unicycle, car, auv):
    uni = accessibility(unicycle).singular_set
    assert uni.is_empty and uni.determinant != 0 and not uni.determinant.free_symbols
    car_set = accessibility(car).singular_set
    phi = car.states[3]
    assert car_set.rank_drop == ()
    assert [sp.simplify(f - sp.cos(phi)) for f in car_set.undefined] == [0]
    assert car_set.solutions[car_set.undefined[0]] == sp.FiniteSet(-sp.pi / 2, sp.pi / 2)
    auv_set = accessibility(auv).singular_set
    theta = auv.states[4]
    assert auv_set.rank_drop == ()
    assert sp.simplify(auv_set.determinant**2 - 1 / sp.cos(theta) ** 2) == 0
    assert "cos(theta) = 0 (fields undefined)" in auv_set.conditions()


@pytest.mark.parametrize("name", ["unicycle", "car", "auv"])
def test_rank_is_full_at_random_regular_states(models, name):
    system = models[name]

    @given(states_for(system, margin=0.1))
    def check(q):
        assert rank_at(system, q) == system.n

    check()


def test_rank_at_refuses_singular_states_instead_of_nan(car, auv):
    with pytest.raises(SingularConfigurationError) as info:
        rank_at(car, [0, 0, 0, np.pi / 2])
    assert info.value.states == ("phi",)
    with pytest.raises(SingularConfigurationError, match="cos\\(theta\\)"):
        rank_at(auv, [0, 0, 0, 0, -np.pi / 2, 0])
    with pytest.raises(ValueError, match="one configuration"):
        rank_at(auv, np.zeros((2, 6)))


def test_rank_drops_where_a_field_vanishes():
    """A system whose second field vanishes on x = 0 loses rank exactly there."""
    x, y = sp.symbols("x y")
    system = nh.DriftlessSystem((x, y), [[1, 0], [0, x]])
    assert rank_at(system, [0.5, 0.0]) == 2
    assert rank_at(system, [0.0, 0.0]) == 1
    acc = accessibility(system)
    assert acc.singular_set.rank_drop == (x,)


def test_nilpotency_reports(unicycle):
    chained = nh.DriftlessSystem(sp.symbols("x1 x2 x3"), [[1, 0, sp.Symbol("x2")], [0, 1, 0]])
    report = nilpotency(chained, max_length=5)
    assert report.order == 2 and report.is_nilpotent
    assert report.nonzero[2] == ("[g1,g2]",)
    assert report.nonzero[3] == ()
    uni = nilpotency(unicycle, max_length=4)
    assert uni.order is None and uni.is_nilpotent is None
    assert all(uni.nonzero[k] for k in range(1, 5))
    with pytest.raises(ValueError):
        nilpotency(unicycle, max_length=0)


def test_auv_is_not_nilpotent(auv):
    report = nilpotency(auv, max_length=3)
    assert report.order is None
    assert "[g1,g2]" not in report.nonzero[2]  # g1 does not depend on phi
    assert {"[g1,g3]", "[g1,g4]", "[g2,g3]", "[g3,g4]"} <= set(report.nonzero[2])


def test_no_model_has_an_involutive_input_distribution(unicycle, car, auv):
    assert not any(is_involutive(s) for s in (unicycle, car, auv))
    x, y, z = sp.symbols("x y z")
    assert is_involutive(nh.DriftlessSystem((x, y, z), [[1, 0, 0], [0, 1, 0]]))


def test_kalman_rank_of_linearizations(unicycle):
    q = np.array([0.3, -0.2, 0.7])
    A0, B0 = unicycle.linearize(q, [0.0, 0.0])
    assert kalman_rank(A0, B0) == 2  # at a point: m < n (Brockett)
    A1, B1 = unicycle.linearize(q, [1.0, 0.0])
    assert kalman_rank(A1, B1) == 3  # along a moving reference
    with pytest.raises(ValueError, match="square"):
        kalman_rank(np.zeros((2, 3)), np.zeros((2, 1)))
    with pytest.raises(ValueError, match="finite"):
        kalman_rank(np.full((2, 2), np.nan), np.zeros((2, 1)))


def test_gramian_of_double_integrator_is_known():
    W = ltv_gramian(
        lambda t: np.array([[0.0, 1.0], [0.0, 0.0]]), lambda t: np.array([[0.0], [1.0]]), 0.0, 2.0
    )
    # W(0, T) = int_0^T e^{-As} B B^T e^{-A^T s} ds = [[T^3/3, -T^2/2], [-T^2/2, T]]
    np.testing.assert_allclose(W, [[8 / 3, -2.0], [-2.0, 2.0]], rtol=1e-8)
    with pytest.raises(ValueError):
        ltv_gramian(lambda t: np.eye(2), lambda t: np.eye(2), 1.0, 1.0)


def test_gramian_singular_for_stopped_reference(unicycle):
    def A(speed):
        return lambda t: unicycle.linearize([0, 0, 0], [speed, 0.0])[0]

    B = lambda t: unicycle.linearize([0, 0, 0], [1.0, 0.0])[1]  # noqa: E731
    moving = np.linalg.eigvalsh(ltv_gramian(A(1.0), B, 0.0, 1.0))
    stopped = np.linalg.eigvalsh(ltv_gramian(A(0.0), B, 0.0, 1.0))
    assert moving.min() > 1e-3
    assert stopped.min() < 1e-12


@given(st.integers(1, 5), st.integers(1, 3), st.integers(0, 2**32 - 1))
def test_numeric_kalman_matrix_is_the_blocks_b_ab_and_so_on(n, m, seed):
    # (2.12): [B, AB, ..., A^(n-1) B], built here by repeated multiplication
    rng = np.random.default_rng(seed)
    A, B = rng.normal(size=(n, n)), rng.normal(size=(n, m))
    blocks, block = [], B
    for _ in range(n):
        blocks.append(block)
        block = A @ block
    np.testing.assert_allclose(kalman_matrix_numeric(A, B), np.hstack(blocks), rtol=1e-12, atol=1e-12)
