"""Errata of seed eq. (1.1) and chapter 2: registered once, checked live, and the facts behind them."""

from __future__ import annotations

import re

import numpy as np
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic import controllers
from nonholonomic.book.errata import chapter2 as c2

KEYS = tuple(e.key for e in nh.errata.table("chapter2"))


def test_entries_are_registered_once_with_valid_fields():
    registered = {e.key: e for e in nh.errata.all_errata()}
    assert len(set(KEYS)) == len(KEYS) == 6
    for entry in nh.errata.table("chapter2"):
        assert registered[entry.key] is entry
        assert entry.severity in nh.errata.SEVERITIES
        assert entry.seed and entry.correct and entry.explanation and entry.how_checked
        numbers = [tuple(map(int, n.split("."))) for n in re.findall(r"\d+\.\d+", entry.equation)]
        assert numbers and all(n == (1, 1) or n[0] == 2 for n in numbers), entry.equation


def test_severities_and_order():
    severity = {e.key: e.severity for e in nh.errata.table("chapter2")}
    assert severity["1.1-linear"] == severity["2.3-shape"] == severity["2.15-compensator"] == "typo"
    assert severity["2.2-nullspace-dim"] == "wrong maths"
    assert severity["2.19-singular"] == severity["2.5-chow-necessity"] == "incomplete"
    ordered = [e.key for e in nh.errata.all_errata() if e.key in KEYS]
    assert ordered == list(KEYS)  # seed order: (1.1), §2.2, (2.3), §2.5, (2.15), (2.19)


# ---------------------------------------------------------------------- the facts, as properties
UNI, CAR = nh.models.unicycle(), nh.models.kinematic_car()
angle = st.floats(-3.0, 3.0, allow_nan=False)
steer = st.floats(-1.3, 1.3, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(theta=angle, v=st.lists(st.floats(-2, 2), min_size=2, max_size=2), a=st.floats(-3, 3))
def test_unicycle_is_linear_in_v_and_g1_has_unit_norm(theta, v, a):
    q = np.array([0.3, -0.2, theta])
    assert np.allclose(UNI.rhs(q, a * np.array(v)), a * UNI.rhs(q, v), atol=1e-12)
    # g1 has unit norm at every q, so it cannot be linear in q (a linear field scales with q)
    assert np.isclose(np.linalg.norm(UNI.field_function(0)(q)), 1.0)


@settings(max_examples=40, deadline=None)
@given(theta=angle, phi=steer, length=st.floats(0.2, 5.0))
def test_car_null_space_has_dimension_n_minus_k(theta, phi, length):
    q = np.array([0.0, 0.0, theta, phi])
    C = CAR.constraints_numeric(q, parameters={"l": length})
    G = CAR.G_numeric(q, parameters={"l": length})
    assert C.shape == (2, 4)
    assert np.linalg.matrix_rank(C) == 2 and 4 - np.linalg.matrix_rank(C) == 2 != 4 - 1
    assert np.allclose(C @ G, 0, atol=1e-12)


@settings(max_examples=20, deadline=None)
@given(eps=st.floats(1e-5, 1e-2), sign=st.sampled_from([-1.0, 1.0]))
def test_car_g1_blows_up_at_both_poles(eps, sign):
    q = np.array([0.0, 0.0, 0.0, sign * (np.pi / 2 - eps)])
    theta_rate = CAR.field_function(0)(q)[2]
    assert abs(theta_rate) > 0.5 / eps and np.sign(theta_rate) == sign


def test_counterexample_brackets_vanish_on_the_axis_but_not_off_it():
    system = c2._flat_system()
    q1, _ = system.states
    g1, g2 = system.fields
    for k in range(4):
        component = nh.lie.ad(g1, g2, system.states, k)[1]
        assert sp.limit(component, q1, 0) == 0
        assert sp.limit(component, q1, 0, "-") == 0
    assert nh.controllability.rank_at(system, [0.5, 0.0]) == 2


def test_seed_static_reading_of_the_compensator_cannot_decouple():
    H = controllers.DynamicExtension.static_decoupling_matrix()
    D = controllers.DynamicExtension.decoupling_matrix()
    assert H.rank() == 2 < H.shape[0] == 4
    zeta1 = sp.Symbol("zeta1", real=True)
    assert D.shape == (4, 4) and sp.simplify(D.det() - zeta1**2) == 0
