"""Compile sympy matrices once into fast, broadcasting numpy functions.

Symbolic objects are turned into numeric callables with :func:`sympy.lambdify` (common
subexpression elimination on) exactly once; nothing symbolic is evaluated afterwards.  The
compiled functions take one array whose last axis holds the argument values and broadcast over
all leading axes, so a single state of shape ``(n,)`` and a batch of shape ``(N, n)`` go through
the same code.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import sympy as sp

from .errors import ArgumentError, ArgumentTypeError
from .validation import check_array, check_matrix

__all__ = ["BoundedCache", "CompiledMatrix", "compile_matrix"]


class CompiledMatrix:
    """A sympy matrix compiled to a broadcasting numpy function.

    Parameters
    ----------
    matrix : sympy.Matrix
        The expression to compile (any shape ``(r, c)``).
    symbols : sequence of sympy.Symbol
        The arguments, in the order their values appear on the last axis of the input; every
        symbol of ``matrix`` must be among them.

    Calling it with values that are not real numbers, or whose last axis has the wrong length,
    raises :class:`~nonholonomic.core.errors.ArgumentError`.  Non-finite values are evaluated (they
    propagate as in numpy): this is the low-level engine, and the library's public functions
    check their arguments before they get here.

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> a, b = sp.symbols("a b")
    >>> f = compile_matrix(sp.Matrix([[a * b, 1], [sp.cos(a), b]]), (a, b))
    >>> f(np.array([0.0, 2.0]))
    array([[0., 1.],
           [1., 2.]])
    >>> f(np.array([[0.0, 2.0], [1.0, 3.0]])).shape
    (2, 2, 2)
    """

    def __init__(self, matrix: sp.Matrix, symbols: Sequence[sp.Symbol]) -> None:
        where = "compile_matrix"
        self.matrix = check_matrix(matrix, "matrix", where=where)
        if isinstance(symbols, (str, bytes, sp.Basic)) or not isinstance(symbols, Sequence):
            raise ArgumentTypeError(where, "symbols", "a sequence of sympy Symbols", symbols)
        for i, s in enumerate(symbols):
            if not isinstance(s, sp.Symbol):
                raise ArgumentTypeError(where, f"symbols[{i}]", "a sympy Symbol", s)
        self.symbols = tuple(symbols)
        self._labels = tuple(s.name for s in self.symbols)
        names = set(self._labels)
        stray = sorted(s.name for s in self.matrix.free_symbols if getattr(s, "name", None) not in names)
        if stray:
            raise ArgumentError(
                where,
                "symbols",
                "every symbol the matrix depends on",
                received_text=f"symbols without {', '.join(stray)}",
            )
        self.shape = self.matrix.shape
        entries = list(self.matrix)
        self._constant = [not e.free_symbols for e in entries]
        self._function = sp.lambdify(self.symbols, entries, modules="numpy", cse=True)

    def __call__(self, values: np.ndarray) -> np.ndarray:
        """The matrix at ``values`` (last axis: one value per symbol), shape ``(..., r, c)``.

        Parameters
        ----------
        values : array_like
            Shape ``(len(symbols),)`` or a batch ``(..., len(symbols))``.

        Returns
        -------
        numpy.ndarray

        Examples
        --------
        >>> import sympy as sp
        >>> a, b = sp.symbols("a b")
        >>> compile_matrix(sp.Matrix([a + b]), (a, b))([[1.0, 2.0], [3.0, 4.0]])[:, 0, 0]
        array([3., 7.])
        """
        values = check_array(
            values,
            "values",
            where="CompiledMatrix",
            shape=(..., len(self.symbols)),
            labels=self._labels,
            finite=False,  # nan and inf propagate: callers decide what a non-finite argument means
            allow_empty=True,
        )
        if values.ndim == 1:  # one point: every entry is a scalar (the hot path of integrators)
            with np.errstate(all="ignore"):
                return np.array(self._function(*values), dtype=float).reshape(self.shape)
        columns = [values[..., i] for i in range(len(self.symbols))]
        with np.errstate(all="ignore"):
            entries = self._function(*columns)
        batch = values.shape[:-1]
        out = np.empty((*batch, len(entries)))
        for j, entry in enumerate(entries):
            out[..., j] = entry
        return out.reshape(*batch, *self.shape)

    def __repr__(self) -> str:
        return f"CompiledMatrix(shape={self.shape}, symbols={self.symbols})"


def compile_matrix(matrix: sp.Matrix, symbols: Sequence[sp.Symbol]) -> CompiledMatrix:
    """Compile ``matrix`` over ``symbols``; see :class:`CompiledMatrix`.

    Parameters
    ----------
    matrix : sympy.Matrix
        The expression to compile.
    symbols : sequence of sympy.Symbol
        Its arguments, in the order of the last axis of the values.

    Returns
    -------
    CompiledMatrix

    Examples
    --------
    >>> import sympy as sp
    >>> a = sp.Symbol("a")
    >>> compile_matrix(sp.Matrix([a**2]), (a,))([3.0])
    array([[9.]])
    """
    return CompiledMatrix(matrix, symbols)


class BoundedCache:
    """A least-recently-used cache of at most ``size`` entries, owned by the object that holds it.

    Parameters
    ----------
    size : int, optional
        The number of entries kept (default 128); the least recently used goes first.

    Examples
    --------
    >>> cache = BoundedCache(2)
    >>> cache.get("a", lambda: 1), cache.get("b", lambda: 2), cache.get("a", lambda: 99)
    (1, 2, 1)
    >>> cache.get("c", lambda: 3); len(cache), "b" in cache
    3
    (2, False)
    """

    def __init__(self, size: int = 128) -> None:
        from collections import OrderedDict

        self.size = int(size)
        self._entries: OrderedDict = OrderedDict()

    def get(self, key, factory):
        """The entry for ``key``, made by ``factory()`` the first time.

        Parameters
        ----------
        key : hashable
            The entry's key.
        factory : callable
            Called without arguments to make a missing entry.

        Returns
        -------
        object
            The cached or newly made entry.

        Examples
        --------
        >>> BoundedCache().get(1, lambda: "one")
        'one'
        """
        if key in self._entries:
            self._entries.move_to_end(key)
            return self._entries[key]
        value = factory()
        self._entries[key] = value
        if len(self._entries) > self.size:
            self._entries.popitem(last=False)
        return value

    def __contains__(self, key) -> bool:
        return key in self._entries

    def __len__(self) -> int:
        return len(self._entries)
