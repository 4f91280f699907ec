"""DriftlessSystem: numeric right-hand side, batches, linearization, errors for malformed input."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st
from strategies import inputs_for, states_for

import nonholonomic as nh
from nonholonomic import DriftlessSystem, SingularConfigurationError

MODELS = {
    "unicycle": nh.models.unicycle(),
    "car": nh.models.kinematic_car(wheelbase=1.5),
    "auv": nh.models.auv(),
}


def symbolic_rhs(system, q, v):
    """Evaluate G(q) v by substituting into the sympy fields (the reference, slow path)."""
    subs = {**dict(zip(system.states, q)), **system.parameters}
    G = np.array(system.G.subs(subs).evalf(), dtype=float)
    return G @ v


@pytest.mark.parametrize("name", list(MODELS))
def test_numeric_rhs_equals_symbolic_fields(name):
    system = MODELS[name]

    @given(states_for(system), inputs_for(system))
    def check(q, v):
        np.testing.assert_allclose(system.rhs(q, v), symbolic_rhs(system, q, v), rtol=1e-12, atol=1e-12)

    check()


@pytest.mark.parametrize("name", list(MODELS))
def test_batch_evaluation_equals_loop(name):
    system = MODELS[name]

    @given(st.lists(st.tuples(states_for(system), inputs_for(system)), min_size=1, max_size=12))
    def check(pairs):
        Q = np.array([q for q, _ in pairs])
        V = np.array([v for _, v in pairs])
        batch = system.rhs(Q, V)
        loop = np.array([system.rhs(q, v) for q, v in pairs])
        assert batch.shape == (len(pairs), system.n)
        # one state takes a scalar fast path: the two agree to the last bits of round-off
        np.testing.assert_allclose(batch, loop, rtol=1e-14, atol=1e-15)
        A, B = system.linearize(Q, V)
        for k, (q, v) in enumerate(pairs):
            Ak, Bk = system.linearize(q, v)
            np.testing.assert_allclose(A[k], Ak, rtol=1e-14, atol=1e-15)
            np.testing.assert_allclose(B[k], Bk, rtol=1e-14, atol=1e-15)

    check()


@pytest.mark.parametrize("name", list(MODELS))
def test_linearization_matches_finite_differences(name):
    system = MODELS[name]

    @given(states_for(system, margin=0.2), inputs_for(system))
    def check(q, v):
        A, B = system.linearize(q, v)
        h = 1e-6
        columns = [(system.rhs(q + h * e, v) - system.rhs(q - h * e, v)) / (2 * h) for e in np.eye(system.n)]
        np.testing.assert_allclose(A, np.array(columns).T, atol=1e-6 * (1 + np.abs(A).max()))
        np.testing.assert_allclose(B, system.G_numeric(q), atol=0)

    check()


def test_linearization_at_equilibrium_has_zero_drift(auv):
    A, B = auv.linearize(np.zeros(6), np.zeros(4))
    assert np.all(A == 0)
    assert np.linalg.matrix_rank(B) == 4


@pytest.mark.parametrize("name", list(MODELS))
def test_to_nlsys_dynamics_agree(name):
    system = MODELS[name]
    sys = system.to_nlsys()
    assert sys.nstates == system.n and sys.ninputs == system.m
    assert list(sys.input_labels) == list(system.inputs)
    q = system.sample_states(np.random.default_rng(1), 1)[0]
    v = np.linspace(-1, 1, system.m)
    np.testing.assert_allclose(sys.dynamics(0.0, q, v), system.rhs(q, v))


def test_singular_configuration_single_and_batch(car, auv):
    with pytest.raises(SingularConfigurationError) as info:
        auv.rhs([0, 0, 0, 0.1, np.pi / 2, 0.2], [1, 0, 0, 0])
    assert info.value.states == ("theta",)
    assert "cos(theta)" in info.value.reason
    assert info.value.row is None
    batch = np.zeros((5, 6))
    batch[3, 4] = -np.pi / 2 + 1e-9
    with pytest.raises(SingularConfigurationError, match="row 3") as info:
        auv.G_numeric(batch)
    assert info.value.row == 3
    with pytest.raises(SingularConfigurationError, match="cos\\(phi\\)"):
        car.rhs([0, 0, 0, np.pi / 2], [1, 0])
    # just outside the tolerance is still evaluated, and finite
    assert np.all(np.isfinite(auv.rhs([0, 0, 0, 0, np.pi / 2 - 1e-3, 0], [1, 1, 1, 1])))


def test_non_finite_and_misshaped_states_are_refused(unicycle):
    with pytest.raises(ValueError, match="non-finite"):
        unicycle.rhs([0, np.nan, 0], [1, 0])
    with pytest.raises(ValueError, match="3 entries"):
        unicycle.rhs([0, 0], [1, 0])
    with pytest.raises(ValueError, match="2 entries"):
        unicycle.rhs([0, 0, 0], [1, 0, 0])


X, Y, TH = sp.symbols("x y theta")


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"states": ("x", Y, TH), "fields": [[1, 0, 0]]}, TypeError, "sympy Symbols"),
        ({"states": (X, X, TH), "fields": [[1, 0, 0]]}, ValueError, "distinct"),
        ({"states": (), "fields": [[1]]}, ValueError, "at least one state"),
        ({"states": (X, Y, TH), "fields": []}, ValueError, "at least one input"),
        ({"states": (X, Y, TH), "fields": [[1, 0]]}, ValueError, "shape"),
        ({"states": (X, Y, TH), "fields": [sp.Matrix([[1, 0, 0]])]}, ValueError, "row"),
        ({"states": (X, Y, TH), "fields": [[sp.Symbol("w"), 0, 0]]}, ValueError, "neither states"),
        ({"states": (X, Y, TH), "fields": [[1, 0, 0], [2, 0, 0]]}, ValueError, "linearly dependent"),
        (
            {"states": (X, Y), "fields": [[1, 0], [0, 1], [1, 1]]},
            ValueError,
            "cannot be linearly independent",
        ),
        ({"states": (X, Y, TH), "fields": [[1, 0, 0]], "inputs": ("a", "b")}, ValueError, "input names"),
        (
            {"states": (X, Y, TH), "fields": [[1, 0, 0]], "constraints": sp.Matrix([[1, 0, 0]])},
            ValueError,
            "violated",
        ),
        (
            {"states": (X, Y, TH), "fields": [[1, 0, 0]], "constraints": sp.Matrix([[0, 1]])},
            ValueError,
            "columns",
        ),
        ({"states": (X, Y, TH), "fields": [[1, 0, 0]], "parameters": {"l": 1.0}}, TypeError, "Symbols"),
        ({"states": (X, Y, TH), "fields": [[1, 0, 0]], "units": {"q": "m"}}, ValueError, "unknown"),
        ({"states": (X, Y, TH), "fields": sp.eye(3)}, TypeError, "from_matrix"),
    ],
)
def test_malformed_systems_raise_clear_errors(kwargs, error, match):
    kwargs = dict(kwargs)
    states = kwargs.pop("states")
    fields = kwargs.pop("fields")
    with pytest.raises(error, match=match):
        DriftlessSystem(states, fields, **kwargs)


def test_parameters_that_make_fields_undefined_are_refused():
    L = sp.Symbol("l")
    with pytest.raises(ValueError, match="parameters make the fields undefined"):
        DriftlessSystem((X, TH), [[1, 1 / L]], parameters={L: 0.0})
    with pytest.raises(ValueError, match="wheelbase must be positive"):
        nh.models.kinematic_car(wheelbase=0.0)


def test_parameters_can_be_overridden_per_call(car):
    q = np.array([0.0, 0.0, 0.0, 0.4])
    slow = car.rhs(q, [1.0, 0.0], parameters={"l": 3.0})
    assert slow[2] == pytest.approx(np.tan(0.4) / 3.0)
    with pytest.raises(ValueError, match="no parameter"):
        car.rhs(q, [1.0, 0.0], parameters={"wheelbase": 3.0})


def test_from_matrix_and_latex(unicycle):
    again = DriftlessSystem.from_matrix(unicycle.states, unicycle.G)
    assert again.G == unicycle.G
    assert again.inputs == ("v1", "v2")
    assert r"\dot{x}" in unicycle._repr_latex_()
    assert unicycle.label("theta") == "theta [rad]"
