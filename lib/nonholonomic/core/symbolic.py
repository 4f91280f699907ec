"""Symbolic simplification helpers, fast enough for the AUV's trigonometric expressions.

:func:`trig_reduce` treats an expression as a polynomial in ``sin(a)`` and ``cos(a)`` of each
angle and reduces it modulo ``sin(a)^2 + cos(a)^2 - 1``; that decides most identities of
rotation matrices in a fraction of the time :func:`sympy.simplify` needs.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from .validation import check_expression, check_matrix

__all__ = ["denominator_factors", "is_zero", "to_sin_cos", "trig_reduce"]


def to_sin_cos(expr: sp.Expr) -> sp.Expr:
    """Rewrite tan, cot, sec and csc through sin and cos so that denominators show.

    Parameters
    ----------
    expr : sympy expression or number
        The expression to rewrite; nothing else in it changes.

    Returns
    -------
    sympy.Expr
        The same function, written with ``sin`` and ``cos`` only.

    Examples
    --------
    >>> import sympy as sp
    >>> th = sp.Symbol("theta")
    >>> to_sin_cos(sp.tan(th) + sp.sec(th))
    sin(theta)/cos(theta) + 1/cos(theta)
    >>> sp.fraction(sp.together(to_sin_cos(sp.tan(th))))[1]
    cos(theta)
    """
    expr = check_expression(expr, "expr", where="to_sin_cos")
    expr = expr.replace(sp.tan, lambda a: sp.sin(a) / sp.cos(a))
    expr = expr.replace(sp.cot, lambda a: sp.cos(a) / sp.sin(a))
    expr = expr.replace(sp.sec, lambda a: 1 / sp.cos(a))
    return expr.replace(sp.csc, lambda a: 1 / sp.sin(a))


def trig_reduce(expr) -> sp.Expr:
    """Reduce a rational expression in sines and cosines using ``sin^2 + cos^2 = 1``.

    Sums of angles are expanded first; the result is factored.

    Parameters
    ----------
    expr : sympy expression or number
        A rational expression in sines, cosines (and tan, cot, sec, csc) of any angles.

    Returns
    -------
    sympy.Expr
        The reduced, factored expression (exactly 0 for an identity that the reduction proves).

    Examples
    --------
    >>> import sympy as sp
    >>> a, b = sp.symbols("a b")
    >>> trig_reduce(sp.sin(a) ** 2 * sp.cos(b) + sp.cos(a) ** 2 * sp.cos(b))
    cos(b)
    >>> trig_reduce(sp.sin(a + b) - sp.sin(a) * sp.cos(b))
    sin(b)*cos(a)
    >>> trig_reduce(sp.tan(a) * sp.cos(a))
    sin(a)
    """
    expr = sp.expand_trig(to_sin_cos(check_expression(expr, "expr", where="trig_reduce")))
    angles = sorted({f.args[0] for f in expr.atoms(sp.sin, sp.cos)}, key=sp.default_sort_key)
    if not angles:
        return sp.factor(expr)
    S = sp.symbols(f"_s0:{len(angles)}")
    C = sp.symbols(f"_c0:{len(angles)}")
    forward = {}
    for a, s, c in zip(angles, S, C):
        forward[sp.sin(a)] = s
        forward[sp.cos(a)] = c
    backward = {v: k for k, v in forward.items()}
    numerator, denominator = sp.fraction(sp.together(expr.xreplace(forward)))
    relations = [s**2 + c**2 - 1 for s, c in zip(S, C)]
    gens = [*S, *C]

    def reduce(p):
        p = sp.expand(p)
        if not (p.free_symbols & set(gens)):
            return p
        return sp.reduced(p, relations, *gens)[1]

    result = sp.factor(reduce(numerator) / reduce(denominator))
    return result.xreplace(backward)


def is_zero(expr) -> bool:
    """Decide whether a (trigonometric) expression is identically zero.

    A cheap numeric test at random points rules out non-zero expressions; then
    :func:`trig_reduce`, and as a last resort :func:`sympy.simplify`, must prove zero.
    ``True`` is a proof; ``False`` means "not proven" (non-zero at a sample point, or an identity
    neither simplifier could establish), so callers treat it as a failed check, never as a proof
    of non-zero.

    Parameters
    ----------
    expr : sympy expression or number
        The expression to test.

    Examples
    --------
    >>> import sympy as sp
    >>> t = sp.Symbol("t")
    >>> is_zero(sp.sin(t) ** 2 + sp.cos(t) ** 2 - 1)
    True
    >>> is_zero(sp.sin(t))
    False
    """
    expr = check_expression(expr, "expr", where="is_zero")
    if expr == 0:
        return True
    symbols = sorted(expr.free_symbols, key=str)
    if symbols:
        rng = np.random.default_rng(0)
        value = sp.lambdify(symbols, expr, modules="numpy")
        with np.errstate(all="ignore"):
            samples = [value(*rng.uniform(-1.3, 1.3, len(symbols))) for _ in range(3)]
        if any(np.isfinite(v) and abs(v) > 1e-9 for v in samples):
            return False
    try:
        if trig_reduce(expr) == 0:
            return True
    except (sp.PolynomialError, sp.GeneratorsNeeded, NotImplementedError):
        pass
    return sp.simplify(expr) == 0


def denominator_factors(matrix: sp.Matrix) -> list[sp.Expr]:
    """The distinct non-constant factors of the denominators of the entries of ``matrix``.

    Factors that cannot vanish (exponentials, or factors sympy knows to be positive or negative) are left
    out, and a factor equal to another up to sign is listed once: what remains are the expressions whose
    zeros are singularities of the matrix.

    Parameters
    ----------
    matrix : sympy.Matrix or sequence of expressions
        The matrix (tan, sec, ... count through their cosine or sine denominators).

    Returns
    -------
    list of sympy.Expr
        The factors, in the order first met.

    Examples
    --------
    >>> import sympy as sp
    >>> th, ph = sp.symbols("theta phi")
    >>> denominator_factors(sp.Matrix([sp.tan(th), 1 / sp.cos(ph) ** 2, 3]))
    [cos(theta), cos(phi)]
    >>> denominator_factors(sp.Matrix([sp.exp(-1 / th**2)]))  # = 1/exp(theta**-2): never singular
    []
    """
    factors: list[sp.Expr] = []
    for entry in check_matrix(matrix, "matrix", where="denominator_factors"):
        _, den = sp.fraction(sp.together(to_sin_cos(sp.sympify(entry))))
        _, pieces = sp.factor_list(den)
        for base, _power in pieces:
            never_zero = isinstance(base, sp.exp) or base.is_positive or base.is_negative
            if base.free_symbols and not never_zero:
                if not any(is_zero(base - f) or is_zero(base + f) for f in factors):
                    factors.append(base)
    return factors
