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

__all__ = [
    "KERNEL_SIGNATURE",
    "LANE_KERNEL_SIGNATURE",
    "kernel_source",
    "lane_kernel_source",
    "module_source",
    "source_hash",
]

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


def _renamed(name: str, expressions, time, states, parameters) -> tuple[list, set, list, list]:
    """The entries of ``expressions`` in the kernels' names (``t``, ``y0``, ..., ``p0``, ...), the names
    they use, and the state and parameter names in order; a free symbol that is no argument is a ValueError.
    """
    names: dict[sp.Symbol, sp.Symbol] = {}
    if time is not None:
        names[time] = sp.Symbol("t", real=True)
    ys = [sp.Symbol(f"y{i}", real=True) for i in range(len(states))]
    ps = [sp.Symbol(f"p{j}", real=True) for j in range(len(parameters))]
    names.update(zip(states, ys))
    names.update(zip(parameters, ps))
    entries = [sp.sympify(e).xreplace(names) for e in sp.Matrix(expressions)]
    used = set().union(*(e.free_symbols for e in entries)) if entries else set()
    stray = used - set(names.values())
    if stray:
        raise ValueError(f"kernel {name}: free symbols {sorted(map(str, stray))} are not arguments")
    return entries, used, ys, ps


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
    entries, used, ys, ps = _renamed(name, expressions, time, states, parameters)
    lines = [f"def {name}(t, y, p, out):"]
    lines += [f"    y{i} = y[{i}]" for i, y in enumerate(ys) if y in used]
    lines += [f"    p{j} = p[{j}]" for j, p in enumerate(ps) if p in used]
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

    Lane kernels (from :func:`lane_kernel_source`) get :data:`LANE_KERNEL_SIGNATURE` instead.

    Parameters
    ----------
    kernels : mapping of str to str
        Each kernel's name and its Python source (a ``def`` with the ``(t, y, p, out)`` signature, or a
        lane kernel with ``(t, Y, P, OUT)``), in the order they are written.
    header : str
        The generated module's docstring (what it was generated for).

    Returns
    -------
    str
        The module's source: imports of ``math`` and ``numba``, then each kernel under its decorator.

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
        lanes = "(t, Y, P, OUT)" in source.splitlines()[0]
        signature = LANE_KERNEL_SIGNATURE if lanes else KERNEL_SIGNATURE
        parts.append(f'@numba.njit("{signature}", cache=True, fastmath=False, error_model="numpy")')
        parts.append(source)
        parts.append("")
        parts.append("")
    return "\n".join(parts).rstrip() + "\n"


def source_hash(source: str) -> str:
    """A short, stable hash of generated source (the disk cache's key).

    Parameters
    ----------
    source : str
        The generated source text.

    Returns
    -------
    str
        The first 20 hexadecimal digits of its SHA-256.

    Examples
    --------
    >>> source_hash("x") == source_hash("x") != source_hash("y")
    True
    """
    return hashlib.sha256(source.encode()).hexdigest()[:20]


#: Lane kernels (several rows of a batch at once) have this numba signature: ``(t, Y, P, OUT) -> None``
#: with ``Y`` and ``OUT`` of shape ``(n, lanes)`` and ``P`` of shape ``(n_p, lanes)`` or ``(n_p, 1)``.
LANE_KERNEL_SIGNATURE = "void(float64, float64[:, ::1], float64[:, ::1], float64[:, ::1])"


def lane_kernel_source(
    name: str,
    expressions: sp.Matrix,
    *,
    time: sp.Symbol | None,
    states: Sequence[sp.Symbol],
    parameters: Sequence[sp.Symbol],
) -> str:
    """The source of ``def name(t, Y, P, OUT)``: :func:`kernel_source` for several rows at one time.

    Column ``l`` of ``Y`` is the state of row ``l``; ``OUT[:, l]`` receives its outputs.  When every row
    shares its parameters (``P`` has one column), the common subexpressions that depend on neither the
    state nor the row (the reference's signals, say) are computed once for all rows; otherwise each row
    reads its own column of ``P``.

    Parameters
    ----------
    name : str
        The function's name.
    expressions : sympy.Matrix
        The outputs, read in row-major order (``OUT[k, l]`` is the k-th entry for row ``l``).
    time : sympy.Symbol or None
        The symbol read from ``t``.
    states, parameters : sequences of sympy.Symbol
        The symbols read from ``Y[i, l]`` and ``P[j, l]`` (or ``P[j, 0]``).

    Raises
    ------
    ValueError
        As for :func:`kernel_source`.

    Examples
    --------
    >>> import sympy as sp
    >>> t, a, k = sp.symbols("t a k", real=True)
    >>> src = lane_kernel_source("f", sp.Matrix([-k * a + sp.sin(k * t)]), time=t, states=[a], parameters=[k])
    >>> print(src)  # doctest: +NORMALIZE_WHITESPACE
    def f(t, Y, P, OUT):
        lanes = Y.shape[1]
        if P.shape[1] == 1:
            p0 = P[0, 0]
            s0 = math.sin(p0*t)
            for lane in range(lanes):
                y0 = Y[0, lane]
                OUT[0, lane] = -p0*y0 + s0
        else:
            for lane in range(lanes):
                y0 = Y[0, lane]
                p0 = P[0, lane]
                OUT[0, lane] = -p0*y0 + math.sin(p0*t)
    """
    entries, used, ys, ps = _renamed(name, expressions, time, states, parameters)
    printer = _Printer()
    replacements, reduced = sp.cse(entries, symbols=sp.numbered_symbols("c"), optimizations="basic")
    per_row = set(ys)  # symbols whose value differs between rows when the parameters are shared
    shared, own = [], []
    for symbol, value in replacements:
        if value.free_symbols & per_row:
            per_row.add(symbol)
            own.append((symbol, value))
        else:
            shared.append((symbol, value))
    # the largest row-independent pieces of the row-dependent expressions are computed once as well
    hoisted: dict[sp.Expr, sp.Symbol] = {}

    def hoist(expr: sp.Expr) -> sp.Expr:
        if expr.is_Atom or isinstance(expr, sp.Piecewise):  # a branch is evaluated only where it applies
            return expr
        if not (expr.free_symbols & per_row):
            if expr not in hoisted:
                hoisted[expr] = sp.Symbol(f"s{len(hoisted)}", real=True)
            return hoisted[expr]
        return expr.func(*(hoist(a) for a in expr.args))

    own_hoisted = [(symbol, hoist(value)) for symbol, value in own]
    reduced_hoisted = [hoist(v) for v in reduced]
    shared += [(symbol, value) for value, symbol in hoisted.items()]
    y_reads = [f"y{i} = Y[{i}, lane]" for i, y in enumerate(ys) if y in used]
    p_used = [j for j, p in enumerate(ps) if p in used]
    outputs = [f"OUT[{k}, lane] = {printer.doprint(v)}" for k, v in enumerate(reduced_hoisted)]
    lines = [f"def {name}(t, Y, P, OUT):", "    lanes = Y.shape[1]", "    if P.shape[1] == 1:"]
    lines += [f"        p{j} = P[{j}, 0]" for j in p_used]
    lines += [f"        {s} = {printer.doprint(v)}" for s, v in shared]
    lines.append("        for lane in range(lanes):")
    body = [*y_reads, *(f"{s} = {printer.doprint(v)}" for s, v in own_hoisted), *outputs] or ["pass"]
    lines += [f"            {b}" for b in body]
    lines += ["    else:", "        for lane in range(lanes):"]
    body = [
        *y_reads,
        *(f"p{j} = P[{j}, lane]" for j in p_used),
        *(f"{s} = {printer.doprint(v)}" for s, v in replacements),
        *(f"OUT[{k}, lane] = {printer.doprint(v)}" for k, v in enumerate(reduced)),
    ] or ["pass"]
    lines += [f"            {b}" for b in body]
    return "\n".join(lines)
