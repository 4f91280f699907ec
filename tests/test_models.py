"""The book's models satisfy their Pfaffian constraints and are undefined exactly where expected."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from strategies import inputs_for, states_for

import nonholonomic as nh
from nonholonomic.core.constraints import constraint_residual
from nonholonomic.core.numeric import compile_matrix

MODELS = {
    "unicycle": nh.models.unicycle(),
    "car": nh.models.kinematic_car(wheelbase=0.8),
    "auv": nh.models.auv(),
}


@pytest.mark.parametrize("name", list(MODELS))
def test_constraints_annihilate_fields_symbolically(name):
    system = MODELS[name]
    assert system.constraints is not None
    assert constraint_residual(system.constraints, system.G) == sp.zeros(
        system.constraints.shape[0], system.m
    )
    assert system.constraints.shape == (system.n - system.m, system.n)


@pytest.mark.parametrize("name", list(MODELS))
def test_velocities_satisfy_constraints_numerically(name):
    system = MODELS[name]
    C = compile_matrix(system.constraints, system.arguments)

    @given(states_for(system), inputs_for(system))
    def check(q, v):
        qdot = system.rhs(q, v)
        residual = C(system.numerics.arguments(q)) @ qdot
        assert np.abs(residual).max() < 1e-12 * (1 + np.abs(qdot).max())

    check()


def test_where_each_model_is_undefined(unicycle, car, auv):
    assert unicycle.singularities == ()
    (s_car,) = car.singularities
    assert sp.simplify(s_car.expression - sp.cos(car.states[3])) == 0
    assert s_car.states == ("phi",)
    (s_auv,) = auv.singularities
    assert sp.simplify(s_auv.expression - sp.cos(auv.states[4])) == 0
    assert s_auv.states == ("theta",)


def test_models_match_the_seed_equations(unicycle, car, auv):
    """The fields agree with seed eq. (2.17), (2.19) and (3.12) (those equations are right)."""
    th = unicycle.states[2]
    assert unicycle.G == sp.Matrix([[sp.cos(th), 0], [sp.sin(th), 0], [0, 1]])
    _, _, th, ph = car.states
    (l,) = car.parameters
    assert car.fields[0] == sp.Matrix([sp.cos(th), sp.sin(th), sp.tan(ph) / l, 0])
    _, _, _, phi, theta, psi = auv.states
    seed_G = sp.Matrix(
        [
            [sp.cos(theta) * sp.cos(psi), 0, 0, 0],
            [sp.cos(theta) * sp.sin(psi), 0, 0, 0],
            [-sp.sin(theta), 0, 0, 0],
            [0, 1, sp.sin(phi) * sp.tan(theta), sp.cos(phi) * sp.tan(theta)],
            [0, 0, sp.cos(phi), -sp.sin(phi)],
            [0, 0, sp.sin(phi) / sp.cos(theta), sp.cos(phi) / sp.cos(theta)],
        ]
    )
    assert (auv.G - seed_G).applyfunc(sp.simplify) == sp.zeros(6, 4)


def test_rotation_is_a_rotation():
    R = nh.models.rotation_matrix()
    assert (R * R.T).applyfunc(nh.symbolic.trig_reduce) == sp.eye(3)
    assert nh.symbolic.trig_reduce(R.det()) == 1


def test_auv_body_velocity_is_forward_only(auv):
    """R^T p' = (v, 0, 0): the body frame sees no sideways or vertical velocity."""
    R = compile_matrix(nh.models.rotation_matrix(), auv.states[3:])
    rng = np.random.default_rng(3)
    q = auv.sample_states(rng, 20)
    v = rng.normal(size=(20, 4))
    body = np.einsum("nji,nj->ni", R(q[:, 3:]), auv.rhs(q, v)[:, :3])
    np.testing.assert_allclose(body, np.c_[v[:, 0], np.zeros((20, 2))], atol=1e-12)
