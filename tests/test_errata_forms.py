"""Errata of seed eq. (3.19)-(3.25) and (4.34)-(4.38): registered, checked live, each isolating one slip."""

from __future__ import annotations

import re

import numpy as np

import nonholonomic as nh
from nonholonomic import forms
from nonholonomic.book.errata import chapter3_forms as c3

KEYS = c3.KEYS


def test_entries_are_registered_once_with_valid_fields():
    registered = {e.key: e for e in nh.errata.all_errata()}
    assert len(set(KEYS)) == len(KEYS) == 13
    for entry in c3.ENTRIES:
        assert registered[entry.key] is entry
        assert entry.severity in nh.errata.SEVERITIES
        assert entry.seed and entry.correct and entry.explanation and entry.how_checked
        numbers = [tuple(map(int, n.split("."))) for n in re.findall(r"\d+\.\d+", entry.equation)]
        assert all((3, 19) <= n <= (3, 25) or (4, 34) <= n <= (4, 38) for n in numbers), entry.equation


def test_severities():
    severity = {e.key: e.severity for e in c3.ENTRIES}
    assert severity["3.22-alpha0"] == severity["4.36-dot"] == "typo"
    assert severity["3.19-gamma"] == severity["3.25-domain"] == "incomplete"
    assert severity["3.25-u3"] == severity["4.37-z3"] == "wrong maths"


# ---------------------------------------------------------------------- what the seed gets right
T = forms.auv_chained()
Q, V = c3._states(), c3._inputs()


def test_the_measured_truth_agrees_with_the_library():
    assert np.allclose(c3._true_u(Q, V), T.inputs_to_chained(Q, V), atol=1e-7)


def test_seed_u1_u2_and_inverse_wy_wz_are_right():
    sf, cf, _, ct, _, cp = c3._trig(Q)
    u = T.inputs_to_chained(Q, V)
    assert np.allclose(cp * ct * V[:, 0], u[:, 0])  # u1 of (3.25)
    u2 = sf / (cp**2 * ct) * V[:, 2] + cf / (cp**2 * ct) * V[:, 3]  # sec^2 psi sin phi sec theta v3 + ...
    assert np.allclose(u2, u[:, 1])
    v3, v4 = c3._seed_v3_v4(Q, u)
    assert np.allclose(v3, V[:, 2]) and np.allclose(v4, V[:, 3])
    assert np.allclose(c3._seed_denominator(Q), T.domain_margins(Q)[:, 2])  # 1 + trace R


def test_fixing_both_v2_slips_gives_the_library_inverse():
    """Each v2 entry isolates one discrepancy: with both fixed the seed's v2 is the library's."""
    u = T.inputs_to_chained(Q, V)
    fixed = c3._seed_v2(Q, u, denominator="correct", r13="correct")
    assert np.allclose(fixed, V, atol=1e-10)
    for variant in ({"denominator": "seed", "r13": "correct"}, {"denominator": "correct", "r13": "seed"}):
        assert not np.allclose(c3._seed_v2(Q, u, **variant), V, atol=1e-3)
