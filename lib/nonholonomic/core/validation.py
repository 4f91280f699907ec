"""Every check of user input, in one place.

Each public entry point of the library cleans its arguments with these functions before doing any
work, so that malformed input never hangs, never gives a silently wrong answer and always fails
with an error that names the function, the argument, what was expected and what was received
(:class:`~nonholonomic.core.errors.ArgumentError`, a ``ValueError``, or
:class:`~nonholonomic.core.errors.ArgumentTypeError`, a ``TypeError``).

Every checker has the signature ``check_xxx(value, name, *, where, ...)`` and returns the cleaned
value: ``name`` is the argument as the user wrote it (``"q"``, ``"parameters['l']"``) and ``where``
the function that was called (``"car.rhs"``).

* arrays: :func:`check_array` (real dtype, shape, finite), :func:`check_finite_result`
* scalars: :func:`check_scalar`, :func:`check_positive`, :func:`check_tolerance`,
  :func:`check_integer`, :func:`check_bool`, :func:`check_choice`
* time: :func:`check_final_time`, :func:`check_time_grid`
* parameters: :func:`check_parameters` (call-time overrides checked like construction-time values)
* symbols and expressions: :func:`check_symbols` (matched by name, assumptions compared),
  :func:`check_expression`, :func:`check_matrix`
* objects: :func:`check_callable`, :func:`check_returned` (values returned by user callables),
  :func:`check_instance`, :func:`check_rng`
* feedback gains: :func:`check_hurwitz`
"""

from __future__ import annotations

import numbers
from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np
import sympy as sp

from .errors import ArgumentError, ArgumentTypeError, describe

__all__ = [
    "check_array",
    "check_bool",
    "check_callable",
    "check_choice",
    "check_expression",
    "check_final_time",
    "check_finite_result",
    "check_hurwitz",
    "check_instance",
    "check_integer",
    "check_keywords",
    "check_matrix",
    "check_name_sequence",
    "check_parameter_mapping",
    "check_parameter_vector",
    "check_parameters",
    "check_positive",
    "check_returned",
    "check_rng",
    "check_scalar",
    "check_symbol_sequence",
    "check_symbols",
    "check_time_grid",
    "check_tolerance",
    "format_index",
    "keyword_names",
]

_NOT_NUMBERS = (str, bytes, dict, set, frozenset)
_NON_FINITE_SYMPY = (sp.zoo, sp.oo, -sp.oo, sp.nan)


def format_index(index) -> str:
    """An array index as plain integers: ``(1, 2)``, never ``(np.int64(1), np.int64(2))``.

    Parameters
    ----------
    index : int or sequence of int
        An index as numpy returns it (``np.argwhere`` rows, numpy integers).

    Examples
    --------
    >>> import numpy as np
    >>> format_index((np.int64(3),)), format_index(np.array([1, 2]))
    ('(3,)', '(1, 2)')
    """
    values = tuple(int(i) for i in np.ravel(index))
    return f"({values[0]},)" if len(values) == 1 else str(values)


# ----------------------------------------------------------------------------- arrays
def _shape_text(shape: Sequence) -> str:
    """``(..., 6)`` -> "(6,) or (N, 6)"; ``(None, 3)`` -> "(N, 3)"."""

    def render(dims):
        dims = ["N" if d is None else str(d) for d in dims]
        return f"({dims[0]},)" if len(dims) == 1 else "(" + ", ".join(dims) + ")"

    shape = tuple(shape)
    if shape and shape[0] is Ellipsis:
        rest = shape[1:]
        if not rest:
            return "any shape"
        return f"{render(rest)} or {render((None, *rest))} (a batch)"
    if not shape:
        return "() (a scalar)"
    return render(shape)


def _shape_matches(actual: tuple[int, ...], shape: Sequence) -> bool:
    if len(shape) == 2 and shape[0] is Ellipsis:  # (..., k): the common case, kept fast
        return len(actual) >= 1 and (shape[1] is None or actual[-1] == shape[1])
    shape = tuple(shape)
    if shape and shape[0] is Ellipsis:
        rest = shape[1:]
        if len(actual) < max(len(rest), 1):
            return False
        tail = actual[len(actual) - len(rest) :] if rest else ()
    else:
        rest, tail = shape, actual
        if len(actual) != len(shape):
            return False
    return all(d is None or int(d) == a for d, a in zip(rest, tail))


def check_array(
    value,
    name: str,
    *,
    where: str,
    shape: Sequence | None = None,
    ndim: int | Sequence[int] | None = None,
    finite: bool = True,
    allow_empty: bool = False,
    labels: Sequence[str] | None = None,
) -> np.ndarray:
    """``value`` as a float array with a real dtype, the expected shape and finite entries.

    Parameters
    ----------
    value : array_like
        Numbers (lists, tuples, numpy arrays).  Strings, ``None``, booleans, complex numbers
        (their imaginary part would be lost) and objects that are not real numbers are refused.
    name, where : str
        The argument and the function, for messages.
    shape : tuple, optional
        Expected shape: integers, ``None`` for any length, and a leading ``...`` for any number of
        leading (batch) axes, for example ``(..., 6)`` for one state ``(6,)`` or a batch ``(N, 6)``.
    ndim : int or sequence of int, optional
        Accepted numbers of dimensions.
    finite : bool
        Refuse ``nan`` and ``inf`` (default True).
    allow_empty : bool
        Accept arrays with no entries (default False).
    labels : sequence of str, optional
        Names of the entries of the last axis, quoted in shape errors (``"(x, y, theta)"``).

    Returns
    -------
    numpy.ndarray
        Of dtype float64.

    Raises
    ------
    ArgumentError
        Naming ``where`` and ``name``.

    Examples
    --------
    >>> check_array([1, 2, 3], "q", where="f", shape=(..., 3))
    array([1., 2., 3.])
    >>> check_array([1, float("nan"), 3], "q", where="f", shape=(..., 3))
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: f: q must be finite; got a non-finite value nan at index (1,)
    >>> check_array([1 + 2j, 0, 0], "q", where="f")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: f: q must be numeric (real numbers); got complex values ...
    >>> check_array(["a", "b"], "q", where="f")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: f: q must be numeric (real numbers); got ['a', 'b']
    >>> check_array([[0.0, 1.0]], "q", where="f", shape=(..., 3), labels=("x", "y", "theta"))
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: f: q must be an array whose last axis has 3 entries (x, y, ...
    """
    expected_numbers = "numeric (real numbers)"
    if type(value) is np.ndarray and value.dtype == np.float64:  # the common case, kept fast
        array = value
    else:
        array = _real_array(value, name, where, expected_numbers)
    if shape is not None and not _shape_matches(array.shape, shape):
        if labels:
            expected = (
                f"an array whose last axis has {len(labels)} entries ({', '.join(labels)}): "
                f"shape {_shape_text(shape)}"
            )
        else:
            expected = f"an array of shape {_shape_text(shape)}"
        raise ArgumentError(
            where, name, expected, received_text=f"an array of shape {tuple(int(s) for s in array.shape)}"
        )
    if ndim is not None:
        allowed = (ndim,) if isinstance(ndim, (int, np.integer)) else tuple(ndim)
        if array.ndim not in allowed:
            dims = " or ".join(str(d) for d in allowed)
            raise ArgumentError(
                where,
                name,
                f"an array with {dims} dimension{'s' if allowed != (1,) else ''}",
                received_text=f"an array of shape {tuple(int(s) for s in array.shape)}",
            )
    if array.size == 0 and not allow_empty:
        raise ArgumentError(
            where,
            name,
            "a non-empty array",
            received_text=f"an empty array of shape {tuple(int(s) for s in array.shape)}",
        )
    if finite and not np.isfinite(array).all():
        index = np.argwhere(~np.isfinite(array))[0]
        bad = array[tuple(index)]
        at = f" at index {format_index(index)}" if array.ndim else ""
        raise ArgumentError(where, name, "finite", received_text=f"a non-finite value {describe(bad)}{at}")
    return array


def _real_array(value, name: str, where: str, expected_numbers: str) -> np.ndarray:
    """``value`` as a float64 array, refusing what is not made of real numbers."""
    if value is None or isinstance(value, _NOT_NUMBERS) or callable(value):
        raise ArgumentError(where, name, expected_numbers, value)
    if isinstance(value, sp.Basic) and not isinstance(value, sp.MatrixBase):
        if not (value.is_number and value.is_real):
            raise ArgumentError(where, name, expected_numbers, value)
    try:
        raw = np.asarray(value)
    except (ValueError, TypeError) as exc:  # ragged nested sequences
        raise ArgumentError(
            where, name, "a rectangular array of real numbers", value, detail=str(exc)
        ) from None
    kind = raw.dtype.kind
    if kind == "c":
        raise ArgumentError(
            where, name, expected_numbers, received_text="complex values (the imaginary part would be lost)"
        )
    if kind == "b":
        raise ArgumentError(where, name, expected_numbers, value, detail="booleans are not numbers here")
    if kind in "USVMm":
        raise ArgumentError(where, name, expected_numbers, value)
    if kind == "O":
        if any(isinstance(v, (complex, np.complexfloating)) for v in raw.ravel()):
            raise ArgumentError(
                where,
                name,
                expected_numbers,
                received_text="complex values (the imaginary part would be lost)",
            )
        if any(v is None or isinstance(v, (*_NOT_NUMBERS, bool, np.bool_)) for v in raw.ravel()):
            raise ArgumentError(where, name, expected_numbers, value)
    try:
        array = raw.astype(float) if kind != "f" or raw.dtype != np.float64 else raw
    except (TypeError, ValueError, OverflowError):
        raise ArgumentError(where, name, expected_numbers, value) from None
    return array


def check_finite_result(value: np.ndarray, *, where: str, arguments: str) -> np.ndarray:
    """Refuse a computed result that overflowed (inf or nan from finite, but huge, arguments).

    Parameters
    ----------
    value : numpy.ndarray
        The computed result; a float or complex array with an inf or nan is refused, anything else is
        returned as it is.
    where : str
        The function, for messages.
    arguments : str
        The arguments that were too large, as the message names them (``"q, v"``).

    Examples
    --------
    >>> import numpy as np
    >>> check_finite_result(np.array([1.0, np.inf]), where="car.rhs", arguments="q, v")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: car.rhs: q, v must be small enough for a finite result; ...
    """
    value = np.asarray(value)
    if value.dtype.kind in "fc" and not np.all(np.isfinite(value)):
        index = np.argwhere(~np.isfinite(value))[0]
        raise ArgumentError(
            where,
            arguments,
            "small enough for a finite result",
            received_text=f"a result with {describe(value[tuple(index)])} at index {format_index(index)}",
        )
    return value


# ----------------------------------------------------------------------------- scalars
def _as_real(value, name: str, where: str, expected: str) -> float:
    if isinstance(value, (bool, np.bool_)) or value is None or isinstance(value, _NOT_NUMBERS):
        raise ArgumentError(where, name, expected, value)
    if isinstance(value, np.ndarray):
        if value.ndim != 0 or value.dtype.kind not in "iuf":
            raise ArgumentError(where, name, expected, value)
        return float(value)
    if isinstance(value, sp.Basic):
        if not (value.is_number and value.is_real):
            raise ArgumentError(where, name, expected, value)
        try:
            return float(value)
        except (TypeError, ValueError):
            raise ArgumentError(where, name, expected, value) from None
    if isinstance(value, numbers.Real):
        try:
            return float(value)
        except OverflowError:  # a Python int beyond the float range
            raise ArgumentError(
                where, name, expected, received_text="an integer beyond the float range"
            ) from None
    raise ArgumentError(where, name, expected, value)


def check_scalar(
    value,
    name: str,
    *,
    where: str,
    finite: bool = True,
    positive: bool = False,
    nonnegative: bool = False,
    low: float | None = None,
    high: float | None = None,
    expected: str | None = None,
) -> float:
    """A real number (Python, numpy or sympy) as a float, finite and in range.

    Parameters
    ----------
    value : real number
        A Python, numpy or sympy real number (strings and booleans are refused).
    name, where : str
        The argument and the function, for messages.
    finite : bool, default True
        Refuse ``nan`` and ``inf``.
    positive, nonnegative : bool
        Require ``value > 0`` or ``value >= 0``.
    low, high : float, optional
        Inclusive bounds.
    expected : str, optional
        Replaces the automatic description of what is expected.

    Examples
    --------
    >>> check_scalar(2, "l", where="f", positive=True)
    2.0
    >>> check_scalar(0.0, "l", where="kinematic_car", positive=True)
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: kinematic_car: l must be a positive finite number; got 0.0
    >>> check_scalar("1", "tol", where="rank_at")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: rank_at: tol must be a finite real number; got '1'
    """
    if expected is None:
        sign = "positive " if positive else "non-negative " if nonnegative else ""
        kind = "finite " if finite else ""
        expected = f"a {sign}{kind}{'real ' if not sign else ''}number"
        if low is not None and high is not None:
            expected += f" in [{low:g}, {high:g}]"
        elif low is not None:
            expected += f" >= {low:g}"
        elif high is not None:
            expected += f" <= {high:g}"
    number = _as_real(value, name, where, expected)
    ok = not np.isnan(number)
    ok = ok and (not finite or np.isfinite(number))
    ok = ok and (not positive or number > 0)
    ok = ok and (not nonnegative or number >= 0)
    ok = ok and (low is None or number >= low) and (high is None or number <= high)
    if not ok:
        raise ArgumentError(where, name, expected, value)
    return number


def check_positive(value, name: str, *, where: str) -> float:
    """A positive finite number (a horizon, a length, a gain).

    Parameters
    ----------
    value : real number
        The number to check.
    name, where : str
        The argument and the function, for messages.

    Examples
    --------
    >>> check_positive(-1, "t_final", where="simulate")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: simulate: t_final must be a positive finite number; got -1
    """
    return check_scalar(value, name, where=where, positive=True)


def check_tolerance(value, name: str, *, where: str, allow_none: bool = False, default: float | None = None):
    """A positive finite tolerance or margin; ``None`` gives ``default`` when ``allow_none``.

    Parameters
    ----------
    value : real number or None
        The tolerance.
    name, where : str
        The argument and the function, for messages.
    allow_none : bool, default False
        Accept ``None`` and return ``default`` for it.
    default : float, optional
        What ``None`` stands for.

    Examples
    --------
    >>> check_tolerance(None, "tol", where="rank_at", allow_none=True, default=1e-9)
    1e-09
    >>> check_tolerance(float("nan"), "tol", where="rank_at", allow_none=True, default=1e-9)
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: rank_at: tol must be a positive finite number; got nan
    """
    if value is None and allow_none:
        return default
    return check_scalar(value, name, where=where, positive=True)


def check_integer(
    value,
    name: str,
    *,
    where: str,
    minimum: int | None = None,
    maximum: int | None = None,
    expected: str | None = None,
) -> int:
    """An integer (Python or numpy; a float only when it is integral), within bounds.

    Parameters
    ----------
    value : int, numpy integer or integral float
        The number to check (booleans are refused).
    name, where : str
        The argument and the function, for messages.
    minimum, maximum : int, optional
        Inclusive bounds.
    expected : str, optional
        Replaces the automatic description of what is expected.

    Examples
    --------
    >>> check_integer(3.0, "count", where="f", minimum=0)
    3
    >>> check_integer(-1, "count", where="sample_states", minimum=0)
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: sample_states: count must be a non-negative integer; got -1
    """
    bounds = ""
    if minimum is not None and maximum is not None:
        bounds = f" in [{minimum}, {maximum}]"
    elif minimum is not None and minimum not in (0, 1):
        bounds = f" >= {minimum}"
    elif maximum is not None:
        bounds = f" <= {maximum}"
    kind = {0: "a non-negative integer", 1: "a positive integer"}.get(minimum if maximum is None else None)
    expected = expected or kind or f"an integer{bounds}"
    if isinstance(value, (bool, np.bool_)):
        raise ArgumentError(where, name, expected, value)
    if isinstance(value, (numbers.Integral, np.integer)):
        number = int(value)
    else:
        real = _as_real(value, name, where, expected)
        if not (np.isfinite(real) and real == int(real)):
            raise ArgumentError(where, name, expected, value)
        number = int(real)
    if (minimum is not None and number < minimum) or (maximum is not None and number > maximum):
        raise ArgumentError(where, name, expected, value)
    return number


def check_bool(value, name: str, *, where: str) -> bool:
    """``True`` or ``False`` (numpy booleans included), never a truthy string.

    Parameters
    ----------
    value : bool or numpy.bool_
        The flag to check.
    name, where : str
        The argument and the function, for messages.

    Examples
    --------
    >>> check_bool("no", "simplify", where="bracket")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentTypeError: bracket: simplify must be True or False; got 'no'
    """
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise ArgumentTypeError(where, name, "True or False", value)


def check_choice(value, name: str, *, where: str, choices: Sequence):
    """One of ``choices`` (compared with ``==``; unhashable values are refused cleanly).

    Parameters
    ----------
    value : object
        The value to check; it must be of the same type as the choice it equals.
    name, where : str
        The argument and the function, for messages.
    choices : sequence
        The accepted values.

    Examples
    --------
    >>> check_choice("chained", "plant", where="f", choices=("chained", "original"))
    'chained'
    >>> check_choice(["chained"], "plant", where="f", choices=("chained", "original"))
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: f: plant must be one of 'chained', 'original'; got ['chained']
    """
    for choice in choices:
        if isinstance(value, type(choice)) and value == choice:
            return choice
    raise ArgumentError(where, name, "one of " + ", ".join(repr(c) for c in choices), value)


# ----------------------------------------------------------------------------- time
def check_final_time(value, name: str = "t_final", *, where: str) -> float:
    """A horizon: a positive finite number of seconds.

    Parameters
    ----------
    value : real number
        The horizon in seconds.
    name : str, default "t_final"
        The argument, for messages.
    where : str
        The function, for messages.

    Examples
    --------
    >>> check_final_time(float("inf"), where="simulate")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: simulate: t_final must be a positive finite number of ...
    """
    return check_scalar(
        value, name, where=where, positive=True, expected="a positive finite number of seconds"
    )


def check_time_grid(
    value,
    name: str,
    *,
    where: str,
    start: float | None = 0.0,
    stop: float | None = None,
    strictly_increasing: bool = True,
    min_size: int = 1,
) -> np.ndarray:
    """Output or sample times: a finite 1-D array, sorted, inside ``[start, stop]``.

    Values within ``1e-9 * max(1, |stop|)`` outside the interval (round-off of ``linspace``) are
    clipped into it; anything further out is refused.

    Parameters
    ----------
    value : array_like
        The times, 1-D.
    name, where : str
        The argument and the function, for messages.
    start, stop : float or None
        The interval the times must lie in (``None``: unbounded on that side); default ``[0, inf)``.
    strictly_increasing : bool, default True
        Refuse repeated times (otherwise non-decreasing is enough).
    min_size : int, default 1
        The fewest times accepted.

    Examples
    --------
    >>> check_time_grid([0.0, 0.5, 1.0], "timepts", where="simulate", stop=1.0)
    array([0. , 0.5, 1. ])
    >>> check_time_grid([0.0, 2.0, 1.0], "timepts", where="simulate", stop=2.0)
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: simulate: timepts must be strictly increasing; got 1.0 after ...
    >>> check_time_grid([0.0, 3.0], "timepts", where="simulate", stop=2.0)
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: simulate: timepts must lie in [0, 2] (the horizon); got 3.0 ...
    """
    times = check_array(value, name, where=where, ndim=1)
    if times.size < min_size:
        raise ArgumentError(where, name, f"at least {min_size} times", received_text=f"{times.size}")
    steps = np.diff(times)
    bad = steps <= 0 if strictly_increasing else steps < 0
    if np.any(bad):
        k = int(np.argmax(bad)) + 1
        order = "strictly increasing" if strictly_increasing else "sorted (non-decreasing)"
        raise ArgumentError(
            where,
            name,
            order,
            received_text=f"{describe(times[k])} after {describe(times[k - 1])} at index {k}",
        )
    low = -np.inf if start is None else float(start)
    high = np.inf if stop is None else float(stop)
    slack = 1e-9 * max(1.0, abs(low) if np.isfinite(low) else 0.0, abs(high) if np.isfinite(high) else 0.0)
    outside = (times < low - slack) | (times > high + slack)
    if np.any(outside):
        k = int(np.argmax(outside))
        span = f"[{low:g}, {high:g}]"
        raise ArgumentError(
            where,
            name,
            f"in {span} (the horizon)",
            received_text=f"{describe(times[k])} at index {k}",
            verb="must lie",
        )
    return np.clip(times, low, high)


# ----------------------------------------------------------------------------- parameters
def _assumption_checks(symbol: sp.Symbol) -> list[tuple[str, Callable[[float], bool]]]:
    checks = []
    if symbol.is_positive:
        checks.append(("positive", lambda v: v > 0))
    elif symbol.is_nonnegative:
        checks.append(("non-negative", lambda v: v >= 0))
    if symbol.is_negative:
        checks.append(("negative", lambda v: v < 0))
    elif symbol.is_nonpositive:
        checks.append(("non-positive", lambda v: v <= 0))
    if symbol.is_zero is False and not (symbol.is_positive or symbol.is_negative):
        checks.append(("non-zero", lambda v: v != 0))
    if symbol.is_integer:
        checks.append(("an integer", lambda v: v == int(v)))
    return checks


def check_parameter_value(value, symbol: sp.Symbol, name: str, *, where: str) -> float:
    """One parameter value: a finite real number consistent with the symbol's assumptions.

    A symbol declared ``positive=True`` (like the car's wheelbase ``l``) refuses 0 and negative
    values, whether they come at construction or as a call-time override.

    Examples
    --------
    >>> import sympy as sp
    >>> check_parameter_value(0.0, sp.Symbol("l", positive=True), "parameters['l']", where="car.rhs")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: car.rhs: parameters['l'] must be positive (l is declared ...
    """
    number = check_scalar(value, name, where=where)
    for text, ok in _assumption_checks(symbol):
        if not ok(number):
            raise ArgumentError(where, name, f"{text} ({symbol} is declared {text})", value)
    return number


def check_parameters(
    overrides,
    defaults: Mapping[sp.Symbol, float],
    name: str = "parameters",
    *,
    where: str,
    owner: str = "",
) -> dict[sp.Symbol, float]:
    """All parameter values: ``defaults`` updated by ``overrides`` (keys: symbols or their names).

    Every override is checked exactly like a construction-time value
    (:func:`check_parameter_value`); unknown names are refused.

    Parameters
    ----------
    overrides : mapping or None
        Call-time values, keyed by the parameter symbols or their names.
    defaults : mapping of sympy.Symbol to float
        The owner's parameters and their default values.
    name : str, default "parameters"
        The argument, for messages.
    where : str
        The function, for messages.
    owner : str, optional
        Who owns the parameters, for the message (default ``where``).

    Returns
    -------
    dict of sympy.Symbol to float
        One entry per parameter, in the order of ``defaults``.

    Examples
    --------
    >>> import sympy as sp
    >>> l = sp.Symbol("l", positive=True)
    >>> check_parameters({"l": 2}, {l: 1.0}, where="car.rhs")
    {l: 2.0}
    >>> check_parameters({"wheelbase": 2}, {l: 1.0}, where="car.rhs", owner="car")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: car.rhs: parameters must name the parameters of car (l); got ...
    >>> check_parameters({"l": float("nan")}, {l: 1.0}, where="car.rhs")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: car.rhs: parameters['l'] must be a finite real number; got nan
    """
    values = dict(defaults)
    if overrides is None:
        return values
    if not isinstance(overrides, Mapping):
        raise ArgumentTypeError(where, name, "a mapping of parameter names to numbers (or None)", overrides)
    known = ", ".join(str(p) for p in defaults) or "none"
    for key, value in overrides.items():
        if isinstance(key, sp.Symbol):
            match = [p for p in defaults if p == key] or [p for p in defaults if p.name == key.name]
        elif isinstance(key, str):
            match = [p for p in defaults if p.name == key]
        else:
            raise ArgumentTypeError(where, f"{name} key", "a parameter symbol or its name", key)
        if not match:
            who = owner or where
            raise ArgumentError(
                where,
                name,
                f"the parameters of {who} ({known})",
                str(key),
                verb="must name",
                detail=f"{who} has no parameter {str(key)!r}",
            )
        symbol = match[0]
        values[symbol] = check_parameter_value(value, symbol, f"{name}[{symbol.name!r}]", where=where)
    return values


def check_parameter_vector(
    overrides, defaults: Mapping[sp.Symbol, float], name: str = "parameters", *, where: str, owner: str = ""
) -> np.ndarray:
    """The parameter values in the order of ``defaults``, overrides checked (:func:`check_parameters`).

    Parameters
    ----------
    overrides, defaults, name, where, owner
        As for :func:`check_parameters`.

    Returns
    -------
    numpy.ndarray
        One float per parameter.

    Examples
    --------
    >>> import sympy as sp
    >>> a, b = sp.symbols("a b")
    >>> check_parameter_vector({"b": 3}, {a: 1.0, b: 2.0}, where="f")
    array([1., 3.])
    """
    values = check_parameters(overrides, defaults, name, where=where, owner=owner)
    return np.array([values[p] for p in defaults], dtype=float)


def check_parameter_mapping(value, name: str = "parameters", *, where: str) -> dict[sp.Symbol, float]:
    """Construction-time parameters: a mapping of sympy Symbols to values (:func:`check_parameter_value`).

    Parameters
    ----------
    value : mapping of sympy.Symbol to float, or None
        The parameters and their default values (``None`` for none).
    name : str, optional
        The argument's name in messages (default ``"parameters"``).
    where : str
        The function that checks, for messages.

    Returns
    -------
    dict of sympy.Symbol to float
        The values as floats, in the given order.

    Examples
    --------
    >>> import sympy as sp
    >>> l = sp.Symbol("l", positive=True)
    >>> check_parameter_mapping({l: 2}, where="car")
    {l: 2.0}
    >>> check_parameter_mapping({"l": 2}, where="car")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentTypeError: car: parameters must be keyed by sympy Symbols; got ...
    """
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ArgumentTypeError(where, name, "a mapping of sympy Symbols to numbers", value)
    out = {}
    for p, number in value.items():
        if not isinstance(p, sp.Symbol):
            raise ArgumentTypeError(where, name, "keyed by sympy Symbols", p)
        out[p] = check_parameter_value(number, p, f"{name}[{p.name!r}]", where=where)
    return out


# ----------------------------------------------------------------------------- symbols, expressions
_SHOWN_ASSUMPTIONS = ("real", "positive", "negative", "nonnegative", "nonzero", "integer", "commutative")


def check_symbol_sequence(
    value, name: str, *, where: str, nonempty: bool = False, distinct: bool = False
) -> tuple[sp.Symbol, ...]:
    """A sequence of sympy Symbols (not names, not a bare symbol), as a tuple.

    Parameters
    ----------
    value : sequence of sympy.Symbol
        The symbols.
    name : str
        The argument's name in messages.
    where : str
        The function that checks, for messages.
    nonempty : bool, optional
        Refuse an empty sequence (default False).
    distinct : bool, optional
        Refuse repeated symbols (default False).

    Returns
    -------
    tuple of sympy.Symbol

    Examples
    --------
    >>> import sympy as sp
    >>> check_symbol_sequence(sp.symbols("x y"), "states", where="f")
    (x, y)
    >>> check_symbol_sequence(["x"], "states", where="f")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentTypeError: f: states[0] must be a sympy Symbol ...
    """
    if isinstance(value, (str, bytes, sp.Basic)) or not isinstance(value, Iterable):
        raise ArgumentTypeError(where, name, "a sequence of sympy Symbols", value)
    value = tuple(value)
    if nonempty and not value:
        raise ArgumentError(where, name, "a non-empty sequence (a system needs at least one state)", ())
    for i, s in enumerate(value):
        if not isinstance(s, sp.Symbol):
            raise ArgumentTypeError(where, f"{name}[{i}]", "a sympy Symbol (states must be sympy Symbols)", s)
    if distinct and len(set(value)) != len(value):
        raise ArgumentError(where, name, "distinct symbols", value)
    return value


def check_name_sequence(value, name: str, *, where: str) -> tuple[str, ...]:
    """A sequence of non-empty strings (input names), refusing a bare string.

    Parameters
    ----------
    value : sequence of str
        The names.
    name : str
        The argument's name in messages.
    where : str
        The function that checks, for messages.

    Returns
    -------
    tuple of str

    Examples
    --------
    >>> check_name_sequence(["v", "omega"], "inputs", where="f")
    ('v', 'omega')
    >>> check_name_sequence("v", "inputs", where="f")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentTypeError: f: inputs must be a sequence of strings; got ...
    """
    if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
        raise ArgumentTypeError(where, name, "a sequence of strings", value)
    value = tuple(value)
    for i, v in enumerate(value):
        if not isinstance(v, str) or not v:
            raise ArgumentTypeError(where, f"{name}[{i}]", "a non-empty string", v)
    return value


def _assumption_text(symbol: sp.Symbol) -> str:
    given = symbol.assumptions0
    shown = [f"{k}={given[k]}" for k in _SHOWN_ASSUMPTIONS if given.get(k) is not None and k != "commutative"]
    return ", ".join(shown) or "none"


def check_symbols(
    states,
    name: str,
    *,
    where: str,
    expressions: Iterable = (),
    distinct: bool = True,
    allow_empty: bool = False,
) -> tuple[sp.Symbol, ...]:
    """Coordinates given as sympy symbols or names, matched by name to the symbols of ``expressions``.

    A name (``"theta"``) becomes the symbol of that name used by the expressions (with its
    assumptions, for example ``real=True``), so that differentiating by it works.  A symbol whose
    name matches a symbol of the expressions with different assumptions is refused: sympy would
    treat them as unrelated and every derivative would silently be zero.

    Parameters
    ----------
    states : sequence of sympy.Symbol or str
        The coordinates.
    name, where : str
        The argument and the function, for messages.
    expressions : iterable of sympy expressions or matrices, optional
        Whose symbols names are matched to.
    distinct : bool, default True
        Refuse a coordinate given twice.
    allow_empty : bool, default False
        Accept an empty sequence.

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol("x", real=True)
    >>> check_symbols(("x", "y"), "states", where="bracket", expressions=[x + 1])
    (x, y)
    >>> _[0] == x
    True
    >>> check_symbols((sp.Symbol("x"),), "states", where="bracket", expressions=[x + 1])
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: bracket: states[0] must be the symbol x the expressions use ...
    """
    if isinstance(states, (str, sp.Basic)) or not isinstance(states, Iterable):
        raise ArgumentTypeError(where, name, "a sequence of sympy Symbols or their names", states)
    states = tuple(states)
    if not states and not allow_empty:
        raise ArgumentError(where, name, "a non-empty sequence of symbols", states)
    free: dict[str, list[sp.Symbol]] = {}
    for e in expressions:
        for s in getattr(e, "free_symbols", ()):
            if isinstance(s, sp.Symbol):
                free.setdefault(s.name, [])
                if s not in free[s.name]:
                    free[s.name].append(s)
    resolved = []
    for i, s in enumerate(states):
        label = f"{name}[{i}]"
        if isinstance(s, str):
            if not s.isidentifier():
                raise ArgumentError(where, label, "the name of a symbol (an identifier)", s)
            used = free.get(s, [])
            if len(used) > 1:
                raise ArgumentError(
                    where,
                    label,
                    "an unambiguous name",
                    s,
                    detail=f"the expressions use {len(used)} symbols named {s}",
                )
            resolved.append(used[0] if used else sp.Symbol(s))
        elif isinstance(s, sp.Symbol):
            used = free.get(s.name, [])
            if used and s not in used:
                raise ArgumentError(
                    where,
                    label,
                    f"the symbol {s.name} the expressions use (assumptions: {_assumption_text(used[0])})",
                    received_text=f"a different symbol {s.name} (assumptions: {_assumption_text(s)})",
                    detail="pass the model's own symbols, for example system.states, or their names",
                )
            resolved.append(s)
        else:
            raise ArgumentTypeError(where, label, "a sympy Symbol or its name", s)
    if distinct and len(set(resolved)) != len(resolved):
        raise ArgumentError(where, name, "distinct symbols", states)
    return tuple(resolved)


def _refuse_non_finite(expr, name: str, where: str) -> None:
    if expr.has(*_NON_FINITE_SYMPY):
        raise ArgumentError(where, name, "finite expressions (no zoo, oo or nan)", expr)


def _contains_text(value, depth: int = 0) -> bool:
    if isinstance(value, (str, bytes, np.str_)):
        return True
    if depth > 3:
        return False
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "USO" and any(_contains_text(v, depth + 1) for v in value.ravel()[:1000])
    if isinstance(value, (list, tuple)):
        return any(_contains_text(v, depth + 1) for v in value)
    return False


def check_expression(value, name: str, *, where: str) -> sp.Expr:
    """A scalar sympy expression (numbers are accepted; strings and matrices are not).

    Parameters
    ----------
    value : sympy expression or number
        Strings are refused (sympy would parse them into symbols without
        assumptions); a 1 x 1 matrix is taken as its entry.
    name, where : str
        The argument and the function, for messages.

    Examples
    --------
    >>> import sympy as sp
    >>> check_expression(sp.Matrix([1, 2]), "h", where="lie_derivative")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: lie_derivative: h must be a scalar expression; got a matrix ...
    """
    if isinstance(value, (str, bytes)):
        raise ArgumentTypeError(
            where,
            name,
            "a sympy expression (strings are not parsed: their symbols would lack assumptions)",
            value,
        )
    if isinstance(value, (sp.MatrixBase, np.ndarray, list, tuple)):
        shape = getattr(value, "shape", None) or np.shape(np.asarray(value, dtype=object))
        if int(np.prod(shape)) == 1:
            value = sp.Matrix(value)[0]
        else:
            raise ArgumentError(
                where,
                name,
                "a scalar expression",
                received_text=f"a matrix of shape {tuple(shape)}",
                detail="apply the function to each entry",
            )
    if isinstance(value, (bool, np.bool_)) or value is None:
        raise ArgumentTypeError(where, name, "a sympy expression", value)
    try:
        expr = sp.sympify(value, strict=True)
    except (sp.SympifyError, TypeError, ValueError):
        raise ArgumentTypeError(where, name, "a sympy expression", value) from None
    if not isinstance(expr, sp.Expr):
        raise ArgumentTypeError(where, name, "a sympy expression", value)
    _refuse_non_finite(expr, name, where)
    return expr


def check_matrix(
    value,
    name: str,
    *,
    where: str,
    shape: tuple[int | None, int | None] | None = None,
    square: bool = False,
    column: bool = False,
    shape_meaning: str | None = None,
) -> sp.Matrix:
    """A sympy matrix (from a Matrix, nested lists or a numpy array) with finite entries.

    ``column=True`` accepts a flat list for an (n, 1) column.  ``shape`` entries may be None;
    ``shape_meaning`` says what the shape means in messages (for example ``"one row per state (3)"``).

    Parameters
    ----------
    value : sympy.Matrix, nested lists or numpy.ndarray
        The matrix; entries must be finite sympy expressions or numbers.
    name, where : str
        The argument and the function, for messages.
    shape : (int or None, int or None), optional
        The expected shape; None for any size along that axis.
    square : bool, default False
        Require as many rows as columns.
    column : bool, default False
        Accept a flat sequence as an (n, 1) column.
    shape_meaning : str, optional
        What ``shape`` means, for the message: ``"one row per state (3)"`` gives "must be a matrix
        with one row per state (3)" instead of "must be a matrix of shape (3, N)".

    Examples
    --------
    >>> import sympy as sp
    >>> check_matrix([[1, 0], [0, 1]], "A", where="kalman_matrix", square=True).shape
    (2, 2)
    >>> check_matrix([[1, 0]], "A", where="kalman_matrix", square=True)
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: kalman_matrix: A must be a square matrix; got a matrix of ...
    >>> check_matrix("x", "A", where="kalman_matrix")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentTypeError: kalman_matrix: A must be a sympy Matrix or nested lists ...
    >>> check_matrix([[1, 0]], "G", where="f", shape=(3, None), shape_meaning="one row per state (3)")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: f: G must be a matrix with one row per state (3); got a matrix ...
    """
    expected = "a sympy Matrix or nested lists of expressions"
    if value is None or isinstance(value, (str, bytes, dict, set)) or callable(value):
        raise ArgumentTypeError(where, name, expected, value)
    if _contains_text(value):  # sympy would parse "a" into a symbol without assumptions
        raise ArgumentTypeError(where, name, expected, value, detail="strings are not parsed")
    if isinstance(value, np.ndarray) and value.dtype.kind == "c":
        raise ArgumentError(where, name, "real entries", received_text="complex values")
    try:
        matrix = sp.Matrix(value)
    except Exception:  # sympy raises many kinds here (TypeError, ValueError, SympifyError, ...)
        raise ArgumentTypeError(where, name, expected, value) from None
    for entry in matrix:
        if isinstance(entry, str) or not isinstance(entry, sp.Expr):
            raise ArgumentTypeError(where, name, expected, value, detail=f"entry {describe(entry)}")
    _refuse_non_finite(matrix, name, where)
    received = f"a matrix of shape {matrix.shape}"
    if square and matrix.shape[0] != matrix.shape[1]:
        raise ArgumentError(where, name, "a square matrix", received_text=received)
    if shape is not None:
        rows, cols = shape
        if (rows is not None and matrix.shape[0] != rows) or (cols is not None and matrix.shape[1] != cols):
            want = "(" + ", ".join("N" if d is None else str(d) for d in shape) + ")"
            expected = f"a matrix with {shape_meaning}" if shape_meaning else f"a matrix of shape {want}"
            raise ArgumentError(where, name, expected, received_text=received)
    return matrix


# ----------------------------------------------------------------------------- objects
def check_callable(value, name: str, *, where: str, expected: str = "a callable") -> Callable:
    """A callable (function, lambda, object with ``__call__``).

    Parameters
    ----------
    value : object
        The callable to check.
    name, where : str
        The argument and the function, for messages.
    expected : str, default "a callable"
        What the message says is expected.

    Examples
    --------
    >>> check_callable(3.0, "q_ref", where="along_reference", expected="a callable of time t")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentTypeError: along_reference: q_ref must be a callable of time t; got 3.0
    """
    if not callable(value):
        raise ArgumentTypeError(where, name, expected, value)
    return value


def check_returned(value, name: str, *, where: str, shape: Sequence | None = None, finite: bool = True):
    """What a user's callable returned (``name`` says the call, for example ``"q_ref(1.5)"``).

    Parameters
    ----------
    value : array_like
        What the callable returned.
    name : str
        The call, for messages (``"q_ref(1.5)"``).
    where : str
        The function, for messages.
    shape : tuple, optional
        Expected shape, as in :func:`check_array`.
    finite : bool, default True
        Refuse ``nan`` and ``inf``.

    Examples
    --------
    >>> check_returned([0.0, float("nan")], "v_ref(0.5)", where="LTVLinearization.A", shape=(2,))
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: LTVLinearization.A: v_ref(0.5) must be finite; got a ...
    """
    return check_array(value, name, where=where, shape=shape, finite=finite)


def check_field_names(changes, cls, *, where: str) -> dict:
    """Keyword arguments that must all be fields of the dataclass ``cls`` (for ``with_``-style copies).

    :func:`check_keywords` with the constructor of ``cls``: only the fields it takes (``init=True``).

    Parameters
    ----------
    changes : mapping
        The keyword arguments.
    cls : dataclass type
        Whose fields are allowed.
    where : str
        The function, for messages.

    Returns
    -------
    dict
        ``changes`` unchanged.

    Examples
    --------
    >>> from dataclasses import dataclass
    >>> @dataclass
    ... class P:
    ...     noise: float = 0.0
    >>> check_field_names({"noise": 1.0}, P, where="f")
    {'noise': 1.0}
    >>> check_field_names({"temperature": 3}, P, where="f")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentTypeError: f: temperature is not a keyword of P (it takes noise)
    """
    return check_keywords(changes, cls, where=where, of=cls.__name__)


def check_instance(value, name: str, *, where: str, types, expected: str | None = None):
    """``value`` if it is an instance of ``types``; else an :class:`ArgumentTypeError`.

    Parameters
    ----------
    value : object
        The object to check.
    name, where : str
        The argument and the function, for messages.
    types : type or tuple of types
        The accepted types.
    expected : str, optional
        What the message says is expected (default: the types' names).

    Examples
    --------
    >>> check_instance("auv", "system", where="accessibility", types=int, expected="a DriftlessSystem")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentTypeError: accessibility: system must be a DriftlessSystem; got 'auv'
    """
    if not isinstance(value, types):
        if expected is None:
            names = [t.__name__ for t in (types if isinstance(types, tuple) else (types,))]
            expected = "a " + " or ".join(names)
        raise ArgumentTypeError(where, name, expected, value)
    return value


def check_rng(value, name: str = "rng", *, where: str):
    """A numpy random generator (``np.random.default_rng(seed)``) or a legacy ``RandomState``.

    Parameters
    ----------
    value : numpy.random.Generator or numpy.random.RandomState
        The generator (a seed is refused: pass ``np.random.default_rng(seed)``).
    name : str, default "rng"
        The argument, for messages.
    where : str
        The function, for messages.

    Examples
    --------
    >>> check_rng(0, where="sample_states")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentTypeError: sample_states: rng must be a numpy random Generator ...
    """
    if isinstance(value, (np.random.Generator, np.random.RandomState)):
        return value
    raise ArgumentTypeError(
        where, name, "a numpy random Generator (for example np.random.default_rng(0))", value
    )


# ----------------------------------------------------------------------------- gains
def check_hurwitz(coefficients, name: str, *, where: str, received=None) -> np.ndarray:
    """Monic characteristic-polynomial coefficients (highest power first, leading 1 omitted) that are
    finite and Hurwitz (every root in the open left half-plane).

    Use it on gains computed from poles: extreme poles give infinite or ``nan`` gains (the
    polynomial's coefficients overflow), which must be refused before any simulation.

    Parameters
    ----------
    coefficients : array_like
        ``k_1 .. k_n`` of ``s^n + k_1 s^(n-1) + ... + k_n``.
    name, where : str
        The argument and the function, for messages.
    received : object, optional
        What the message shows as received (for example the poles the gains were computed from);
        default the coefficients.

    Examples
    --------
    >>> check_hurwitz([4.0, 4.0], "poles", where="chain_gains_from_poles")  # s^2 + 4 s + 4
    array([4., 4.])
    >>> check_hurwitz([float("inf"), float("inf")], "poles", where="ApproximateLinearization",
    ...               received=[-1e300, -1e300])
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: ApproximateLinearization: poles must give finite Hurwitz gains ...
    """
    k = np.asarray(coefficients, dtype=float)
    shown = received if received is not None else k
    expected = "finite Hurwitz gains (poles with negative real parts, |pole| below about 1e150)"
    if not np.all(np.isfinite(k)):
        raise ArgumentError(
            where, name, expected, shown, verb="must give", detail=f"the gains are {describe(k)}"
        )
    with np.errstate(all="ignore"):
        roots = np.roots(np.concatenate([[1.0], k])) if k.size else np.array([])
    if not (np.all(np.isfinite(roots)) and np.all(roots.real < 0)):
        raise ArgumentError(
            where, name, expected, shown, verb="must give", detail=f"the gains {describe(k)} are not Hurwitz"
        )
    return k


# ----------------------------------------------------------------------------- keywords
def keyword_names(target: Callable) -> tuple[str, ...] | None:
    """The names ``target`` accepts as keywords (a function, a class or a dataclass); ``None``: any name.

    Parameters
    ----------
    target : callable
        A function or a class (its constructor's parameters; a dataclass's ``init`` fields).

    Returns
    -------
    tuple of str or None
        ``None`` when ``target`` itself takes ``**kwargs``.

    Examples
    --------
    >>> def f(a, b=1, *args, c=2):
    ...     pass
    >>> keyword_names(f)
    ('a', 'b', 'c')
    """
    import inspect

    parameters = inspect.signature(target).parameters.values()
    if any(p.kind is p.VAR_KEYWORD for p in parameters):
        return None
    return tuple(p.name for p in parameters if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY))


def check_keywords(
    options: Mapping[str, object],
    accepted: Callable | Iterable[str],
    *,
    where: str,
    exclude: Iterable[str] = (),
    of: str | None = None,
) -> dict[str, object]:
    """The keyword options ``options`` (a ``**kwargs``) if ``accepted`` takes every one of them.

    A function that passes its ``**kwargs`` on to another (or to a dataclass's constructor) checks them
    here first, so that a misspelt keyword is refused with a library error naming it and the caller,
    instead of failing deep inside (or, worse, being ignored).

    Parameters
    ----------
    options : mapping of str to object
        The keywords received.
    accepted : callable or iterable of str
        Where they go (its keywords, see :func:`keyword_names`), or the accepted names themselves.
    where : str
        The function that checks, for messages.
    exclude : iterable of str, optional
        Keywords of ``accepted`` that the caller sets itself, so that they may not be given.
    of : str, optional
        What takes the keywords, in messages (default the name of ``accepted``).

    Returns
    -------
    dict of str to object
        A copy of ``options``.

    Raises
    ------
    ArgumentTypeError
        A ``TypeError``, for the first keyword not accepted; ``argument`` is that keyword.

    Examples
    --------
    >>> def simulate(t_final, *, rtol=1e-8, atol=1e-10):
    ...     pass
    >>> check_keywords({"rtol": 1e-6}, simulate, where="run")
    {'rtol': 1e-06}
    >>> check_keywords({"rtoll": 1e-6}, simulate, where="run")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentTypeError: run: rtoll is not a keyword of simulate (... 'rtol'?)
    >>> check_keywords({"t_final": 1.0}, simulate, where="run", exclude=("t_final",))
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentTypeError: run: t_final is not a keyword of simulate here (run sets it)
    """
    import difflib

    if not isinstance(options, Mapping):
        raise ArgumentTypeError(where, "options", "a mapping of keywords to values", options)
    if callable(accepted) and not isinstance(accepted, (str, bytes)):
        names = keyword_names(accepted)
        label = of or getattr(accepted, "__qualname__", None) or repr(accepted)
    else:
        names = tuple(accepted)
        label = of or "this function"
    excluded = set(exclude)
    for key in options:
        if key in excluded:
            raise ArgumentTypeError(
                where, str(key), f"a keyword of {label} here", verb="is not", detail=f"{where} sets it"
            )
        if names is not None and key not in names:
            known = [n for n in names if n not in excluded]
            close = difflib.get_close_matches(str(key), known, n=1)
            hint = f"did you mean {close[0]!r}?" if close else f"it takes {', '.join(known) or 'none'}"
            raise ArgumentTypeError(where, str(key), f"a keyword of {label}", verb="is not", detail=hint)
    return dict(options)
