"""Lie calculus on vector fields given as sympy columns.

Convention (seed eq. (2.10)): for vector fields f, g on R^n,

    [f, g](q) = (dg/dq) f(q) - (df/dq) g(q),

so that flowing along f, g, -f, -g for a time eps each moves the state by eps^2 [f, g] + O(eps^3).
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

__all__ = ["ad", "bracket", "lie_derivative", "simplify_field"]


def _column(field, states: Sequence[sp.Symbol]) -> sp.Matrix:
    column = sp.Matrix(field)
    if column.shape != (len(states), 1):
        raise ValueError(
            f"a vector field on {len(states)} states must be a column of shape "
            f"({len(states)}, 1); got {column.shape}"
        )
    return column


def simplify_field(field: sp.Matrix) -> sp.Matrix:
    """Simplify every entry of a vector field (trigonometric identities included)."""
    return sp.Matrix(field).applyfunc(lambda e: sp.trigsimp(sp.simplify(e)) if e != 0 else e)


def bracket(f, g, states: Sequence[sp.Symbol], *, simplify: bool = True) -> sp.Matrix:
    """The Lie bracket ``[f, g] = (dg/dq) f - (df/dq) g`` (seed eq. (2.10)).

    Parameters
    ----------
    f, g : column vectors
        Vector fields, each of shape (n, 1) in the symbols ``states``.
    states : sequence of sympy.Symbol
        The coordinates q.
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
    """
    states = tuple(states)
    f = _column(f, states)
    g = _column(g, states)
    result = g.jacobian(states) * f - f.jacobian(states) * g
    return simplify_field(result) if simplify else result


def ad(f, g, states: Sequence[sp.Symbol], k: int = 1, *, simplify: bool = True) -> sp.Matrix:
    """The iterated bracket ``ad_f^k g = [f, [f, ... [f, g]]]`` with ``ad_f^0 g = g``.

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
    if k < 0 or int(k) != k:
        raise ValueError(f"the order of ad must be a non-negative integer; got {k!r}")
    result = _column(g, tuple(states))
    for _ in range(int(k)):
        result = bracket(f, result, states, simplify=simplify)
    return result


def lie_derivative(h, f, states: Sequence[sp.Symbol], order: int = 1) -> sp.Expr:
    """The Lie derivative ``L_f h = (dh/dq) f`` of a scalar function, applied ``order`` times.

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
    if order < 0 or int(order) != order:
        raise ValueError(f"the order of a Lie derivative must be a non-negative integer; got {order!r}")
    states = tuple(states)
    f = _column(f, states)
    result = sp.sympify(h)
    for _ in range(int(order)):
        gradient = sp.Matrix([result]).jacobian(states)
        result = sp.expand((gradient * f)[0, 0])
    return result
