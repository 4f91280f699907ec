"""Scalar Python source from sympy matrices, for numba.

:func:`kernel_source` turns one sympy column (or matrix, read row by row) into the source of a function

    def name(t, y, p, out):   # floats and 1-d float64 arrays
        ...                   # common subexpressions, one scalar statement each
        out[0] = ...

in which every argument symbol is read from ``t``, ``y[i]`` or ``p[j]`` and every operation is a scalar
``math`` call: no numpy call on a small array is left in the code that an integrator runs millions of
times.  :func:`module_source` puts several kernels into one module that compiles them with
``numba.njit(cache=True)`` and one fixed signature, so that a compiled module is cached on disk and
reused by a fresh process.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping, Sequence

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

__all__ = ["KERNEL_SIGNATURE", "kernel_source", "module_source", "source_hash"]

#: Every generated kernel has this numba signature: ``(t, y, p, out) -> None``.
KERNEL_SIGNATURE = "void(float64, float64[::1], float64[::1], float64[::1])"


class _Printer(PythonCodePrinter):
    """Python's ``math`` module, with integer powers written as products numba unrolls well."""

    def __init__(self) -> None:
        super().__init__({"fully_qualified_modules": True, "standard": "python3"})

    def _print_Pow(self, expr, rational=False):
        base, exp = expr.as_base_exp()
        if exp.is_Integer and 2 <= int(exp) <= 4:
            b = self.parenthesize(base, 100)  # atoms print bare, everything else in brackets
            return "(" + "*".join([b] * int(exp)) + ")"
        if exp.is_Integer and -4 <= int(exp) <= -1:
            b = self.parenthesize(base, 100)
            return "(1.0/(" + "*".join([b] * -int(exp)) + "))"
        if exp == sp.Rational(1, 2):
            return f"math.sqrt({self._print(base)})"
        return super()._print_Pow(expr, rational=rational)

    def _print_Rational(self, expr):
        return f"({float(expr.p)!r}/{float(expr.q)!r})"

    def _print_Integer(self, expr):
        return f"{float(expr)!r}"


def kernel_source(
    name: str,
    expressions: sp.Matrix,
    *,
    time: sp.Symbol | None,
    states: Sequence[sp.Symbol],
    parameters: Sequence[sp.Symbol],
) -> str:
    """The source of ``def name(t, y, p, out)`` writing the entries of ``expressions`` to ``out``.

    Parameters
    ----------
    name : str
        The function's name.
    expressions : sympy.Matrix
        The outputs, read in row-major order (``out[k]`` is the k-th entry).
    time : sympy.Symbol or None
        The symbol read from ``t``.
    states, parameters : sequences of sympy.Symbol
        The symbols read from ``y[i]`` and ``p[j]``.

    Raises
    ------
    ValueError
        If an expression has a free symbol that is none of the arguments.

    Examples
    --------
    >>> import sympy as sp
    >>> t, a, k = sp.symbols("t a k", real=True)
    >>> print(kernel_source("f", sp.Matrix([-k * a + sp.sin(t)]), time=t, states=[a], parameters=[k]))
    def f(t, y, p, out):
        y0 = y[0]
        p0 = p[0]
        out[0] = -p0*y0 + math.sin(t)
    """
    entries = list(sp.Matrix(expressions))
    names: dict[sp.Symbol, sp.Symbol] = {}
    lines = [f"def {name}(t, y, p, out):"]
    if time is not None:
        names[time] = sp.Symbol("t", real=True)
    for i, s in enumerate(states):
        names[s] = sp.Symbol(f"y{i}", real=True)
    for j, s in enumerate(parameters):
        names[s] = sp.Symbol(f"p{j}", real=True)
    entries = [sp.sympify(e).xreplace(names) for e in entries]
    allowed = set(names.values())
    used = set().union(*(e.free_symbols for e in entries)) if entries else set()
    stray = used - allowed
    if stray:
        raise ValueError(f"kernel {name}: free symbols {sorted(map(str, stray))} are not arguments")
    for i in range(len(states)):
        if sp.Symbol(f"y{i}", real=True) in used:
            lines.append(f"    y{i} = y[{i}]")
    for j in range(len(parameters)):
        if sp.Symbol(f"p{j}", real=True) in used:
            lines.append(f"    p{j} = p[{j}]")
    printer = _Printer()
    replacements, reduced = sp.cse(entries, symbols=sp.numbered_symbols("c"), optimizations="basic")
    for symbol, value in replacements:
        lines.append(f"    {symbol} = {printer.doprint(value)}")
    for k, value in enumerate(reduced):
        lines.append(f"    out[{k}] = {printer.doprint(value)}")
    if len(lines) == 1:
        lines.append("    pass")
    return "\n".join(lines)


def module_source(kernels: Mapping[str, str], *, header: str) -> str:
    """A module compiling every kernel with ``numba.njit(KERNEL_SIGNATURE, cache=True)``.

    Examples
    --------
    >>> src = module_source({"f": "def f(t, y, p, out):\\n    out[0] = t"}, header="demo")
    >>> "@numba.njit" in src and "demo" in src.splitlines()[0]
    True
    """
    parts = [
        f'"""{header}"""',
        "import math",
        "",
        "import numba",
        "",
        "",
    ]
    for source in kernels.values():
        parts.append(f'@numba.njit("{KERNEL_SIGNATURE}", cache=True, fastmath=False, error_model="numpy")')
        parts.append(source)
        parts.append("")
        parts.append("")
    return "\n".join(parts).rstrip() + "\n"


def source_hash(source: str) -> str:
    """A short, stable hash of generated source (the disk cache's key).

    Examples
    --------
    >>> source_hash("x") == source_hash("x") != source_hash("y")
    True
    """
    return hashlib.sha256(source.encode()).hexdigest()[:20]
