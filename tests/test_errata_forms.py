"""Errata of seed eq. (3.19)-(3.25) and (4.34)-(4.38): registered, checked live, each isolating one slip."""

from __future__ import annotations

import re

import numpy as np
import sympy as sp

import nonholonomic as nh
from nonholonomic import forms
from nonholonomic.book.errata import chapter3_forms as c3
from nonholonomic.book.errata.checks import equation
from nonholonomic.core.numeric import compile_matrix

KEYS = tuple(e.key for e in nh.errata.table("chapter3_forms"))


def test_entries_are_registered_once_with_valid_fields():
    registered = {e.key: e for e in nh.errata.all_errata()}
    assert len(set(KEYS)) == len(KEYS) == 13
    for entry in nh.errata.table("chapter3_forms"):
        assert registered[entry.key] is entry
        assert entry.severity in nh.errata.SEVERITIES
        assert entry.seed and entry.correct and entry.explanation and entry.how_checked
        numbers = [tuple(map(int, n.split("."))) for n in re.findall(r"\d+\.\d+", entry.equation)]
        assert all((3, 19) <= n <= (3, 25) or (4, 34) <= n <= (4, 38) for n in numbers), entry.equation


def test_severities():
    severity = {e.key: e.severity for e in nh.errata.table("chapter3_forms")}
    assert severity["3.22-alpha0"] == severity["4.36-dot"] == "typo"
    assert severity["3.19-gamma"] == severity["3.25-domain"] == "incomplete"
    assert severity["3.25-u3"] == severity["4.37-z3"] == "wrong maths"


# ---------------------------------------------------------------------- what the seed gets right
T = forms.auv_chained()
Q, V = c3._states(), c3._inputs()


def test_the_measured_truth_agrees_with_the_library():
    assert np.allclose(c3._true_u(Q, V), T.inputs_to_chained(Q, V), atol=1e-7)


def _at(expression, values, symbols):
    """A sympy expression of the chapter's formulas evaluated at rows of values."""
    return compile_matrix(sp.Matrix([expression]), symbols)(values)[:, 0, 0]


STATE_INPUT = (*T.states, *c3.V)
STATE_CHAINED = (*T.states, *c3.U)


def test_seed_u1_u2_and_inverse_wy_wz_are_right():
    sf, cf, _, ct, _, cp = (np.sin(Q[:, 3]), np.cos(Q[:, 3]), None, np.cos(Q[:, 4]), None, np.cos(Q[:, 5]))
    u = T.inputs_to_chained(Q, V)
    assert np.allclose(cp * ct * V[:, 0], u[:, 0])  # u1 of (3.25)
    u2 = sf / (cp**2 * ct) * V[:, 2] + cf / (cp**2 * ct) * V[:, 3]  # sec^2 psi sin phi sec theta v3 + ...
    assert np.allclose(u2, u[:, 1])
    for symbol, column in zip(c3.V[2:], (2, 3)):
        assert np.allclose(_at(c3._inverse_wy_wz()[symbol], np.hstack([Q, u]), STATE_CHAINED), V[:, column])
    assert np.allclose(_at(c3._denominator(), Q, T.states), T.domain_margins(Q)[:, 2])  # 1 + trace R


def test_the_corrected_forms_are_the_library_maps():
    """The corrected u3, u4, omega_x (as the table shows them) are the library's beta and its inverse."""
    v = sp.Matrix(c3.V)
    assert sp.simplify(c3._u3(False) - (T.beta * v)[2]) == 0
    assert sp.simplify(c3._u4(False) - (T.beta * v)[3]) == 0
    u = T.inputs_to_chained(Q, V)
    fixed = _at(
        c3._omega_x(denominator=False, r13=False).xreplace(c3._inverse_wy_wz()),
        np.hstack([Q, u]),
        STATE_CHAINED,
    )
    assert np.allclose(fixed, V[:, 1], atol=1e-10)
    for variant in ({"denominator": True, "r13": False}, {"denominator": False, "r13": True}):
        slipped = _at(c3._omega_x(**variant).xreplace(c3._inverse_wy_wz()), np.hstack([Q, u]), STATE_CHAINED)
        assert not np.allclose(slipped, V[:, 1], atol=1e-3)


def test_the_shown_latex_is_generated_from_the_checked_expressions():
    shown = {e.key: e for e in nh.errata.table("chapter3_forms")}
    assert shown["3.25-u3"].seed == equation("u_3", c3._u3(True))
    assert shown["3.25-u4"].correct == equation("u_4", c3._u4(False))
    assert shown["3.25-v2-r13"].seed != shown["3.25-v2-r13"].correct
