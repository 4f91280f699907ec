"""The errata's generic checkers: each confirms a real slip and, given a right "seed", reports no erratum."""

from __future__ import annotations

import importlib
import re
from types import SimpleNamespace

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic.book import errata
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
        "assert callable(c.CHECKS['check_11_linear']) and errata._built.cache_info().currsize == 0\n"
        "assert {e.key for e in errata.table('chapter2')} <= {e.key for e in errata.all_errata()}\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def _chapter(name: str):
    return importlib.import_module(f"nonholonomic.book.errata.{name}")


def test_every_bespoke_check_says_why_and_no_generic_one_does():
    """An entry whose check is not built by the generic checkers carries a one-line reason; others none."""
    bespoke = 0
    for chapter in errata.CHAPTERS:
        checks_of = _chapter(chapter).CHECKS
        for entry in errata._entries(chapter):
            generic = checks_of[entry["check"]].__module__ == checks.__name__
            reason = entry.get("bespoke", "")
            assert generic != bool(reason) and "\n" not in reason, entry["key"]
            bespoke += not generic
    assert bespoke <= 20, f"expected at most 20 bespoke checks; {bespoke}"
    linear, gamma = errata._entries("chapter2")[0], errata._entries("chapter3_forms")[1]
    with pytest.raises(ValueError, match="bespoke reason"):
        errata._erratum({**linear, "bespoke": ""}, _chapter("chapter2").CHECKS[linear["check"]])
    with pytest.raises(ValueError, match="no bespoke reason"):
        errata._erratum({**gamma, "bespoke": "why"}, _chapter("chapter3_forms").CHECKS[gamma["check"]])


def test_the_data_and_the_checks_are_joined_by_name_and_every_mismatch_is_refused():
    """table() joins each entry with the check it names; a name without a check, a check without an entry,
    and an entry with a missing or an unknown field are errors that say which."""
    entries, named = errata._entries("chapter2"), dict(_chapter("chapter2").CHECKS)
    joined = errata._joined("chapter2", entries, named)
    assert [e.check for e in joined] == [named[entry["check"]] for entry in entries]
    assert [e.key for e in joined] == [entry["key"] for entry in entries]  # the data file's order
    renamed = [{**entries[0], "check": "check_nowhere"}, *entries[1:]]
    with pytest.raises(ValueError, match=r"'1\.1-linear' names 'check_nowhere'"):
        errata._joined("chapter2", renamed, named)
    with pytest.raises(ValueError, match=r"no entry of data/chapter2\.json names \['check_11_linear'\]"):
        errata._joined("chapter2", entries[1:], named)
    with pytest.raises(ValueError, match="extra_check"):
        errata._joined("chapter2", entries, {**named, "extra_check": named["check_11_linear"]})
    for broken in ({k: v for k, v in entries[0].items() if k != "how_checked"}, {**entries[0], "note": "x"}):
        with pytest.raises(ValueError, match="needs the fields"):
            errata._joined("chapter2", [broken, *entries[1:]], named)


def test_every_data_entry_is_text_with_a_unique_key_and_a_check_of_its_own():
    """Each data file's entry: every field a non-empty string, a known severity, its key and its check's name
    used by no other entry."""
    entries = [entry for chapter in errata.CHAPTERS for entry in errata._entries(chapter)]
    for entry in entries:
        assert all(isinstance(v, str) and v for v in entry.values()), entry["key"]
        assert entry["severity"] in errata.SEVERITIES, entry["key"]
    for field in ("key", "check"):
        names = [entry[field] for entry in entries]
        assert len(names) == len(set(names)), f"a {field} is used twice: {sorted(names)}"


def test_generated_latex_is_typeset_from_the_checked_expressions_not_stored():
    """Where a check evaluates sympy expressions, the LaTeX shown is typeset from those same expressions
    when the table is built (the data file leaves it out): text and formula cannot drift apart."""
    for chapter in errata.CHAPTERS:
        stored = {entry["key"]: entry for entry in errata._entries(chapter)}
        shown = {e.key: e for e in errata.table(chapter)}
        for key, texts in getattr(_chapter(chapter), "TYPESET", {}).items():
            for field, text in texts.items():
                assert field not in stored[key], f"{chapter} {key}: data/{chapter}.json stores {field}"
                assert getattr(shown[key], field) == text(), f"{chapter} {key}: {field} is not the typeset"


def test_a_field_both_stored_and_typeset_is_refused():
    entry = {"key": "k", "seed": "$x$"}
    with pytest.raises(ValueError, match=re.escape("writes ['seed'], which demo.TYPESET typesets")):
        errata._typeset("demo", entry, {"k": {"seed": lambda: "$y$"}})
