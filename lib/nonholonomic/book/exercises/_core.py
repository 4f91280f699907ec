"""The machinery of the exercises: the Exercise record, the Feedback it returns, and answer parsers.

A checker takes the reader's answer and returns a :class:`Feedback`; it never raises for a wrong answer
(a notebook with an untouched stub still runs to the end).  The parsers turn an answer into a number, a
vector, a sympy expression, ..., or into a Feedback that says what kind of answer was expected.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import sympy as sp

__all__ = [
    "Exercise",
    "Feedback",
    "NotAnAnswer",
    "as_expression",
    "as_integer",
    "as_number",
    "as_vector",
    "close",
    "fail",
    "ok",
]


@dataclass(frozen=True)
class Feedback:
    """The verdict of a checker: ``passed`` and a message that says what is right or wrong, and why.

    Truthy when passed.  Shown in a notebook as one line of markdown.

    Examples
    --------
    >>> f = Feedback(False, "the sign is wrong: ...", "01.00-1")
    >>> bool(f), str(f)
    (False, '01.00-1: not yet. the sign is wrong: ...')
    """

    passed: bool
    message: str
    exercise: str = ""

    def __bool__(self) -> bool:
        return self.passed

    def __str__(self) -> str:
        verdict = "correct." if self.passed else "not yet."
        return f"{self.exercise}: {verdict} {self.message}".strip()

    def __repr__(self) -> str:
        return str(self)

    def _repr_markdown_(self) -> str:
        mark = "✅" if self.passed else "❌"
        verdict = "correct" if self.passed else "not yet"
        return f"{mark} **{self.exercise}: {verdict}.** {self.message}"


def ok(message: str) -> Feedback:
    return Feedback(True, message)


def fail(message: str) -> Feedback:
    return Feedback(False, message)


class NotAnAnswer(Exception):
    """Raised by a parser: the answer is not of the kind expected (carries the Feedback)."""

    def __init__(self, feedback: Feedback):
        super().__init__(feedback.message)
        self.feedback = feedback


def _missing(answer, kind: str) -> None:
    if answer is Ellipsis:
        raise NotAnAnswer(fail(f"replace the `...` in the cell with your answer ({kind})."))
    if answer is None:
        raise NotAnAnswer(fail(f"there is no answer yet (`None`): give {kind}."))


def as_number(answer, kind: str = "a number") -> float:
    """A real number from an int, float, numpy scalar or 0-d array (sympy numbers too)."""
    _missing(answer, kind)
    if isinstance(answer, bool):
        raise NotAnAnswer(fail(f"`{answer}` is a truth value; the answer is {kind}."))
    if isinstance(answer, sp.Basic):
        if answer.free_symbols:
            raise NotAnAnswer(
                fail(
                    f"the answer still contains symbols {sorted(map(str, answer.free_symbols))}; give {kind}."
                )
            )
        answer = complex(answer)
        if abs(answer.imag) > 1e-12:
            raise NotAnAnswer(fail(f"{answer} is complex; the answer is {kind}."))
        answer = answer.real
    try:
        value = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        raise NotAnAnswer(fail(f"`{answer!r}` is not a number; the answer is {kind}.")) from None
    if value.ndim != 0:
        raise NotAnAnswer(fail(f"the answer has shape {value.shape}; it should be one number ({kind})."))
    if not np.isfinite(value):
        raise NotAnAnswer(fail(f"the answer is {float(value)}; {kind} is finite."))
    return float(value)


def as_integer(answer, kind: str = "an integer") -> int:
    value = as_number(answer, kind)
    if value != round(value):
        raise NotAnAnswer(fail(f"{value} is not a whole number; the answer is {kind}."))
    return int(round(value))


def as_vector(answer, shape: Sequence[int] | int, kind: str = "an array") -> np.ndarray:
    """A float array of the given shape (sympy matrices and nested lists accepted)."""
    _missing(answer, kind)
    shape = (shape,) if isinstance(shape, int) else tuple(shape)
    if isinstance(answer, sp.MatrixBase):
        if answer.free_symbols:
            raise NotAnAnswer(
                fail(
                    f"the answer still contains symbols {sorted(map(str, answer.free_symbols))}; "
                    f"give {kind} of numbers."
                )
            )
        answer = np.array(answer.tolist(), dtype=float)
    try:
        value = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        raise NotAnAnswer(fail(f"the answer cannot be read as {kind} of numbers.")) from None
    if value.size == int(np.prod(shape)) and value.shape != shape:
        value = value.reshape(shape)
    if value.shape != shape:
        raise NotAnAnswer(fail(f"the answer has shape {value.shape}; {kind} has shape {shape}."))
    if not np.all(np.isfinite(value)):
        raise NotAnAnswer(fail("the answer contains non-finite entries."))
    return value


def as_expression(
    answer, symbols: Sequence[sp.Symbol], kind: str = "a sympy expression", *, scalar: bool = False
):
    """A sympy expression (or Matrix, unless ``scalar``) in ``symbols``; strings are parsed with them."""
    _missing(answer, kind)
    if isinstance(answer, bool):
        raise NotAnAnswer(fail(f"`{answer}` is a truth value; the answer is {kind}."))
    names = {s.name: s for s in symbols}
    if isinstance(answer, str):
        try:
            answer = sp.sympify(answer, locals=names)
        except (sp.SympifyError, SyntaxError, TypeError) as error:
            raise NotAnAnswer(fail(f"`{answer}` could not be read as {kind}: {error}.")) from None
    if isinstance(answer, (list, tuple, np.ndarray)):
        answer = sp.Matrix(answer)
    if not isinstance(answer, sp.Basic | sp.MatrixBase):
        try:
            answer = sp.sympify(answer)
        except (sp.SympifyError, TypeError):
            raise NotAnAnswer(fail(f"`{answer!r}` is not {kind}.")) from None
    if isinstance(answer, sp.logic.boolalg.Boolean) and not isinstance(answer, sp.Symbol):
        raise NotAnAnswer(fail(f"`{answer}` is a condition or a truth value; the answer is {kind}."))
    if scalar and isinstance(answer, sp.MatrixBase):
        raise NotAnAnswer(fail(f"the answer is a matrix of shape {answer.shape}; {kind} is one expression."))
    # the reader's symbols may have other assumptions (sp.Symbol("theta") is not real): match by name
    answer = answer.xreplace({s: names[s.name] for s in answer.free_symbols if s.name in names})
    unknown = sorted(s.name for s in answer.free_symbols if s.name not in names)
    if unknown:
        raise NotAnAnswer(
            fail(
                f"the answer uses {unknown}, which are not among the variables "
                f"{sorted(names)} of this exercise."
            )
        )
    return answer


def close(a, b, rtol: float = 1e-6, atol: float = 1e-9) -> bool:
    return bool(np.allclose(a, b, rtol=rtol, atol=atol))


@dataclass(frozen=True)
class Exercise:
    """One exercise of a chapter notebook.

    Attributes
    ----------
    id : str
        ``"NN.MM-k"``: the notebook and the exercise's number in it.
    title, statement : str
        A short title and the statement (markdown, with LaTeX).
    hints : tuple of str
    stub : str
        The code the reader starts from: it sets ``answer = ...`` and calls the checker.
    solution : str
        A reference solution (code that sets ``answer``).
    checker : callable
        ``answer -> Feedback``.
    mistakes : tuple of (answer, phrase)
        Typical wrong answers and a phrase their feedback must contain (the tests check it).
    """

    id: str
    title: str
    statement: str
    hints: tuple[str, ...]
    stub: str
    solution: str
    checker: Callable[[Any], Feedback] = field(repr=False)
    mistakes: tuple[tuple[Any, str], ...] = ()

    @property
    def notebook(self) -> str:
        return self.id.rsplit("-", 1)[0]

    def check(self, answer) -> Feedback:
        try:
            verdict = self.checker(answer)
        except NotAnAnswer as wrong_kind:
            verdict = wrong_kind.feedback
        return Feedback(verdict.passed, verdict.message, self.id)

    def markdown(self) -> str:
        """The statement and the hints, as the notebook shows them."""
        hints = "\n".join(
            f"<details><summary>Hint {k}</summary>\n\n{h}\n\n</details>" for k, h in enumerate(self.hints, 1)
        )
        return f"**Exercise {self.id}: {self.title}.** {self.statement}\n\n{hints}"
