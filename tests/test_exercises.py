"""Exercises: every reference solution passes its checker, every untouched stub fails it, and the feedback
for typical mistakes is specific (it names what is wrong)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import nonholonomic as nh
import nonholonomic.book.exercises as exercises

CHAPTER_NOTEBOOKS = (
    "01.00",
    "02.01",
    "02.02",
    "02.03",
    "03.01",
    "03.02",
    "03.03",
    "04.01",
    "04.02",
    "04.03",
    "04.04",
    "05.01",
    "05.02",
    "05.03",
    "05.04",
)
IDS = exercises.ids()


def run(code: str) -> dict:
    """Execute a cell's code as a notebook would (numpy, sympy and the library imported)."""
    namespace = {"np": np, "sp": sp, "nh": nh}
    nh.exercises = exercises  # the cells call nh.exercises.check
    exec(compile(code, "<cell>", "exec"), namespace)
    return namespace


def test_every_chapter_notebook_has_two_to_four_exercises():
    for notebook in CHAPTER_NOTEBOOKS:
        count = len(exercises.for_notebook(notebook))
        assert 2 <= count <= 4, f"{notebook} has {count} exercises; the book wants 2-4"
    assert all(re.fullmatch(r"\d\d\.\d\d-\d", i) for i in IDS), IDS


@pytest.mark.parametrize("exercise_id", IDS)
def test_the_solution_passes(exercise_id):
    exercise = exercises.get(exercise_id)
    namespace = run(exercise.solution)
    feedback = exercises.check(exercise_id, namespace["answer"])
    assert feedback.passed, f"the reference solution of {exercise_id} fails: {feedback.message}"
    assert exercise.solution.rstrip().endswith(f'nh.exercises.check("{exercise_id}", answer)')


@pytest.mark.parametrize("exercise_id", IDS)
def test_the_untouched_stub_fails_with_a_reason(exercise_id):
    exercise = exercises.get(exercise_id)
    namespace = run(exercise.stub)
    assert namespace["answer"] is Ellipsis, "the stub leaves the answer as ..."
    feedback = exercises.check(exercise_id, namespace["answer"])
    assert not feedback.passed, f"the stub of {exercise_id} passes its checker"
    assert "replace the `...`" in feedback.message
    assert not exercises.check(exercise_id, None).passed


@pytest.mark.parametrize("exercise_id", IDS)
def test_feedback_on_typical_mistakes_is_specific(exercise_id):
    exercise = exercises.get(exercise_id)
    assert exercise.mistakes, f"{exercise_id} lists no typical mistake to test its feedback on"
    for answer, phrase in exercise.mistakes:
        feedback = exercises.check(exercise_id, answer)
        assert not feedback.passed, f"{exercise_id}: the mistake {answer!r} passes"
        assert phrase.lower() in feedback.message.lower(), (
            f"{exercise_id}: the feedback on {answer!r} should mention {phrase!r}; "
            f"it says {feedback.message!r}"
        )


@pytest.mark.parametrize("exercise_id", IDS)
def test_answers_of_the_wrong_kind_are_refused_with_a_reason(exercise_id):
    for answer in ("not an answer", True, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]):
        feedback = exercises.check(exercise_id, answer)
        assert not feedback.passed, f"{exercise_id} accepts {answer!r}"
        assert len(feedback.message) > 20, (
            f"{exercise_id}: a bare refusal for {answer!r}: {feedback.message!r}"
        )


def test_feedback_reads_as_a_sentence_in_a_notebook():
    feedback = exercises.check("04.03-1", np.e / 2)
    assert str(feedback).startswith("04.03-1: not yet.")
    assert feedback._repr_markdown_().startswith("❌ **04.03-1: not yet.**")
    assert exercises.check("04.03-1", np.e / 3)._repr_markdown_().startswith("✅")


def test_unknown_ids_name_the_notebooks_exercises():
    with pytest.raises(KeyError, match=r"04\.02-1, 04\.02-2, 04\.02-3"):
        exercises.get("04.02-9")


def test_markdown_has_the_statement_and_collapsed_hints():
    text = exercises.markdown("02.02-1")
    assert text.startswith("**Exercise 02.02-1:") and text.count("<details>") == len(
        exercises.get("02.02-1").hints
    )


NOTEBOOK_DIR = Path(__file__).resolve().parents[1] / "notebooks"


@pytest.mark.parametrize("notebook", CHAPTER_NOTEBOOKS)
def test_the_notebooks_cells_are_the_registrys(notebook):
    """The stub and solution cells a reader sees are the registry's, so the solution and stub tests above
    cover exactly what is in the book."""
    (path,) = NOTEBOOK_DIR.glob(f"{notebook}-*.ipynb")
    cells = json.loads(path.read_text(encoding="utf-8"))["cells"]

    def sources(tag):
        return ["".join(c["source"]).strip() for c in cells if tag in c.get("metadata", {}).get("tags", [])]

    registered = exercises.for_notebook(notebook)
    assert sources("exercise") == [e.stub.strip() for e in registered], (
        f"{path.name}: the cells tagged 'exercise' differ from the registry's stubs of {notebook}"
    )
    assert sources("solution") == [e.solution.strip() for e in registered], (
        f"{path.name}: the cells tagged 'solution' differ from the registry's solutions of {notebook}"
    )
    statements = [
        "".join(cells[i - 1]["source"]).strip()
        for i, c in enumerate(cells)
        if "exercise" in c.get("metadata", {}).get("tags", [])
    ]
    for statement, exercise in zip(statements, registered):
        assert statement == exercises.markdown(exercise.id).strip() and "<details>" in statement, (
            f"{path.name}: the cell above the stub of {exercise.id} must be its statement with its hints "
            "(exercises.markdown)"
        )
