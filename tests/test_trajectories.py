"""Flat-output references: the chained reference satisfies the chained form, and x_d1' = 0 is refused."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic.control.trajectories import TIME, FlatReference, sinusoid
from nonholonomic.core.errors import InadmissibleReferenceError
from nonholonomic.sim.simulation import simulate


@given(st.floats(0.1, 2.0), st.floats(0.3, 6.0), st.floats(0.0, 10.0))
def test_sinusoid_reference_satisfies_the_chained_form(a, omega, t):
    ref = sinusoid(a=a, omega=omega)
    h = 1e-5
    x_minus, x_plus = ref.chained_states([t - h, t + h])
    xdot = (x_plus - x_minus) / (2 * h)
    x = ref.chained_states([t])[0]
    u = ref.chained_inputs([t])[0]
    chained = nh.forms.chained_form((2, 2, 1))
    np.testing.assert_allclose(xdot, chained.rhs(x, u), atol=1e-5 * (1 + a * omega**3))


def test_sinusoid_matches_seed_closed_forms():
    a, omega = 1.3, 2.0
    ref = sinusoid(a=a, omega=omega)
    t = np.linspace(0, 5, 11)
    x = ref.chained_states(t)
    u = ref.chained_inputs(t)
    np.testing.assert_allclose(x[:, 1], a * omega * np.cos(omega * t), atol=1e-12)  # (4.8)
    np.testing.assert_allclose(u[:, 1], -a * omega**2 * np.sin(omega * t), atol=1e-12)  # (4.9)
    np.testing.assert_allclose(u[:, [0, 2, 3]], np.c_[np.ones(11), np.zeros((11, 2))], atol=1e-12)


def test_parameters_are_arguments_not_recompiled():
    ref = sinusoid()
    ref.signals(0.3)
    compiled = ref._compiled
    ref.signals(0.3, parameters={"a": 2.0, "omega": 1.0})
    assert ref._compiled is compiled
    with pytest.raises(ValueError, match="no parameter"):
        ref.signals(0.3, parameters={"b": 1.0})


def test_callables_reference_equals_symbolic():
    a, omega = 0.8, 1.7
    symbolic = sinusoid(a=a, omega=omega)
    numeric = FlatReference.from_callables(
        [
            lambda t: (t, np.ones_like(t), np.zeros_like(t)),
            lambda t: (
                a * np.sin(omega * t),
                a * omega * np.cos(omega * t),
                -a * omega**2 * np.sin(omega * t),
            ),
            lambda t: (np.ones_like(t), np.zeros_like(t), np.zeros_like(t)),
            lambda t: (np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)),
        ]
    )
    t = np.linspace(0, 4, 17)
    np.testing.assert_allclose(numeric.signals(t), symbolic.signals(t), atol=1e-12)
    with pytest.raises(TypeError):
        FlatReference.from_callables([lambda t: (t, 1, 0)])


def test_open_loop_reference_inputs_reproduce_reference_states():
    """Driving the AUV with v_d(t) from q_d(0) reproduces q_d(t) (seed §4.2)."""
    ref = sinusoid(a=0.5, omega=1.0)
    auv = nh.models.auv()
    q0 = ref.original_states([0.0])[0]
    run = simulate(auv, q0, 6.0, lambda t, q: ref.original_inputs([t])[0], rtol=1e-10, atol=1e-12)
    qd = ref.original_states(run.time)
    assert run.completed
    assert np.abs(run.states - qd).max() < 1e-6


def test_stopping_reference_is_refused_with_the_time():
    ref = FlatReference(sp.sin(TIME), TIME, sp.Integer(0), sp.Integer(0), name="stopping")
    ref.check_horizon(1.5)
    with pytest.raises(InadmissibleReferenceError, match=r"t = 1\.57"):
        ref.check_horizon(3.0)
    with pytest.raises(ValueError, match="positive"):
        ref.check_horizon(0.0)


def test_bad_references_raise():
    with pytest.raises(ValueError, match="neither t nor parameters"):
        FlatReference(TIME, sp.Symbol("w") * TIME, sp.Integer(0), sp.Integer(0))
    with pytest.raises(ValueError, match="finite"):
        sinusoid(a=np.inf)
