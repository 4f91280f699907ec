"""Power form (seed §4.5.2): the derived chained -> power map, its inverse, and the AUV composition."""

from __future__ import annotations

from math import factorial

import numpy as np
import pytest
import sympy as sp
from hypothesis import assume, given
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic import forms

PATTERNS = [(2,), (3,), (4,), (2, 2, 1), (3, 2), (3, 3, 1)]
TRANSFORMS = {pattern: forms.chained_to_power(pattern) for pattern in PATTERNS}
AUV = forms.auv_power()


def seed_coefficient(k: int, n: int):
    """The seed's eq. (4.35): coefficient of (x_1^0)^(k-n) x_j^n in z_j^k."""
    return sp.Integer(-1) ** k if n == k else sp.Integer(-1) ** n / factorial(k - n)


@pytest.mark.parametrize("k", [1, 2, 3, 4, 5])
def test_derived_coefficients_are_the_seeds(k):
    assert forms.power_coefficients(k) == tuple(seed_coefficient(k, n) for n in range(k + 1))


@pytest.mark.parametrize("k", [0, -1, 1.5, True])
def test_bad_levels(k):
    with pytest.raises(ValueError):
        forms.power_coefficients(k)


@pytest.mark.parametrize("pattern", PATTERNS, ids=str)
def test_jacobian_maps_chained_field_to_power_field(pattern):
    T = TRANSFORMS[pattern]
    substitution = dict(zip(T.power.states, T.map))
    difference = T.jacobian * T.chained.G - T.power.G.xreplace(substitution)
    assert difference.applyfunc(sp.expand).is_zero_matrix


@pytest.mark.parametrize("pattern", PATTERNS, ids=str)
def test_round_trips_are_the_identity_exactly(pattern):
    T = TRANSFORMS[pattern]
    there_and_back = T.inverse_map.xreplace(dict(zip(T.power.states, T.map)))
    assert (there_and_back - sp.Matrix(T.chained.states)).applyfunc(sp.expand).is_zero_matrix
    back_and_there = T.map.xreplace(dict(zip(T.chained.states, T.inverse_map)))
    assert (back_and_there - sp.Matrix(T.power.states)).applyfunc(sp.expand).is_zero_matrix
    assert abs(T.jacobian.det()) == 1  # a global polynomial diffeomorphism


@pytest.mark.parametrize("pattern", PATTERNS, ids=str)
def test_power_form_has_the_chained_growth_vector(pattern):
    T = TRANSFORMS[pattern]
    chained = nh.controllability.accessibility(T.chained).growth_vector
    assert nh.controllability.accessibility(T.power).growth_vector == chained


def test_power_form_fields_and_names():
    p = forms.power_form((3, 3, 1))
    assert p.state_names == ("y1", "y2", "y3", "y4", "z1", "z2", "z3", "z4")
    assert p.z_index == {(0, 1): 4, (0, 2): 5, (1, 1): 6, (1, 2): 7}
    y1 = p.states[0]
    assert p.fields[2].T == sp.Matrix([[0, 0, 1, 0, 0, 0, y1, y1**2 / 2]])
    assert p.fields[3].T == sp.Matrix([[0, 0, 0, 1, 0, 0, 0, 0]])
    assert p.chain_lengths == (3, 3, 1)


@given(st.sampled_from(PATTERNS), st.data())
def test_numeric_round_trips(pattern, data):
    T = TRANSFORMS[pattern]
    n = T.structure.n
    x = np.array(data.draw(st.lists(st.floats(-3, 3, allow_nan=False), min_size=n, max_size=n)))
    assert np.allclose(T.from_power(T.to_power(x)), x, rtol=1e-12, atol=1e-12)
    assert np.allclose(T.to_power(T.from_power(x)), x, rtol=1e-12, atol=1e-12)
    batch = np.stack([x, -x, 0.5 * x])
    assert np.allclose(T.to_power(batch), [T.to_power(row) for row in batch])


@given(st.sampled_from(PATTERNS), st.data())
def test_numeric_field_identity(pattern, data):
    T = TRANSFORMS[pattern]
    n, m = T.structure.n, T.structure.m
    x = np.array(data.draw(st.lists(st.floats(-3, 3, allow_nan=False), min_size=n, max_size=n)))
    u = np.array(data.draw(st.lists(st.floats(-3, 3, allow_nan=False), min_size=m, max_size=m)))
    jacobian = nh.numeric.compile_matrix(T.jacobian, T.chained.states)(x)
    expected = T.power.rhs(T.to_power(x), T.inputs_to_power(x, u))
    assert np.allclose(jacobian @ T.chained.rhs(x, u), expected, rtol=1e-12, atol=1e-12)


def test_trajectories_correspond():
    T = TRANSFORMS[(3, 2)]
    x0 = np.array([0.2, -0.5, 0.3, 0.1, 0.4, -0.2])

    def u_of(t, _state):
        return np.array([np.cos(t), np.sin(2 * t), 0.5 - t])

    times = np.linspace(0, 2, 11)
    chained = nh.simulation.simulate(T.chained, x0, 2.0, u_of, timepts=times, rtol=1e-11, atol=1e-12)
    power = nh.simulation.simulate(T.power, T.to_power(x0), 2.0, u_of, timepts=times, rtol=1e-11, atol=1e-12)
    assert np.allclose(T.to_power(chained.states), power.states, atol=1e-9)


# ---------------------------------------------------------------------- the AUV instance
def test_auv_power_coordinates_are_the_seeds_without_z3():
    x = sp.symbols("x1:7", real=True)
    T = AUV.power_transform
    assert T.map.xreplace(dict(zip(T.chained.states, x))) == sp.Matrix(
        [x[0], x[1], x[3], x[5], -x[2] + x[0] * x[1], -x[4] + x[0] * x[3]]  # seed eq. (4.37), six of them
    )
    assert AUV.power.state_names == ("y1", "y2", "y3", "y4", "z1", "z2")
    X, _, Z, _, THETA, PSI = AUV.states
    assert sp.simplify(AUV.map[5] - (-Z - X * sp.tan(THETA) / sp.cos(PSI))) == 0


@given(
    st.tuples(
        *[st.floats(-3, 3) for _ in range(3)],
        st.floats(-3.0, 3.0),
        st.floats(-1.4, 1.4),
        st.floats(-1.4, 1.4),
    ).map(np.array),
    st.lists(st.floats(-2, 2), min_size=4, max_size=4).map(np.array),
)
def test_auv_power_maps(q, v):
    assume(np.all(AUV.chained_transform.domain_margins(q) > 0.05))
    p = AUV.to_power(q)
    back = AUV.from_power(p)
    assert np.allclose(back[:3], q[:3], atol=1e-12)
    assert np.allclose((back[3:] - q[3:] + np.pi) % (2 * np.pi) - np.pi, 0, atol=1e-12)
    u = AUV.inputs_to_power(q, v)
    assert np.allclose(AUV.inputs_from_power(q, u), v, rtol=1e-12, atol=1e-12)
    # d/dt of the power coordinates along the AUV is the power field with u
    qdot = AUV.system.rhs(q, v)
    h = 1e-6
    difference = (AUV.to_power(q + h * qdot) - AUV.to_power(q - h * qdot)) / (2 * h)
    assert np.allclose(difference, AUV.power.rhs(p, u), rtol=1e-5, atol=1e-5)


def test_auv_power_errors():
    q = np.zeros((3, 6))
    q[1, 5] = np.pi / 2
    with pytest.raises(nh.SingularConfigurationError, match="row 1") as info:
        AUV.to_power(q)
    assert info.value.row == 1
    with pytest.raises(nh.SingularConfigurationError):
        AUV.check_domain([0, 0, 0, 0, 1.6, 0])
    with pytest.raises(ValueError, match="shape"):
        AUV.from_power(np.zeros(7))
    with pytest.raises(ValueError, match="shape"):
        TRANSFORMS[(2,)].to_power(np.zeros((2, 4)))
    with pytest.raises(ValueError, match="paired"):
        TRANSFORMS[(2,)].inputs_to_power(np.zeros((2, 3)), np.zeros((3, 2)))
    assert forms.auv_power() is AUV and "power" in repr(AUV) and "(2, 2, 1)" in repr(TRANSFORMS[(2, 2, 1)])
