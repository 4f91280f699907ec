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

__all__ = ["CompiledMatrix", "compile_matrix"]


class CompiledMatrix:
    """A sympy matrix compiled to a broadcasting numpy function.

    Parameters
    ----------
    matrix : sympy.Matrix
        The expression to compile (any shape ``(r, c)``).
    symbols : sequence of sympy.Symbol
        The arguments, in the order their values appear on the last axis of the input.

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
        self.matrix = sp.Matrix(matrix)
        self.symbols = tuple(symbols)
        self.shape = self.matrix.shape
        entries = list(self.matrix)
        self._constant = [not e.free_symbols for e in entries]
        self._function = sp.lambdify(self.symbols, entries, modules="numpy", cse=True)

    def __call__(self, values: np.ndarray) -> np.ndarray:
        values = np.asarray(values, dtype=float)
        if values.ndim == 0 or values.shape[-1] != len(self.symbols):
            raise ValueError(
                f"expected values with last axis of length {len(self.symbols)} "
                f"({', '.join(map(str, self.symbols))}), got shape {values.shape}"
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
    """Compile ``matrix`` over ``symbols``; see :class:`CompiledMatrix`."""
    return CompiledMatrix(matrix, symbols)
