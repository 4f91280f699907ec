"""Lie calculus on vector fields given as sympy columns.

Convention (seed eq. (2.10)): for vector fields f, g on R^n,

    [f, g](q) = (dg/dq) f(q) - (df/dq) g(q),

so that flowing along f, g, -f, -g for a time eps each moves the state by eps^2 [f, g] + O(eps^3).
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from .errors import ArgumentError
from .validation import check_bool, check_expression, check_integer, check_matrix, check_symbols

__all__ = ["ad", "bracket", "lie_derivative", "simplify_field"]


def _column(field, states: Sequence[sp.Symbol], name: str, where: str) -> sp.Matrix:
    column = check_matrix(field, name, where=where, column=True)
    if column.shape != (len(states), 1):
        raise ArgumentError(
            where,
            name,
            f"a vector field on the {len(states)} states: a column of shape ({len(states)}, 1)",
            received_text=f"shape {column.shape}",
        )
    return column


def _fields_and_states(fields: dict, states, where: str) -> tuple[list[sp.Matrix], tuple[sp.Symbol, ...]]:
    """Fields as sympy columns and the states matched to their symbols by name (see check_symbols)."""
    matrices = {name: check_matrix(f, name, where=where, column=True) for name, f in fields.items()}
    symbols = check_symbols(states, "states", where=where, expressions=list(matrices.values()))
    return [_column(m, symbols, name, where) for name, m in matrices.items()], symbols


def simplify_field(field: sp.Matrix) -> sp.Matrix:
    """Simplify every entry of a vector field (trigonometric identities included).

    Parameters
    ----------
    field : sympy.Matrix or sequence of expressions
        The field (any shape); zero entries are kept as they are.

    Returns
    -------
    sympy.Matrix
        The field with each entry passed through ``sympy.simplify`` and ``sympy.trigsimp``.

    Examples
    --------
    >>> import sympy as sp
    >>> th = sp.Symbol("theta")
    >>> simplify_field(sp.Matrix([sp.sin(th) ** 2 + sp.cos(th) ** 2, 0, 2 * sp.sin(th) * sp.cos(th)])).T
    Matrix([[1, 0, sin(2*theta)]])
    """
    field = check_matrix(field, "field", where="simplify_field")
    return field.applyfunc(lambda e: sp.trigsimp(sp.simplify(e)) if e != 0 else e)


def bracket(f, g, states: Sequence[sp.Symbol], *, simplify: bool = True) -> sp.Matrix:
    """The Lie bracket ``[f, g] = (dg/dq) f - (df/dq) g`` (seed eq. (2.10)).

    Parameters
    ----------
    f, g : column vectors
        Vector fields, each of shape (n, 1) in the symbols ``states``.
    states : sequence of sympy.Symbol or str
        The coordinates q.  Names are matched to the symbols of f and g (with their
        assumptions); a symbol whose name the fields use with other assumptions is refused,
        since sympy would differentiate by an unrelated symbol and return zero.
    simplify : bool, optional
        Simplify the result (default True).

    Examples
    --------
    Unicycle (seed eq. (2.17)): the bracket of driving and turning is the sideways direction.

    >>> import sympy as sp
    >>> x, y, th = sp.symbols("x y theta")
    >>> g1 = sp.Matrix([sp.cos(th), sp.sin(th), 0]); g2 = sp.Matrix([0, 0, 1])
    >>> bracket(g1, g2, (x, y, th)).T
    Matrix([[sin(theta), -cos(theta), 0]])
    >>> bracket(g1, g2, ("x", "y", "theta")).T  # names are matched to the fields' symbols
    Matrix([[sin(theta), -cos(theta), 0]])
    >>> bracket(g1, g2, sp.symbols("x y theta", real=True))
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: bracket: states[2] must be the symbol theta the expressions ...
    """
    where = "bracket"
    simplify = check_bool(simplify, "simplify", where=where)
    (f, g), states = _fields_and_states({"f": f, "g": g}, states, where)
    return _bracket(f, g, states, simplify)


def _bracket(f: sp.Matrix, g: sp.Matrix, states: tuple[sp.Symbol, ...], simplify: bool) -> sp.Matrix:
    result = g.jacobian(states) * f - f.jacobian(states) * g
    return simplify_field(result) if simplify else result


def ad(f, g, states: Sequence[sp.Symbol], k: int = 1, *, simplify: bool = True) -> sp.Matrix:
    """The iterated bracket ``ad_f^k g = [f, [f, ... [f, g]]]`` with ``ad_f^0 g = g``.

    Parameters
    ----------
    f, g : column vectors
        Vector fields, each of shape (n, 1) in the symbols ``states``.
    states : sequence of sympy.Symbol or str
        The coordinates q, matched to the fields' symbols as in :func:`bracket`.
    k : int, default 1
        How many times to bracket with ``f`` (non-negative; 0 returns ``g``).
    simplify : bool, optional
        Simplify after each bracket (default True).

    Examples
    --------
    >>> import sympy as sp
    >>> a, b, c = sp.symbols("a b c")
    >>> f = sp.Matrix([1, 0, 0]); g = sp.Matrix([0, 1, a])
    >>> ad(f, g, (a, b, c), 1).T
    Matrix([[0, 0, 1]])
    >>> ad(f, g, (a, b, c), 2).T
    Matrix([[0, 0, 0]])
    """
    where = "ad"
    k = check_integer(k, "k", where=where, minimum=0)
    simplify = check_bool(simplify, "simplify", where=where)
    (f, result), states = _fields_and_states({"f": f, "g": g}, states, where)
    for _ in range(k):
        result = _bracket(f, result, states, simplify)
    return result


def lie_derivative(h, f, states: Sequence[sp.Symbol], order: int = 1) -> sp.Expr:
    """The Lie derivative ``L_f h = (dh/dq) f`` of a scalar function, applied ``order`` times.

    ``h`` must be a scalar expression (for a vector of functions, take the derivative of each
    entry); ``states`` are matched to the symbols of h and f like in :func:`bracket`.

    Parameters
    ----------
    h : sympy expression
        The scalar function.
    f : column vector
        The vector field, of shape (n, 1).
    states : sequence of sympy.Symbol or str
        The coordinates q.
    order : int, default 1
        How many times to differentiate along ``f`` (non-negative; 0 returns ``h``).  Each step's
        result is expanded.

    Examples
    --------
    >>> import sympy as sp
    >>> x, y, th = sp.symbols("x y theta")
    >>> g1 = sp.Matrix([sp.cos(th), sp.sin(th), 0])
    >>> lie_derivative(x * y, g1, (x, y, th))
    x*sin(theta) + y*cos(theta)
    >>> lie_derivative(th, g1, (x, y, th), order=0)
    theta
    """
    where = "lie_derivative"
    order = check_integer(
        order, "order (of a Lie derivative, a non-negative integer)", where=where, minimum=0
    )
    result = check_expression(h, "h", where=where)
    f = check_matrix(f, "f", where=where, column=True)
    states = check_symbols(states, "states", where=where, expressions=[result, f])
    f = _column(f, states, "f", where)
    for _ in range(order):
        gradient = sp.Matrix([result]).jacobian(states)
        result = sp.expand((gradient * f)[0, 0])
    return result
