"""Lie calculus: antisymmetry, bilinearity, Jacobi, Leibniz, and the bracket convention."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

from nonholonomic.core.lie import ad, bracket, lie_derivative
from nonholonomic.core.symbolic import is_zero

Q = sp.symbols("q1 q2 q3", real=True)
# A small dictionary of smooth functions; random fields are random combinations of them.
ATOMS = [
    sp.Integer(1),
    Q[0],
    Q[1],
    Q[2],
    Q[0] * Q[1],
    sp.sin(Q[2]),
    sp.cos(Q[0]),
    sp.sin(Q[1]) * Q[2],
    sp.cos(Q[1] - Q[2]),
    Q[2] ** 2,
]

term = st.tuples(st.integers(-3, 3), st.sampled_from(ATOMS)).map(lambda t: t[0] * t[1])
component = st.lists(term, min_size=1, max_size=2).map(lambda terms: sum(terms, sp.Integer(0)))
field_strategy = st.lists(component, min_size=3, max_size=3).map(sp.Matrix)
point_strategy = st.tuples(*[st.floats(-2, 2, allow_nan=False) for _ in Q]).map(np.array)


def numeric(field, q):
    return np.array(sp.lambdify(Q, list(sp.Matrix(field)), modules="numpy")(*q), dtype=float)


@given(field_strategy, field_strategy, point_strategy)
def test_bracket_is_antisymmetric(f, g, q):
    np.testing.assert_allclose(
        numeric(bracket(f, g, Q, simplify=False), q),
        -numeric(bracket(g, f, Q, simplify=False), q),
        atol=1e-9,
    )


@given(field_strategy, field_strategy, field_strategy, st.integers(-4, 4), st.integers(-4, 4), point_strategy)
def test_bracket_is_bilinear(f, g, h, a, b, q):
    left = numeric(bracket(a * f + b * g, h, Q, simplify=False), q)
    right = a * numeric(bracket(f, h, Q, simplify=False), q) + b * numeric(
        bracket(g, h, Q, simplify=False), q
    )
    np.testing.assert_allclose(left, right, atol=1e-8 * (1 + np.abs(right).max()))


@given(field_strategy, field_strategy, field_strategy, point_strategy)
def test_jacobi_identity(f, g, h, q):
    def br(a, b):
        return bracket(a, b, Q, simplify=False)

    total = br(f, br(g, h)) + br(g, br(h, f)) + br(h, br(f, g))
    scale = 1 + sum(
        np.abs(numeric(br(a, br(b, c)), q)).max() for a, b, c in [(f, g, h), (g, h, f), (h, f, g)]
    )
    np.testing.assert_allclose(numeric(total, q), 0.0, atol=1e-9 * scale)


@given(field_strategy, field_strategy, point_strategy)
def test_bracket_convention_matches_lie_derivatives(f, g, q):
    """L_[f,g] h = L_f L_g h - L_g L_f h: the convention of seed eq. (2.10)."""
    h = Q[0] ** 2 * sp.sin(Q[1]) + Q[2] * Q[0]
    lhs = lie_derivative(h, bracket(f, g, Q, simplify=False), Q)
    rhs = lie_derivative(lie_derivative(h, g, Q), f, Q) - lie_derivative(lie_derivative(h, f, Q), g, Q)
    value = sp.lambdify(Q, lhs - rhs)(*q)
    assert abs(value) < 1e-8 * (1 + abs(sp.lambdify(Q, lhs)(*q)))


@given(field_strategy, point_strategy)
def test_lie_derivative_leibniz_rule(f, q):
    h = sp.sin(Q[0]) + Q[1] * Q[2]
    k = Q[0] * sp.cos(Q[2]) + Q[1] ** 2
    lhs = lie_derivative(h * k, f, Q)
    rhs = h * lie_derivative(k, f, Q) + k * lie_derivative(h, f, Q)
    assert abs(sp.lambdify(Q, lhs - rhs)(*q)) < 1e-9 * (1 + abs(sp.lambdify(Q, lhs)(*q)))


def test_lie_derivative_is_directional_derivative():
    x, y = sp.symbols("x y")
    assert lie_derivative(x**2 * y, sp.Matrix([1, 0]), (x, y)) == 2 * x * y
    assert lie_derivative(x**2 * y, sp.Matrix([1, 0]), (x, y), order=2) == 2 * y
    assert lie_derivative(x * y, sp.Matrix([1, 0]), (x, y), order=0) == x * y


@pytest.mark.parametrize("name", ["unicycle", "car", "auv"])
def test_symbolic_identities_on_model_fields(models, name):
    """Antisymmetry exactly, and Jacobi exactly on the models' own fields."""
    system = models[name]
    fields, states = system.fields, system.states
    for f, g in itertools.combinations(fields, 2):
        assert all(is_zero(e) for e in bracket(f, g, states) + bracket(g, f, states))
    f, g = fields[:2]
    h = fields[2] if len(fields) > 2 else bracket(f, g, states)
    jacobi = (
        bracket(f, bracket(g, h, states), states)
        + bracket(g, bracket(h, f, states), states)
        + bracket(h, bracket(f, g, states), states)
    )
    assert all(is_zero(e) for e in jacobi)


def test_unicycle_bracket_is_sideways_direction(unicycle):
    th = unicycle.states[2]
    g1, g2 = unicycle.fields
    assert bracket(g1, g2, unicycle.states) == sp.Matrix([sp.sin(th), -sp.cos(th), 0])


def test_ad_iterates_bracket(car):
    g1, g2 = car.fields
    s = car.states
    assert ad(g1, g2, s, 0) == g2
    assert all(is_zero(e) for e in ad(g1, g2, s, 2) - bracket(g1, bracket(g1, g2, s), s))


def test_bad_arguments_raise():
    x, y = sp.symbols("x y")
    with pytest.raises(ValueError, match="shape"):
        bracket(sp.Matrix([1, 0, 0]), sp.Matrix([0, 1]), (x, y))
    with pytest.raises(ValueError, match="non-negative"):
        ad(sp.Matrix([1, 0]), sp.Matrix([0, 1]), (x, y), -1)
    with pytest.raises(ValueError, match="non-negative"):
        lie_derivative(x, sp.Matrix([1, 0]), (x, y), order=1.5)
