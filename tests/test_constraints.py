"""From Pfaffian constraints to kinematic models: null spaces and malformed input."""

from __future__ import annotations

import pytest
import sympy as sp

import nonholonomic as nh
from nonholonomic.core.constraints import (
    constraint_residual,
    from_constraints,
    input_change,
    null_space_basis,
)
from nonholonomic.core.symbolic import is_zero


@pytest.mark.parametrize("name", ["unicycle", "car", "auv"])
def test_null_space_basis_spans_the_model_distribution(models, name):
    system = models[name]
    basis = null_space_basis(system.constraints)
    assert len(basis) == system.m
    N = sp.Matrix.hstack(*basis)
    assert constraint_residual(system.constraints, N) == sp.zeros(system.n - system.m, system.m)
    # the physical fields are an invertible recombination of the null-space basis
    T = input_change(N, system.G)
    assert not is_zero(T.det())


def test_null_space_basis_has_no_denominators(car):
    for v in null_space_basis(car.constraints):
        assert all(not nh.symbolic.denominator_factors(sp.Matrix([e])) for e in v)


def test_from_constraints_computes_a_model():
    x, y, th = sp.symbols("x y theta")
    system = from_constraints(sp.Matrix([[sp.sin(th), -sp.cos(th), 0]]), (x, y, th))
    assert system.G == sp.Matrix([[sp.cos(th), 0], [sp.sin(th), 0], [0, 1]])
    assert nh.controllability.accessibility(system).growth_vector == (2, 3)


X, Y, TH = sp.symbols("x y theta")
C_UNI = sp.Matrix([[sp.sin(TH), -sp.cos(TH), 0]])


@pytest.mark.parametrize(
    ("C", "kwargs", "match"),
    [
        (sp.Matrix([[sp.sin(TH), -sp.cos(TH), 0], [2 * sp.sin(TH), -2 * sp.cos(TH), 0]]), {}, "dependent"),
        (sp.Matrix([[1, 0]]), {}, "columns"),
        (C_UNI, {"basis": [[sp.cos(TH), sp.sin(TH), 0]]}, "not square"),
        (
            C_UNI,
            {"basis": [[sp.cos(TH), sp.sin(TH), 0], [2 * sp.cos(TH), 2 * sp.sin(TH), 0]]},
            "rank-deficient",
        ),
        (C_UNI, {"basis": [[1, 0, 0], [0, 0, 1]]}, "violated"),
    ],
)
def test_malformed_constraints_raise(C, kwargs, match):
    with pytest.raises(ValueError, match=match):
        from_constraints(C, (X, Y, TH), **kwargs)


def test_input_change_rejects_other_distributions():
    G1 = sp.Matrix([[sp.cos(TH), 0], [sp.sin(TH), 0], [0, 1]])
    G2 = sp.Matrix([[1, 0], [0, 1], [0, 0]])
    with pytest.raises(ValueError, match="span"):
        input_change(G1, G2)
