"""The index of seed equations in ``docs/architecture.md`` stays true to the code.

For every numbered equation of the seed, the architecture document names the one function (or class)
that implements it and the tests that check it.  A newcomer relies on that table, so these tests read
it and check each row against the library and the test suite: every named object exists, every named
test file exists and exercises that object, and every erratum named beside it is one of the library's.
"""

from __future__ import annotations

import importlib
import inspect
import re
from functools import cached_property
from pathlib import Path

import pytest

import nonholonomic as nh

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "architecture.md"

#: The seed's numbered equations, chapter by chapter: (chapter, first, last, numbers the seed skips).
#: (3.9), (4.12) and (4.34) carry no number in the seed's text.
SEED_NUMBERS = ((1, 1, 1, ()), (2, 1, 19, ()), (3, 1, 24, (9,)), (4, 1, 41, (12, 34)))


def _rows() -> list[tuple[str, str, str]]:
    """The table's rows as (equation, implemented by, checked in)."""
    rows = []
    for line in DOC.read_text(encoding="utf-8").splitlines():
        match = re.match(r"^\| \((\d+\.\d+)\) \|(.*)\|(.*)\|\s*$", line)
        if match:
            rows.append((match.group(1), match.group(2).strip(), match.group(3).strip()))
    return rows


ROWS = _rows()


def _candidates(parent, part: str) -> list:
    """What ``parent.part`` can name: the attribute, and for a module also its submodule of that name."""
    found = [getattr(parent, part)] if hasattr(parent, part) else []
    if inspect.ismodule(parent):
        try:
            found.append(importlib.import_module(f"{parent.__name__}.{part}"))
        except ImportError:
            pass
    return found


def _resolve(dotted: str, parent=nh):
    """The object named ``dotted`` relative to ``parent`` (``nonholonomic``), or ``None``.

    ``models.auv`` is both a function and a module: the first reading under which the rest of the
    name resolves wins.
    """
    head, _, rest = dotted.partition(".")
    for candidate in _candidates(parent, head):
        obj = _resolve(rest, candidate) if rest else candidate
        if obj is not None:
            return obj
    return None


def _is_code(obj) -> bool:
    """A function, class or property (a method or property read from its class)."""
    return callable(obj) or isinstance(obj, (property, cached_property))


def _names(cell: str) -> list[str]:
    """The dotted names quoted in a table cell (the text between backticks, arguments dropped)."""
    return [re.sub(r"\(.*$", "", quoted) for quoted in re.findall(r"`([^`]+)`", cell)]


def test_the_table_lists_every_numbered_equation_of_the_seed_once():
    expected = [
        f"{chapter}.{k}"
        for chapter, first, last, skipped in SEED_NUMBERS
        for k in range(first, last + 1)
        if k not in skipped
    ]
    listed = [equation for equation, _, _ in ROWS]
    assert listed == expected, (
        f"equations listed out of order, twice or missing: {sorted(set(expected) ^ set(listed))}"
    )


@pytest.mark.parametrize(("equation", "implemented", "checked"), ROWS, ids=[row[0] for row in ROWS])
def test_each_row_names_real_code_and_tests_that_exercise_it(equation, implemented, checked):
    names = _names(implemented)
    test_files = re.findall(r"(test_[a-z0-9_]+\.py)", checked)
    if equation == "2.1":  # the general constraint, which the library takes in its Pfaffian form (2.2)
        assert not names and not test_files, "(2.1) is documented as not implemented on its own"
        return
    assert names, f"({equation}): no implementing function named in {implemented!r}"
    assert test_files, f"({equation}): no test file named in {checked!r}"
    for name in names:
        obj = _resolve(name)
        assert obj is not None, f"({equation}): nonholonomic.{name} does not exist"
        assert _is_code(obj), f"({equation}): {name} is {type(obj).__name__}, not code"
    sources = {}
    for test_file in test_files:
        path = ROOT / "tests" / test_file
        assert path.is_file(), f"({equation}): tests/{test_file} does not exist"
        sources[test_file] = path.read_text(encoding="utf-8")
    for name in names:
        used = _mentions(name)
        assert any(all(re.search(pattern, text) for pattern in used) for text in sources.values()), (
            f"({equation}): none of {test_files} uses {name} (looked for {used})"
        )


def _mentions(name: str) -> list[str]:
    """Patterns a test file that exercises ``name`` contains: a method or property as an attribute access.

    ``DynamicExtension.law`` needs ``.law`` (a bare word ``law`` would match a comment or another name);
    the class itself may be reached through an instance or a factory, so it is not required.
    """
    *owners, attribute = name.split(".")
    if owners and owners[-1][:1].isupper():
        return [rf"\.{re.escape(attribute)}\b"]
    return [rf"\b{re.escape(attribute)}\b"]


def test_every_erratum_named_in_the_table_is_one_of_the_library_errata():
    keys = {erratum.key for erratum in nh.errata.all_errata()}
    named = {key for _, _, checked in ROWS for key in re.findall(r"\b(\d\.\d+-[a-z0-9-]+)", checked)}
    assert named, "the table names no errata"
    assert named <= keys, (
        f"errata named in docs/architecture.md but not in the library: {sorted(named - keys)}"
    )
