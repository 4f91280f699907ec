"""The errata's generic checkers: each confirms a real slip and, given a right "seed", reports no erratum."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic.book.errata import checks

x, y = sp.symbols("x y", real=True)


def _sample():
    p = np.random.default_rng(7).uniform(-2, 2, (16, 2))
    return p, np.sin(p[:, 0] + p[:, 1])  # the truth, computed without sympy


ADDITION = sp.sin(x) * sp.cos(y) + sp.cos(x) * sp.sin(y)  # sin(x + y), another form


def test_formula_confirms_a_wrong_seed_and_rejects_a_right_one():
    wrong = sp.sin(x) * sp.cos(y) - sp.cos(x) * sp.sin(y)  # a sign slip
    assert checks.formula((x, y), wrong, ADDITION, _sample, "sin(x + y)")().passed
    result = checks.formula((x, y), sp.sin(x + y), ADDITION, _sample, "sin(x + y)")()
    assert result.seed_holds and result.correct_holds and not result.passed
    wrong_both = checks.formula((x, y), wrong, wrong, _sample, "sin(x + y)")()
    assert not wrong_both.correct_holds and not wrong_both.passed


def test_formula_takes_matrices_and_refuses_numpy_versions():
    def sample():
        p, _ = _sample()
        return p, np.stack([np.sin(p[:, 0]), np.cos(p[:, 1])], axis=1)

    seed, correct = sp.Matrix([sp.sin(x), sp.sin(y)]), sp.Matrix([sp.sin(x), sp.cos(y)])
    assert checks.formula((x, y), seed, correct, sample, "column")().passed
    with pytest.raises(TypeError):
        checks.formula((x, y), lambda p: p[:, 0], correct, sample, "column")  # the seed typed as numpy
    with pytest.raises(ValueError):
        checks.formula((x, y), sp.Matrix([x]), correct, sample, "column")


def test_identity_confirms_a_wrong_seed_and_rejects_a_right_one():
    truth = sp.sin(2 * x)
    assert checks.identity(2 * sp.sin(x), 2 * sp.sin(x) * sp.cos(x), truth, "sin 2x")().passed
    right = checks.identity(2 * sp.sin(x) * sp.cos(x), sp.sin(2 * x), truth, "sin 2x")()
    assert right.seed_holds and not right.passed


def test_rank_confirms_a_wrong_seed_and_rejects_a_right_one():
    singular, regular = sp.Matrix([[x, y], [2 * x, 2 * y]]), sp.Matrix([[1, x], [0, 1]])
    assert checks.rank(singular, regular, "M")().passed
    assert not checks.rank(regular, regular, "M")().passed
    # systems: accessibility rank; the unicycle is full, one of its fields alone is not
    unicycle = nh.models.unicycle()
    one_field = nh.DriftlessSystem(unicycle.states, unicycle.fields[:1], name="g1 only")
    assert checks.rank(one_field, unicycle, "unicycle")().passed
    assert not checks.rank(unicycle, unicycle, "unicycle")().passed
    # a matrix of more rows than columns is never full (seven functions of six states are no coordinates)
    assert not checks.rank(sp.ones(3, 2), regular, "M")().seed_holds


def test_simulation_confirms_a_wrong_seed_and_rejects_a_right_one():
    def run(error, completed=True):
        return lambda: SimpleNamespace(completed=completed, error=error)

    def error(r):
        return r.error

    assert checks.simulation(run(0.5), run(1e-9), error, "e")().passed
    assert not checks.simulation(run(1e-9), run(1e-9), error, "e")().passed
    stopped = checks.simulation(run(1e-9, completed=False), run(1e-9), error, "e")()
    assert not stopped.seed_holds and stopped.passed  # a run that stops early never holds


def test_a_real_erratum_fails_when_its_seed_is_replaced_by_the_correct_version():
    """The tables use the same checkers: (3.25) u3 with the corrected formula as seed is no erratum."""
    from nonholonomic.book.errata import chapter3_forms as c3

    assert c3._forward(c3._u3, 2)().passed
    as_if_right = checks.formula(
        (*checks.auv_chained().states, *c3.V),
        c3._u3(False),
        c3._u3(False),
        lambda: c3._forward_sample(2),
        "u3",
        kind="differenced",
    )
    assert not as_if_right().passed


@given(st.floats(0, 1e-3, allow_nan=False))
def test_one_tolerance_policy(value):
    """holds() is the policy: below the level of its kind, never for NaN; the levels are ordered."""
    for kind, level in checks.TOLERANCES.items():
        assert checks.tolerance(kind) == level
        assert checks.holds(value, kind) == (value < level)
    assert checks.tolerance("exact") < checks.tolerance("differenced") < checks.tolerance("significant")
    assert not checks.holds(float("nan"))
    with pytest.raises(ValueError):
        checks.tolerance("loose")


def test_no_chapter_writes_its_own_tolerance():
    """The chapters decide with holds()/tolerance(): no tolerance literal compares a residual there."""
    import inspect
    import re

    from nonholonomic.book import errata

    for chapter in errata.CHAPTERS:
        source = inspect.getsource(__import__(f"nonholonomic.book.errata.{chapter}", fromlist=["x"]))
        assert not re.search(r"[<>]=? *1e-\d", source), chapter
        assert "EXACT" not in source and "DIFFERENCED" not in source, chapter


def test_nothing_is_registered_on_import():
    """Importing the chapters builds no table (in a fresh interpreter): errata.table() builds it on demand."""
    import subprocess
    import sys

    code = (
        "import nonholonomic.book.errata as errata, nonholonomic.book.errata.chapter2 as c\n"
        "assert isinstance(c.TABLE[0], dict) and errata._built.cache_info().currsize == 0\n"
        "assert {e.key for e in errata.table('chapter2')} <= {e.key for e in errata.all_errata()}\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_every_bespoke_check_says_why_and_no_generic_one_does():
    """A row whose check is not built by the generic checkers carries a one-line reason; others none."""
    from nonholonomic.book import errata

    bespoke = 0
    for chapter in errata.CHAPTERS:
        for row in __import__(f"nonholonomic.book.errata.{chapter}", fromlist=["x"]).TABLE:
            generic = row["check"].__module__ == checks.__name__
            reason = row.get("bespoke", "")
            assert generic != bool(reason) and "\n" not in reason, row["key"]
            bespoke += not generic
    assert bespoke <= 20, f"expected at most 20 bespoke checks; {bespoke}"
    with pytest.raises(ValueError, match="bespoke reason"):
        errata._erratum({**errata.chapter2.TABLE[0], "bespoke": ""})
    with pytest.raises(ValueError, match="no bespoke reason"):
        errata._erratum({**errata.chapter3_forms.TABLE[1], "bespoke": "why"})
