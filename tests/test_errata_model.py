"""Errata of seed eq. (3.1)-(3.18) and §3.2: registered, checked live, each isolating one slip."""

from __future__ import annotations

import re

import numpy as np

import nonholonomic as nh
from nonholonomic.book.errata import chapter3_model as c3
from nonholonomic.core.numeric import compile_matrix

KEYS = tuple(e.key for e in nh.errata.table("chapter3_model"))


def test_entries_are_registered_once_with_valid_fields():
    registered = {e.key: e for e in nh.errata.all_errata()}
    assert len(set(KEYS)) == len(KEYS) == 7
    for entry in nh.errata.table("chapter3_model"):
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
    severity = {e.key: e.severity for e in nh.errata.table("chapter3_model")}
    assert severity["3.9-a-row"] == "typo"
    assert severity["3.2-r13"] == severity["3.15-singular-set"] == severity["3.18-A2"] == "incomplete"
    assert severity["3.15-nilpotent"] == severity["3.18-rank-condition"] == "wrong maths"
    assert severity["3.18-frozen-time"] == "wrong maths"


# ---------------------------------------------------------------------- each entry isolates one slip
Q, V = c3._states(), c3._inputs()
R = c3._elementary_rotations(Q)
ANGLES = nh.models.auv().states


def test_the_truth_rotation_is_scipys():
    """The elementary-rotation truth of (3.2) agrees with scipy's intrinsic z-y-x Euler angles."""
    from scipy.spatial.transform import Rotation

    expected = Rotation.from_euler("ZYX", Q[:, [5, 4, 3]]).as_matrix()
    np.testing.assert_allclose(R, expected, atol=1e-14)


def test_printed_rotation_entries_are_right():
    printed = compile_matrix(c3._rotation(True).xreplace({c3.UNPRINTED: 0}), ANGLES)(Q)
    mask = np.ones((3, 3), dtype=bool)
    mask[0, 2] = False  # r13, not printed
    np.testing.assert_allclose(printed[:, mask], R[:, mask], atol=1e-14)
    np.testing.assert_allclose(compile_matrix(c3._rotation(False), ANGLES)(Q), R, atol=1e-14)


def test_the_first_expanded_constraint_is_right_and_only_r13_is_wrong_in_the_second():
    sf, cf, st, ct, sp_, cp = (f(Q[:, k]) for k in (3, 4, 5) for f in (np.sin, np.cos))
    s_row = np.column_stack([cp * st * sf - sp_ * cf, sp_ * st * sf + cp * cf, ct * sf])
    np.testing.assert_allclose(s_row, R[:, :, 1], atol=1e-14)
    printed = compile_matrix(c3._constraint_row(True), ANGLES)(Q)[:, 0]
    repaired = compile_matrix(c3._constraint_row(False), ANGLES)(Q)[:, 0]
    np.testing.assert_allclose(repaired, R[:, :, 2], atol=1e-14)
    np.testing.assert_allclose(printed[:, 1:], R[:, 1:, 2], atol=1e-14)
    assert np.abs(printed[:, 0] - R[:, 0, 2]).max() > 0.1
    p_dot = nh.models.auv().rhs(Q, V)[:, :3]
    np.testing.assert_allclose(np.einsum("ki,ki->k", repaired, p_dot), 0.0, atol=1e-14)


def test_the_printed_A1_block_is_exact():
    """(3.18): the seed's A1 equals the library's; only A2 is missing."""
    points = np.hstack([Q, V])
    q_d, v_d = nh.linearization.reference_symbols(nh.models.auv())
    printed = compile_matrix(c3._linearization(True), (*q_d, *v_d))(points)
    whole = compile_matrix(c3._linearization(False), (*q_d, *v_d))(points)
    np.testing.assert_allclose(printed[:, :3], whole[:, :3], atol=1e-14)
    assert np.abs(whole[:, 3:, 3:]).max() > 0.1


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
