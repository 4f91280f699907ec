"""Errata of seed eq. (3.1)-(3.18) and §3.2: registered, checked live, each isolating one slip."""

from __future__ import annotations

import re

import numpy as np

import nonholonomic as nh
from nonholonomic.book.errata import chapter3_model as c3

KEYS = c3.KEYS


def test_entries_are_registered_once_with_valid_fields():
    registered = {e.key: e for e in nh.errata.all_errata()}
    assert len(set(KEYS)) == len(KEYS) == 7
    for entry in c3.ENTRIES:
        assert registered[entry.key] is entry
        assert entry.severity in nh.errata.SEVERITIES
        assert entry.seed and entry.correct and entry.explanation and entry.how_checked
        numbers = [tuple(map(int, n.split("."))) for n in re.findall(r"\d+\.\d+", entry.equation)]
        assert numbers and all((3, 1) <= n <= (3, 18) for n in numbers), entry.equation


def test_entries_come_in_the_order_of_the_seed():
    ours = [e for e in nh.errata.all_errata() if e.key in KEYS]
    numbers = [tuple(map(int, re.findall(r"\d+\.\d+", e.equation)[0].split("."))) for e in ours]
    assert len(ours) == len(KEYS) and numbers == sorted(numbers)


def test_severities():
    severity = {e.key: e.severity for e in c3.ENTRIES}
    assert severity["3.9-a-row"] == "typo"
    assert severity["3.2-r13"] == severity["3.15-singular-set"] == severity["3.18-A2"] == "incomplete"
    assert severity["3.15-nilpotent"] == severity["3.18-rank-condition"] == "wrong maths"
    assert severity["3.18-frozen-time"] == "wrong maths"


# ---------------------------------------------------------------------- each entry isolates one slip
Q, V = c3._states(), c3._inputs()
R = c3._rotation()(Q[:, 3:])


def test_printed_rotation_entries_are_right():
    index = {f"r{i + 1}{j + 1}": (i, j) for i in range(3) for j in range(3)}
    for name, values in c3.seed_rotation_entries(Q).items():
        np.testing.assert_allclose(values, R[:, index[name][0], index[name][1]], atol=1e-14)


def test_the_first_expanded_constraint_is_right_and_only_r13_is_wrong_in_the_second():
    sf, cf, st, ct, sp_, cp = c3._trig(Q)
    s_row = np.column_stack([cp * st * sf - sp_ * cf, sp_ * st * sf + cp * cf, ct * sf])
    np.testing.assert_allclose(s_row, R[:, :, 1], atol=1e-14)
    repaired = np.column_stack([cp * st * cf + sp_ * sf, sp_ * st * cf - cp * sf, ct * cf])
    np.testing.assert_allclose(repaired, R[:, :, 2], atol=1e-14)
    p_dot = nh.models.auv().rhs(Q, V)[:, :3]
    np.testing.assert_allclose(np.einsum("ki,ki->k", repaired, p_dot), 0.0, atol=1e-14)


def test_the_seed_condition_is_sufficient_where_it_holds_but_not_necessary():
    vehicle = nh.models.auv()
    q = np.array([0.0, 0.0, 0.0, 0.2, 0.3, -0.4])
    # v_d1 = v_d3 = v_d4 != 0 (the seed's condition) gives rank 6, like any v_d1 != 0
    for v in ([0.8, 0.1, 0.8, 0.8], [0.8, 0.1, 0.0, -2.0]):
        assert nh.controllability.kalman_rank(*vehicle.linearize(q, v)) == 6


def test_frozen_time_reference_is_at_rest_and_rotating():
    ltv = c3._rotating_reference((0.0, 0.5, 0.0, 0.5))
    positions = np.array([ltv.q_ref(t)[:3] for t in np.linspace(0.0, 3.0, 7)])
    np.testing.assert_allclose(positions, positions[:1].repeat(7, axis=0), atol=1e-12)
    headings = np.array([ltv.q_ref(t)[3:] for t in (0.0, 3.0)])
    assert np.abs(headings[1] - headings[0]).max() > 0.5
