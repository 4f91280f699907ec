"""The singularity guard, written once: where a model is undefined, and the refusal that says so.

A singular quantity ``d`` is a scalar that must stay away from zero (a denominator factor of a
model's fields, the ``cos(theta)`` of a chart, the ``1 + trace(R)`` of a rotation's logarithm).
Every place that evaluates one - numeric evaluation of a system, the chained-form maps, the start of
an open- or closed-loop simulation, the numeric rank of brackets - asks :func:`refuse_singular` to
find the first value within a threshold and raise one
:class:`~nonholonomic.core.errors.SingularConfigurationError`
that names the condition, the value, the states, the batch row and (in a simulation) the time.

Two thresholds, one per use:

* :data:`DEFAULT_SINGULAR_TOLERANCE` (1e-6): numeric evaluation is refused where ``|d| < 1e-6``;
* :data:`DEFAULT_EVENT_MARGIN` (1e-3): simulations stop with a terminal event at ``d = ±1e-3`` (signed, so a
  step cannot jump over it), and refuse to start within it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from .errors import SingularConfigurationError

__all__ = [
    "DEFAULT_EVENT_MARGIN",
    "DEFAULT_SINGULAR_TOLERANCE",
    "Condition",
    "Singularity",
    "first_violation",
    "refuse_singular",
    "start_sides",
]

#: Default distance to a singular set below which numeric evaluation is refused: a field is
#: treated as undefined where one of its denominators satisfies ``|d(q)| < 1e-6``.
DEFAULT_SINGULAR_TOLERANCE = 1e-6

#: Default distance to a singular set at which a simulation stops (a signed terminal event at
#: ``d(q) = ±1e-3``) and within which it refuses to start.
DEFAULT_EVENT_MARGIN = 1e-3

#: What a closed loop's refusal of its start says to do (names the arguments concerned).
START_HINT = "move initial_state away from it or lower event_margin"


@dataclass(frozen=True)
class Condition:
    """One singular quantity and the words for it.

    Parameters
    ----------
    description : str
        The condition, for example ``"cos(theta) = 0"`` (where the quantity vanishes) or
        ``"cos(psi) > 0"`` (a domain that must hold).
    quantity : str
        The quantity itself, for example ``"cos(theta)"``.
    states : tuple of str
        The states it depends on.

    Examples
    --------
    >>> Condition.from_inequality("1 + trace(R) > 0", ("phi", "theta")).quantity
    '1 + trace(R)'
    """

    description: str
    quantity: str
    states: tuple[str, ...] = ()

    @classmethod
    def from_inequality(cls, text: str, states: Sequence[str]) -> Condition:
        """A condition written as an inequality ``"q > 0"``, ``"q < c"`` or ``"q != 0"``.

        Parameters
        ----------
        text : str
            The inequality that must hold, for example ``"cos(psi) > 0"``.
        states : sequence of str
            The states it involves.

        Returns
        -------
        Condition
            Whose quantity is the left-hand side of ``text``.

        Examples
        --------
        >>> Condition.from_inequality("cos(psi) > 0", ("psi",))
        Condition(description='cos(psi) > 0', quantity='cos(psi)', states=('psi',))
        """
        quantity = text
        for operator in (" > ", " < ", " != "):
            quantity = quantity.split(operator)[0]
        return cls(text, quantity.strip(), tuple(states))


class Singularity(Condition):
    """A factor ``d(q)`` of a denominator of the model: the model is undefined where ``d = 0``.

    Parameters
    ----------
    expression : sympy.Expr
        The factor d(q), for example ``cos(theta)``.
    states : sequence of sympy.Symbol
        The model's states; those that ``expression`` depends on are kept.
    description : str, optional
        A sentence naming the condition (default ``"<expression> = 0"``).

    Attributes
    ----------
    expression : sympy.Expr
        The factor d(q).
    states : tuple of str
        The states it depends on.
    description : str
        A sentence naming the condition, for example ``"cos(theta) = 0"``.

    Examples
    --------
    >>> import sympy as sp
    >>> th, x = sp.symbols("theta x")
    >>> s = Singularity(sp.cos(th), (x, th))
    >>> s, s.states, s.quantity
    (Singularity('cos(theta) = 0'), ('theta',), 'cos(theta)')
    """

    expression: sp.Expr

    def __init__(self, expression: sp.Expr, states: Sequence[sp.Symbol], description: str = ""):
        expression = sp.sympify(expression)
        names = tuple(str(s) for s in states if s in expression.free_symbols)
        quantity = sp.sstr(expression)
        super().__init__(description or f"{quantity} = 0", quantity, names)
        object.__setattr__(self, "expression", expression)

    def __repr__(self) -> str:
        return f"Singularity({self.description!r})"


def first_violation(
    values: np.ndarray, threshold: float, *, signed: bool = False
) -> tuple[tuple[int, ...], int] | None:
    """The first entry of ``values`` (..., k) with ``|value| < threshold`` (or not finite).

    Parameters
    ----------
    values : numpy.ndarray
        Singular quantities, the last axis running over the conditions.
    threshold : float
        The distance to zero that is still accepted.
    signed : bool, optional
        Accept only ``value > threshold`` (a domain ``d > 0``) instead of ``|value| >= threshold``.

    Returns
    -------
    tuple or None
        ``(row, k)``: the batch index (a tuple, empty for one state) and the condition, or
        ``None`` when every value is at least ``threshold`` away from zero.

    Examples
    --------
    >>> import numpy as np
    >>> first_violation(np.array([[1.0, 0.5], [1.0, 1e-9]]), 1e-6)
    ((1,), 1)
    >>> first_violation(np.array([1.0, np.nan]), 1e-6)
    ((), 1)
    >>> first_violation(np.array([1.0, 2.0]), 1e-6) is None
    True
    >>> first_violation(np.array([1.0, -2.0]), 1e-6, signed=True)
    ((), 1)
    """
    values = np.asarray(values, dtype=float)
    bad = ~(values > threshold) if signed else ~(np.abs(values) >= threshold)  # nan counts as singular
    if not np.any(bad):
        return None
    *row, k = (int(i) for i in np.argwhere(bad)[0])
    return tuple(row), k


def refuse_singular(
    values: np.ndarray,
    conditions: Sequence[Condition],
    threshold: float,
    *,
    owner: str,
    what: str = "the vector fields are undefined where",
    shown: Sequence[tuple[str, float]] | None = None,
    hint: str = "",
    time: float | None = None,
    signed: bool = False,
) -> None:
    """Raise :class:`~nonholonomic.core.errors.SingularConfigurationError` for the first singular value, if
    any.

    Parameters
    ----------
    values : numpy.ndarray
        The singular quantities, shape ``(k,)`` for one state or ``(..., k)`` for a batch.
    conditions : sequence of Condition
        One per entry of the last axis of ``values``.
    threshold : float
        Values with ``|d| < threshold`` (or not finite) are refused.
    owner : str
        Who refuses (the system's or the function's name), the start of the message.
    what : str, optional
        The words before the condition (default ``"the vector fields are undefined where"``).
    shown : sequence of (str, float), optional
        State values to show, by name; or a callable ``(row, condition) -> pairs`` that gives them for
        the batch index and the condition refused.
    hint : str, optional
        A sentence appended to the message (what to do instead).
    time : float, optional
        The simulation time at which the value was met.
    signed : bool, optional
        The conditions are domains ``d > threshold`` (see :func:`first_violation`); the reason given is
        ``"<condition> fails"``.

    Returns
    -------
    None
        When no value is singular.

    Raises
    ------
    SingularConfigurationError
        Naming the condition, the value, the threshold, the states it involves and the row (for batches).

    Examples
    --------
    >>> import numpy as np
    >>> conditions = [Condition("cos(phi) = 0", "cos(phi)", ("phi",))]
    >>> refuse_singular(np.array([[0.5], [1e-9]]), conditions, 1e-6, owner="car")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.SingularConfigurationError: car: ... here cos(phi) = 1e-09 in row 1, ...
    """
    values = np.asarray(values, dtype=float)
    found = first_violation(values, threshold, signed=signed)
    if found is None:
        return
    row, k = found
    condition = conditions[k]
    reason = f"{condition.description} fails" if signed else condition.description
    batch = values.shape[:-1]
    row_index = int(np.ravel_multi_index(row, batch)) if row else None
    where_row = f" in row {row_index}" if row_index is not None else ""
    pairs = shown(row, condition) if callable(shown) else shown
    states_text = f" ({', '.join(f'{n} = {v:.10g}' for n, v in pairs)})" if pairs else ""
    when = f" at t = {time:.6g} s" if time is not None else ""
    message = (
        f"{owner}: {what} {reason}; here {condition.quantity} = {values[(*row, k)]:.3g}"
        f"{where_row}{when}{states_text}, tolerance {threshold:g}"
    )
    raise SingularConfigurationError(
        message + (f"; {hint}" if hint else ""),
        states=condition.states,
        reason=reason,
        row=row_index,
        time=time,
    )


def start_sides(
    values: np.ndarray | None,
    conditions: Sequence[Condition],
    margin: float,
    *,
    owner: str,
    hint: str = "start further away or lower event_margin",
) -> np.ndarray | None:
    """Signs of the singular quantities at the start of a run; refuse a start within ``margin``.

    A run keeps the sign each quantity has at its start until it meets the singular set, so a signed
    terminal event at ``d = side * margin`` cannot be stepped over.

    Parameters
    ----------
    values : numpy.ndarray or None
        The quantities at the initial state(s), shape ``(k,)`` or ``(N, k)``; ``None`` when the model
        has none.
    conditions : sequence of Condition
        One per quantity.
    margin : float
        The event margin.
    owner : str
        Who refuses, the start of the message.
    hint : str, optional
        What to do instead, appended to the message.

    Returns
    -------
    numpy.ndarray or None
        The signs, shaped like ``values``.

    Raises
    ------
    SingularConfigurationError
        If a quantity is within ``margin`` of zero at the start.

    Examples
    --------
    >>> import numpy as np
    >>> c = [Condition("cos(theta) = 0", "cos(theta)", ("theta",))]
    >>> start_sides(np.array([-0.5]), c, 1e-3, owner="auv")
    array([-1.])
    >>> start_sides(np.array([1e-4]), c, 1e-3, owner="auv")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.SingularConfigurationError: auv: the initial state is within the event ...
    """
    if values is None:
        return None
    values = np.asarray(values, dtype=float)
    refuse_singular(
        values,
        conditions,
        margin,
        owner=owner,
        what="the initial state is within the event margin of the singular set",
        hint=hint,
    )
    return np.sign(values)
