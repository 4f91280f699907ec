"""The multi-chain single-generator chained form: structure, fields, brackets, growth vectors."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic import forms
from nonholonomic.forms.chained import as_rows, pair_rows

PATTERNS = [(2,), (3,), (4,), (2, 2, 1), (3, 2), (3, 3, 1)]
GROWTH = {
    (2,): (2, 3),
    (3,): (2, 3, 4),
    (4,): (2, 3, 4, 5),
    (2, 2, 1): (4, 6),
    (3, 2): (3, 5, 6),
    (3, 3, 1): (4, 6, 8),
}


SYSTEMS = {pattern: forms.chained_form(pattern) for pattern in PATTERNS}


@pytest.fixture(scope="module")
def systems():
    return SYSTEMS


@pytest.mark.parametrize("pattern", PATTERNS, ids=str)
def test_growth_vector(systems, pattern):
    acc = nh.controllability.accessibility(systems[pattern])
    assert acc.growth_vector == GROWTH[pattern]
    assert acc.controllable


def test_the_auv_form_is_the_seed_ordering(systems):
    s = systems[(2, 2, 1)]
    assert s.state_names == ("x1", "x2", "x3", "x4", "x5", "x6")
    assert s.inputs == ("u1", "u2", "u3", "u4")
    x2, x4 = s.states[1], s.states[3]
    u = sp.symbols("u1:5")
    expected = sp.Matrix([u[0], u[1], x2 * u[0], u[2], x4 * u[0], u[3]])  # seed eq. (3.24)
    assert (s.G * sp.Matrix(u) - expected).is_zero_matrix
    assert s.structure.chains == ((1, 2), (3, 4), (5,))
    assert s.chain_lengths == (2, 2, 1)


def test_unicycle_and_car_patterns(systems):
    uni, car = systems[(2,)], systems[(3,)]
    assert (uni.n, uni.m, car.n, car.m) == (3, 2, 4, 2)
    x2, x3 = car.states[1:3]
    assert car.fields[0].T == sp.Matrix([[1, 0, x2, x3]])
    assert car.fields[1].T == sp.Matrix([[0, 1, 0, 0]])


@pytest.mark.parametrize("pattern", PATTERNS, ids=str)
def test_iterated_brackets_walk_down_each_chain(systems, pattern):
    """ad_{g1}^k g_{j+1} = (-1)^k d/dx_j^k and ad_{g1}^{L_j} g_{j+1} = 0: the chain structure."""
    s = systems[pattern]
    g1 = s.fields[0]
    for j, chain in enumerate(s.structure.chains):
        for k in range(len(chain) + 1):
            field = nh.lie.ad(g1, s.fields[j + 1], s.states, k)
            expected = sp.zeros(s.n, 1)
            if k < len(chain):
                expected[chain[k]] = (-1) ** k
            assert field == expected, (pattern, j, k)


@pytest.mark.parametrize("pattern", [(2,), (3,), (2, 2, 1), (3, 3, 1)], ids=str)
def test_nilpotent_of_order_longest_chain(systems, pattern):
    report = nh.controllability.nilpotency(systems[pattern], max_length=max(pattern) + 1)
    assert report.order == max(pattern)


@given(st.sampled_from(PATTERNS), st.data())
def test_rhs_is_the_chained_vector_field(pattern, data):
    s = SYSTEMS[pattern]
    x = np.array(data.draw(st.lists(st.floats(-5, 5), min_size=s.n, max_size=s.n)))
    u = np.array(data.draw(st.lists(st.floats(-5, 5), min_size=s.m, max_size=s.m)))
    xdot = s.rhs(x, u)
    assert xdot[0] == u[0]
    for j, chain in enumerate(s.structure.chains):
        assert xdot[chain[0]] == u[j + 1]
        for k in range(1, len(chain)):
            assert np.isclose(xdot[chain[k]], x[chain[k - 1]] * u[0], rtol=1e-14, atol=1e-14)


def test_structure_positions():
    s = forms.chain_structure((3, 1))
    assert s.n == 5 and s.m == 3
    assert [s.position(i) for i in range(5)] == [None, (0, 0), (0, 1), (0, 2), (1, 0)]
    with pytest.raises(IndexError):
        s.position(5)


@pytest.mark.parametrize(
    ("lengths", "error"),
    [((), ValueError), ((2, 0), ValueError), ((2.0,), TypeError), ("21", TypeError), (3, TypeError)],
)
def test_bad_chain_lengths(lengths, error):
    with pytest.raises(error):
        forms.chained_form(lengths)


def test_array_helpers_shapes_and_errors():
    rows, single = as_rows([1.0, 2.0], 2, name="f", what="x")
    assert rows.shape == (1, 2) and single
    rows, single = as_rows(np.zeros((3, 2)), 2, name="f", what="x")
    assert rows.shape == (3, 2) and not single
    for bad in (np.zeros(3), np.zeros((2, 2, 2)), np.zeros((2, 3)), 1.0):
        with pytest.raises(ValueError, match="shape"):
            as_rows(bad, 2, name="f", what="x")
    with pytest.raises(ValueError, match="non-finite"):
        as_rows([1.0, np.nan], 2, name="f", what="x")
    with pytest.raises(ValueError, match="numeric"):
        as_rows(["a", "b"], 2, name="f", what="x")
    a, b = pair_rows(np.zeros((1, 2)), np.zeros((4, 3)), name="f")
    assert a.shape == (4, 2) and b.shape == (4, 3)
    with pytest.raises(ValueError, match="cannot be paired"):
        pair_rows(np.zeros((2, 2)), np.zeros((3, 3)), name="f")
