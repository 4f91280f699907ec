"""The closed-form inverse of chained coordinates, ``q = Phi^{-1}(x)``, when sympy can solve for it.

The equations ``x_i = Phi_i(q)`` are solved one at a time (linear in one unknown, or rational in the tangent
of an angle, both branches), or two and three at a time when they are linear in as many unknowns; of the
branches, the one that reproduces the sample states of the domain's cell is kept.  ``None`` means no
closed form was found (the transform then inverts by Newton's method).  A package-internal module of
:mod:`nonholonomic.forms.chained_transform`.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
import sympy as sp

from ..core.numeric import compile_matrix
from ..core.symbolic import is_zero, to_sin_cos
from ._chained_search import Context, simplify, simplify_matrix


def _solve_one(equation: sp.Expr, var: sp.Symbol) -> list[sp.Expr]:
    """Solutions of ``equation = 0`` for ``var``: linear in var, or rational in tan(var) (both branches)."""
    equation = to_sin_cos(equation)
    if not equation.has(sp.sin(var), sp.cos(var)) or not any(
        a.has(var) for a in equation.atoms(sp.sin, sp.cos)
    ):
        slope = sp.diff(equation, var)
        if var not in slope.free_symbols and not is_zero(slope):
            return [sp.cancel(var - equation / slope)]
        return []
    w = sp.Dummy("w", real=True)
    out = []
    for sign, shift in ((1, 0), (-1, sp.pi)):
        root = sp.sqrt(1 + w**2)
        substituted = equation.subs({sp.sin(var): sign * w / root, sp.cos(var): sign / root})
        if substituted.has(var):
            return []
        numerator, _ = sp.fraction(sp.together(substituted))
        numerator = sp.expand(numerator)
        if numerator.has(sp.sqrt(1 + w**2)):
            continue
        try:
            poly = sp.Poly(numerator, w)
        except sp.PolynomialError:
            continue
        if poly.degree() == 1:
            a, b = poly.all_coeffs()
            out.append(sp.atan(sp.cancel(-b / a)) + shift)
        elif poly.degree() == 2:
            a, b, c = poly.all_coeffs()
            for r in ((-b + sp.sqrt(b**2 - 4 * a * c)) / (2 * a), (-b - sp.sqrt(b**2 - 4 * a * c)) / (2 * a)):
                out.append(sp.atan(r) + shift)
    return out


def _solve_linear(equations: Sequence[sp.Expr], variables: Sequence[sp.Symbol]) -> dict | None:
    """The solution of equations linear in ``variables`` (with a coefficient matrix free of them), or None."""
    A = sp.Matrix(equations).jacobian(variables)
    if A.free_symbols & set(variables):
        return None
    rest = sp.Matrix(equations).xreplace(dict.fromkeys(variables, 0))
    det = simplify(A.det())
    if is_zero(det):
        return None
    solution = simplify_matrix(-(A.adjugate() / det) * rest)
    return dict(zip(variables, solution))


def _simplify_inverse(expr: sp.Expr) -> sp.Expr:
    """:func:`simplify` for moderate sizes (large solutions are kept as solved)."""
    return simplify(expr) if sp.count_ops(expr) < 60 else expr


class _Inverse:
    """Solve ``x = Phi(q)`` for q equation by equation, keeping the branch that reproduces q on ``cell``."""

    def __init__(self, ctx: Context, x: sp.Matrix, X: Sequence[sp.Symbol], cell: np.ndarray) -> None:
        self.ctx, self.x, self.X, self.cell = ctx, x, X, cell
        self.values = ctx.numeric(x)(cell)[..., 0]  # the chained coordinates of the cell's states
        self.solved: dict[sp.Symbol, sp.Expr] = {}
        self.remaining = list(range(len(ctx.states)))

    def solve(self) -> sp.Matrix | None:
        """Every state as an expression in the chained symbols, or None."""
        q = self.ctx.states
        for _ in range(2 * len(q) + 2):
            if not self.remaining:
                break
            equations = {i: self.x[i].xreplace(self.solved) - self.X[i] for i in self.remaining}
            unknowns = {i: equations[i].free_symbols & set(q) for i in self.remaining}
            if not (self._one_unknown(equations, unknowns) or self._jointly(equations, unknowns)):
                return None
        if set(self.solved) != set(q):
            return None
        return sp.Matrix([self.solved[s] for s in q])

    def _matches(self, var: sp.Symbol, expr: sp.Expr) -> bool:
        """Whether ``var = expr`` reproduces the cell's states."""
        try:
            f = compile_matrix(sp.Matrix([expr]).xreplace(self.ctx.values), tuple(self.X))
            with np.errstate(all="ignore"):
                got = f(self.values)[..., 0, 0]
        except Exception:
            return False
        want = self.cell[:, self.ctx.states.index(var)]
        return bool(np.all(np.isfinite(got)) and np.allclose(got, want, rtol=1e-8, atol=1e-8))

    def _one_unknown(self, equations: dict, unknowns: dict) -> bool:
        """Drop an equation with no unknown left, or solve one with one unknown (fewest unknowns first)."""
        for i in sorted(self.remaining, key=lambda i: len(unknowns[i])):
            if len(unknowns[i]) == 0:
                self.remaining.remove(i)
                return True
            if len(unknowns[i]) != 1:
                continue
            (var,) = unknowns[i]
            good = [s for s in _solve_one(equations[i], var) if self._matches(var, s)]
            if good:
                self.solved[var] = _simplify_inverse(good[0])
                self.remaining.remove(i)
                return True
        return False

    def _jointly(self, equations: dict, unknowns: dict) -> bool:
        """Solve two or three equations that are linear in as many unknowns, together."""
        q = self.ctx.states
        for size in (2, 3):
            for subset in itertools.combinations(self.remaining, size):
                variables = sorted(set().union(*(unknowns[i] for i in subset)), key=q.index)
                if len(variables) != size:
                    continue
                solution = _solve_linear([equations[i] for i in subset], variables)
                if solution is not None and all(self._matches(v, solution[v]) for v in variables):
                    self.solved.update(solution)
                    for i in subset:
                        self.remaining.remove(i)
                    return True
        return False


def symbolic_inverse(
    ctx: Context, x: sp.Matrix, X: Sequence[sp.Symbol], cell: np.ndarray
) -> sp.Matrix | None:
    """``q = Phi^{-1}(x)`` in the chained symbols X, the branch that holds on ``cell``; None: use Newton."""
    if len(cell) == 0 or any(sp.count_ops(e) > 400 for e in x):
        return None
    return _Inverse(ctx, x, X, cell).solve()
