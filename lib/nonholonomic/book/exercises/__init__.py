"""Exercises that check themselves: every chapter notebook 01.00-05.01 ends with 2-3 of them.

Each exercise (:class:`Exercise`) has an id ``"NN.MM-k"``, a statement, hints, a stub (the code the reader
completes), a reference solution (code) and a checker.  The checker computes the truth from the library
(never from a stored number where the library can derive it) and returns a :class:`Feedback` that says
what is right or wrong and why: a wrong sign, a missing factor, the wrong shape, a placeholder left in.
It never raises for a wrong answer, so a notebook whose stubs are untouched still runs to its end.
Everything is offline: no server, no network.

Usage
-----
In a notebook (the stub cell, tagged ``exercise``)::

    answer = ...
    nh.exercises.check("04.02-3", answer)

>>> import nonholonomic.book.exercises as exercises
>>> print(exercises.check("04.02-3", ...))
04.02-3: not yet. replace the `...` in the cell with your answer (a distance in m).
>>> print(exercises.check("04.02-3", 0.5))
04.02-3: not yet. 0.5 m is u_d1/k1 for the seed's poles at -2 (k1 = 2); with poles at -1, k1 = 1.
>>> bool(exercises.check("04.02-3", 1.0))
True
>>> [e.id for e in exercises.for_notebook("04.03")]
['04.03-1', '04.03-2', '04.03-3']
>>> exercises.get("04.03-1").hints[0][:20]
'$e_1 = d(1 + pt)e^{-'

For instructors: :func:`solution` returns the reference solution as code, :func:`markdown` the statement
with its hints (in collapsed ``<details>`` blocks) as the notebook shows it.
"""

from __future__ import annotations

from ._core import Exercise, Feedback
from .catalogue import EXERCISES

__all__ = ["EXERCISES", "Exercise", "Feedback", "check", "for_notebook", "get", "ids", "markdown", "solution"]

_BY_ID = {e.id: e for e in EXERCISES}
if len(_BY_ID) != len(EXERCISES):  # pragma: no cover - a registration error
    raise RuntimeError("two exercises share an id")


def ids() -> list[str]:
    """Every exercise id, in the book's order.

    Examples
    --------
    >>> ids()[:3]
    ['01.00-1', '01.00-2', '01.00-3']
    >>> len(ids()) == len(set(ids())) == len(EXERCISES)
    True
    """
    return [e.id for e in EXERCISES]


def get(exercise_id: str) -> Exercise:
    """The exercise with this id.

    An unknown id is an :class:`~nonholonomic.core.errors.ArgumentKeyError` (also a KeyError) that names
    the notebook's exercises.

    Parameters
    ----------
    exercise_id : str
        ``"NN.MM-k"``.

    Examples
    --------
    >>> get("01.00-1").notebook
    '01.00'
    >>> get("04.02-9")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentKeyError: exercises.get: exercise_id must be one of 04.02-1, 04.02-2, ...
    """
    try:
        return _BY_ID[exercise_id]
    except (KeyError, TypeError):  # TypeError: an unhashable id
        from ...core.errors import ArgumentKeyError

        notebook = str(exercise_id).rsplit("-", 1)[0]
        known = [e.id for e in EXERCISES if e.notebook == notebook] or ids()
        raise ArgumentKeyError(
            "exercises.get", "exercise_id", f"one of {', '.join(known)}", exercise_id
        ) from None


def for_notebook(notebook: str) -> list[Exercise]:
    """The exercises of one notebook ("04.02").

    Parameters
    ----------
    notebook : str
        The notebook's number ``"NN.MM"``; a notebook without exercises gives an empty list.

    Examples
    --------
    >>> [e.id for e in for_notebook("04.02")]
    ['04.02-1', '04.02-2', '04.02-3']
    >>> for_notebook("00.00")
    []
    """
    return [e for e in EXERCISES if e.notebook == notebook]


def check(exercise_id: str, answer) -> Feedback:
    """Check ``answer`` to exercise ``exercise_id``; the Feedback says what is wrong and why.

    Parameters
    ----------
    exercise_id : str
        ``"NN.MM-k"`` (an unknown id is a KeyError, see :func:`get`).
    answer : object
        The reader's answer; ``...`` (the untouched stub) and answers of the wrong kind give a failing
        Feedback, never an exception.

    Returns
    -------
    Feedback
        True in a boolean context when the answer is right; printed, it says why.

    Examples
    --------
    >>> bool(check("04.02-3", 1.0)), bool(check("04.02-3", 0.5))
    (True, False)
    >>> print(check("04.02-3", "one metre"))
    04.02-3: not yet. ...
    """
    return get(exercise_id).check(answer)


def solution(exercise_id: str) -> str:
    """The reference solution of an exercise, as code.

    Parameters
    ----------
    exercise_id : str
        ``"NN.MM-k"``.

    Returns
    -------
    str
        A code cell that defines the solution as a function, calls it and checks its answer.

    Examples
    --------
    >>> print(solution("01.00-1").splitlines()[-1])
    nh.exercises.check("01.00-1", answer)
    """
    return get(exercise_id).solution


def markdown(exercise_id: str) -> str:
    """The statement and hints of an exercise, as markdown.

    Parameters
    ----------
    exercise_id : str
        ``"NN.MM-k"``.

    Returns
    -------
    str
        The title and statement, with each hint in a collapsed ``<details>`` block.

    Examples
    --------
    >>> text = markdown("01.00-1")
    >>> "rank of its Kalman matrix" in text, "<details>" in text
    (True, True)
    """
    return get(exercise_id).markdown()
