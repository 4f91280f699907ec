"""Exceptions raised by the library.

Every error the library raises on purpose is a :class:`NonholonomicError` and also a builtin
``ValueError`` or ``TypeError``, so ``except ValueError`` keeps working:

* :class:`ArgumentError` (a ``ValueError``) and :class:`ArgumentTypeError` (a ``TypeError``): an
  argument the function cannot use.  The message names the function, the argument, what was
  expected and what was received, and the same four facts are attributes.
* :class:`SingularConfigurationError` (a ``ValueError``): a configuration at which a vector field,
  map or controller is undefined.  Numeric routines raise it instead of returning ``nan`` or a huge
  number.
* :class:`InadmissibleReferenceError` (a ``ValueError``): a reference trajectory the controllers
  cannot track (for example one that stops, ``x_d1' = 0``).

Examples
--------
>>> err = ArgumentError("car.rhs", "v", "a real array of shape (2,)", [1.0, float("nan")])
>>> print(err)
car.rhs: v must be a real array of shape (2,); got [1.0, nan]
>>> err.function, err.argument, isinstance(err, ValueError)
('car.rhs', 'v', True)
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "ArgumentError",
    "ArgumentIndexError",
    "ArgumentKeyError",
    "ArgumentTypeError",
    "InadmissibleReferenceError",
    "NonholonomicError",
    "SingularConfigurationError",
    "describe",
]

_NOTHING = object()
_LIMIT = 120  # longest description of a received value, in characters


def describe(value) -> str:
    """A short, readable description of a received value for error messages.

    Numpy scalars print as plain numbers (never ``np.int64(3)``), arrays by their shape and dtype
    (with their values when small), long texts are cut.

    Parameters
    ----------
    value : object
        What a caller passed.

    Returns
    -------
    str

    Examples
    --------
    >>> describe(np.int64(3)), describe(np.float64(0.5)), describe((np.int64(1), np.int64(2)))
    ('3', '0.5', '(1, 2)')
    >>> describe(np.zeros((2, 3), dtype=complex))
    'an array of shape (2, 3) and dtype complex128'
    >>> describe(np.array([1.0, np.nan]))
    'array([ 1., nan])'
    >>> describe("theta"), describe(None)
    ("'theta'", 'None')
    """
    try:
        if isinstance(value, (bool, np.bool_)):
            return str(bool(value))
        if isinstance(value, np.generic):
            return describe(value.item())
        if isinstance(value, np.ndarray):
            if value.size <= 8 and value.ndim <= 2 and value.dtype.kind in "biuf":
                text = repr(value)
                if len(text) <= _LIMIT:
                    return " ".join(text.split())
            return f"an array of shape {tuple(int(s) for s in value.shape)} and dtype {value.dtype}"
        if isinstance(value, tuple) and len(value) <= 8:
            inner = ", ".join(describe(v) for v in value)
            return f"({inner},)" if len(value) == 1 else f"({inner})"
        if isinstance(value, list) and len(value) <= 8:
            return "[" + ", ".join(describe(v) for v in value) + "]"
        text = repr(value)
    except Exception:  # pragma: no cover - a broken __repr__
        text = f"<{type(value).__name__}>"
    if len(text) > _LIMIT:
        text = text[: _LIMIT - 20] + " ... " + text[-12:]
    return text


class NonholonomicError(Exception):
    """Base class of every error the library raises on purpose (never raised itself).

    Examples
    --------
    >>> [issubclass(e, NonholonomicError) for e in (ArgumentError, SingularConfigurationError)]
    [True, True]
    """


class _ArgumentProblem(NonholonomicError):
    """Shared constructor of :class:`ArgumentError` and :class:`ArgumentTypeError`."""

    def __init__(
        self,
        function: str,
        argument: str,
        expected: str,
        received=_NOTHING,
        *,
        detail: str = "",
        received_text: str | None = None,
        verb: str = "must be",
    ) -> None:
        self.function = function
        self.argument = argument
        self.expected = expected
        self.received = None if received is _NOTHING else received
        if received_text is None:
            received_text = "" if received is _NOTHING else describe(received)
        self.received_text = received_text
        message = f"{function}: {argument} {verb} {expected}"
        if received_text:
            message += f"; got {received_text}"
        if detail:
            message += f" ({detail})"
        super().__init__(message)


class ArgumentError(_ArgumentProblem, ValueError):
    """An argument with a value the function cannot use (wrong shape, not finite, out of range...).

    Parameters
    ----------
    function : str
        The function or method, for example ``"car.rhs"``.
    argument : str
        The argument, for example ``"v"`` or ``"parameters['l']"``.
    expected : str
        What it must be, as the end of the sentence "``argument`` must be ...".
    received : object, optional
        The value received (described briefly in the message; kept as ``received``).
    detail : str, optional
        A hint appended in parentheses.
    received_text : str, optional
        Replaces the automatic description of ``received``.
    verb : str, optional
        Joins the argument and what is expected (default ``"must be"``).

    Examples
    --------
    >>> raise ArgumentError("rank_at", "tol", "a positive finite number", float("nan"))
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: rank_at: tol must be a positive finite number; got nan
    """


class ArgumentTypeError(_ArgumentProblem, TypeError):
    """An argument of a type the function cannot use (a string where a callable is needed...).

    Same parameters as :class:`ArgumentError`.

    Examples
    --------
    >>> isinstance(ArgumentTypeError("f", "q_ref", "a callable of t", 3.0), TypeError)
    True
    """


class ArgumentIndexError(ArgumentError, IndexError):
    """An index out of range (also an ``IndexError``, so ``except IndexError`` keeps working).

    Examples
    --------
    >>> isinstance(ArgumentIndexError("car.field_function", "index", "in 0..1", 5), IndexError)
    True
    """


class ArgumentKeyError(ArgumentError, KeyError):
    """An unknown name or key (also a ``KeyError``, so ``except KeyError`` keeps working).

    Examples
    --------
    >>> error = ArgumentKeyError("exercises.get", "exercise_id", "one of 04.02-1, 04.02-2", "04.02-9")
    >>> isinstance(error, KeyError), str(error)
    (True, "exercises.get: exercise_id must be one of 04.02-1, 04.02-2; got '04.02-9'")
    """

    def __str__(self) -> str:  # the message, not KeyError's quoted repr of it
        return Exception.__str__(self)


class SingularConfigurationError(NonholonomicError, ValueError):
    """A configuration at which a vector field, map or controller is undefined.

    Parameters
    ----------
    message : str
        Human-readable explanation (what is undefined and why).
    states : tuple of str, optional
        Names of the states involved (for example ``("theta",)``).
    reason : str, optional
        The condition that failed, for example ``"cos(theta) = 0"``.
    row : int, optional
        For batch evaluations, the index of the first offending row.
    time : float, optional
        For simulations, the time at which the singularity was met.

    Examples
    --------
    >>> err = SingularConfigurationError("g1 undefined", states=("phi",), reason="cos(phi) = 0")
    >>> err.states, err.reason
    (('phi',), 'cos(phi) = 0')
    >>> isinstance(err, ValueError)
    True
    """

    def __init__(
        self,
        message: str,
        *,
        states: tuple[str, ...] = (),
        reason: str = "",
        row: int | None = None,
        time: float | None = None,
    ) -> None:
        super().__init__(message)
        self.states = tuple(states)
        self.reason = reason
        self.row = None if row is None else int(row)
        self.time = None if time is None else float(time)


class InadmissibleReferenceError(NonholonomicError, ValueError):
    """A reference that is not admissible (for example ``x_d1' = 0`` somewhere in the horizon).


    Examples
    --------
    >>> isinstance(InadmissibleReferenceError("stops at t = 1 s"), ValueError)
    True
    """
