"""The search behind :func:`~nonholonomic.forms.chained_transform`: h1, h2 that pass Murray's conditions.

For each choice of h1 (the Murray-Sastry test on the fields as given and swapped, then each state), the
fields f1, f2 it defines, the distributions Delta0, Delta1, Delta2 and their ranks and involutivity, then
each h2 (given, a state, or integrated from the annihilator of Delta2) completed to the chained coordinates,
beta and the singular factors.  :func:`search` returns the first conversion whose domain holds the
reference, else the one with the fewest singular conditions; :class:`NoConversion` carries the first
failed condition and the log of attempts.  A package-internal module: the public face is
:mod:`nonholonomic.forms.chained_transform`.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from ..core.numeric import compile_matrix
from ..core.symbolic import denominator_factors, is_zero, to_sin_cos, trig_reduce
from ..core.system import DriftlessSystem

_RANK_TOLERANCE = 1e-9
_MAX_SIMPLIFIED = 400  # larger expressions are not simplified further
_MAX_OPERATIONS = 4000  # a chained coordinate larger than this abandons the choice of h1, h2


class Failure(Exception):
    """One condition failed for one choice: the condition (one of ``CONDITIONS``) and why."""

    def __init__(self, condition: str, text: str) -> None:
        super().__init__(text)
        self.condition = condition
        self.text = text


# --------------------------------------------------------------------------------------------- helpers
def simplify(expr) -> sp.Expr:
    """trig_reduce where it applies (fast), else a cancellation."""
    expr = sp.sympify(expr)
    if expr.is_number or not expr.free_symbols:
        return sp.nsimplify(expr) if expr.is_Float else expr
    try:
        reduced = trig_reduce(expr)
    except Exception:
        try:
            return sp.cancel(expr)
        except Exception:
            return expr
    # prefer tan/sec forms only if shorter; trig_reduce returns sin/cos rational functions
    return reduced


def simplify_matrix(M: sp.Matrix) -> sp.Matrix:
    """:func:`simplify` entry by entry."""
    return M.applyfunc(simplify)


def _bracket(f: sp.Matrix, g: sp.Matrix, q) -> sp.Matrix:
    """[f, g] (seed convention (2.10)), simplified."""
    return simplify_matrix(g.jacobian(q) * f - f.jacobian(q) * g)


def _raw_bracket(f: sp.Matrix, g: sp.Matrix, q) -> sp.Matrix:
    """[f, g] unsimplified (for numeric ranks)."""
    return g.jacobian(q) * f - f.jacobian(q) * g


def _lie(h, f, q) -> sp.Expr:
    """``L_f h``, simplified."""
    return simplify((sp.Matrix([h]).jacobian(q) * f)[0, 0])


def _lie_raw(h, f, q) -> sp.Expr:
    """``L_f h`` as the chain rule gives it (large expressions)."""
    return (sp.Matrix([h]).jacobian(q) * f)[0, 0]


def _rank(M: np.ndarray) -> int:
    """Numeric rank with every column scaled to unit length (fields of very different sizes)."""
    norms = np.linalg.norm(M, axis=0)
    M = M[:, norms > 1e-12] / norms[norms > 1e-12]
    s = np.linalg.svd(M, compute_uv=False)
    if s.size == 0 or not np.all(np.isfinite(s)):
        return -1
    return int(np.sum(s > _RANK_TOLERANCE * max(1.0, s[0])))


@dataclass
class Context:
    """What every step of the search shares: the system, its sample states and the reference."""

    system: DriftlessSystem
    states: tuple
    values: dict  # parameter symbol -> value
    samples: np.ndarray
    reference: np.ndarray

    def numeric(self, M: sp.Matrix):
        """M compiled in the states, with the parameter values substituted."""
        return compile_matrix(sp.Matrix(M).xreplace(self.values), self.states)

    def generic_rank(self, columns: Sequence[sp.Matrix], extra: Sequence[sp.Matrix] = ()) -> int:
        """The largest numeric rank of the columns at the sample states (-1: nowhere finite)."""
        if not columns and not extra:
            return 0
        M = sp.Matrix.hstack(*columns, *extra)
        with np.errstate(all="ignore"):
            values = self.numeric(M)(self.samples)
        ranks = [_rank(v) for v in values if np.all(np.isfinite(v)) and np.max(np.abs(v)) < 1e8]
        return max(ranks) if ranks else -1


@dataclass
class Candidate:
    """One conversion that passes the conditions: h1, h2, f1, f2, the map, beta and the singular factors."""

    h1: sp.Expr
    h2: sp.Expr
    f1: sp.Matrix
    f2: sp.Matrix
    choice: str
    conditions: dict
    map: sp.Matrix = None
    beta: sp.Matrix = None
    factors: list = field(default_factory=list)
    reference_inside: bool = True

    @property
    def score(self) -> tuple:
        """Reference inside first, then fewer singular factors, then a shorter map."""
        return (0 if self.reference_inside else 1, len(self.factors), sp.count_ops(self.map))


# ------------------------------------------------------------------------------- the candidate search
def _fields_for_h1(ctx: Context, h1: sp.Expr) -> tuple[sp.Matrix, sp.Matrix, str]:
    """The generator f1 (``L_f1 h1 = 1``) and the chain field f2 (``L_f2 h1 = 0``) in span{g1, g2}; how."""
    q = ctx.states
    g1, g2 = ctx.system.fields
    a1, a2 = _lie(h1, g1, q), _lie(h1, g2, q)
    zero1, zero2 = is_zero(a1), is_zero(a2)
    v1, v2 = ctx.system.inputs
    if zero1 and zero2:
        raise Failure("h1", f"h1 = {h1} is constant along both fields (L_g1 h1 = L_g2 h1 = 0)")
    if zero2:
        return simplify_matrix(g1 / a1), g2, f"{v1} drives the generator (f1 = g1 / ({a1})), f2 = g2"
    if zero1:
        return (
            simplify_matrix(g2 / a2),
            g1,
            f"inputs swapped: {v2} drives the generator (f1 = g2 / ({a2})), f2 = g1",
        )
    f2 = simplify_matrix(a2 * g1 - a1 * g2)
    return (
        simplify_matrix(g1 / a1),
        f2,
        f"feedback: f1 = g1 / ({a1}), f2 = ({a2}) g1 - ({a1}) g2",
    )


def _involutive(ctx: Context, columns: Sequence[sp.Matrix], rank: int) -> bool:
    """Whether the brackets of the columns stay in their span (generic rank unchanged)."""
    if len(columns) <= 1:
        return True
    brackets = [_raw_bracket(a, b, ctx.states) for a, b in itertools.combinations(columns, 2)]
    return ctx.generic_rank(columns, brackets) == rank


def _distributions(ctx: Context, f1: sp.Matrix, f2: sp.Matrix) -> tuple[list, dict]:
    """ad_f1^k f2 for k = 0..n-2 and the Murray conditions on Delta0, Delta1, Delta2 (raises Failure)."""
    n = len(ctx.states)
    ads = [f2]
    for k in range(n - 2):
        if k == n - 3:  # the last bracket only enters ranks and dh1 . Delta1: no need to simplify it
            ads.append(_raw_bracket(f1, ads[-1], ctx.states))
        else:
            ads.append(_bracket(f1, ads[-1], ctx.states))
    conditions = {}
    r0 = ctx.generic_rank([f1, *ads])
    conditions["Delta0 spans R^n"] = f"rank {r0} of {n}"
    if r0 != n:
        involutive = _involutive(ctx, list(ctx.system.fields), 2)
        why = (
            "span{g1, g2} is involutive (Frobenius: motions stay on 2-dimensional leaves)"
            if involutive
            else "the brackets ad_f1^k f2 do not fill the state space" + _growth_note(ctx)
        )
        raise Failure(
            "Delta0 spans R^n", f"Delta0 = span{{f1, f2, ad_f1 f2, ...}} has rank {r0} < {n}: {why}"
        )
    delta1 = ads
    r1 = ctx.generic_rank(delta1)
    conditions["Delta1 has rank n-1"] = f"rank {r1} of {n - 1}"
    if r1 != n - 1:
        raise Failure(
            "Delta1 has rank n-1", f"Delta1 = span{{f2, ..., ad_f1^{n - 2} f2}} has rank {r1}, not {n - 1}"
        )
    delta2 = ads[: n - 2]
    r2 = ctx.generic_rank(delta2)
    conditions["Delta2 has rank n-2"] = f"rank {r2} of {n - 2}"
    if r2 != n - 2:
        raise Failure(
            "Delta2 has rank n-2", f"Delta2 = span{{f2, ..., ad_f1^{n - 3} f2}} has rank {r2}, not {n - 2}"
        )
    return ads, conditions


def _growth_note(ctx: Context) -> str:
    """The growth vector, when it already rules out every chained form (which has (2, 3, ..., n))."""
    from ..analysis.controllability import accessibility

    try:
        growth = accessibility(ctx.system).growth_vector
    except Exception:
        return ""
    chained = tuple(range(2, len(ctx.states) + 1))
    if growth == chained:
        return ""
    return f"; the growth vector is {growth}, a chained form has {chained}, so no choice of inputs can work"


def _numerically_annihilates(ctx: Context, h: sp.Expr, columns: Sequence[sp.Matrix]) -> bool:
    """``dh . X = 0`` at the sample states (relative to the sizes of dh and X)."""
    dh = sp.Matrix([h]).jacobian(ctx.states)
    with np.errstate(all="ignore"):
        grad = ctx.numeric(dh)(ctx.samples)[:, 0, :]
        fields = ctx.numeric(sp.Matrix.hstack(*columns))(ctx.samples)
    products = np.einsum("ni,nik->nk", grad, fields)
    scale = np.einsum("ni,nik->nk", np.abs(grad), np.abs(fields))
    ok = np.isfinite(products) & np.isfinite(scale)
    return bool(np.all(np.abs(products[ok]) <= 1e-9 * (1 + scale[ok])))


def _annihilates(h: sp.Expr, columns: Sequence[sp.Matrix], q) -> bool:
    """``dh . X = 0`` symbolically for every column X."""
    return all(is_zero(_lie(h, X, q)) for X in columns)


def _cofactor_covector(columns: Sequence[sp.Matrix]) -> list[sp.Expr]:
    """The covector annihilating k = m - 1 independent columns in R^m (generalized cross product)."""
    M = sp.Matrix.hstack(*columns)
    m = M.shape[0]
    out = []
    for i in range(m):
        minor = M.extract([r for r in range(m) if r != i], list(range(M.shape[1])))
        out.append(simplify((-1) ** i * minor.det(method="berkowitz")) if M.shape[1] else sp.Integer(1))
    return out


def _potentials(covector: Sequence[sp.Expr], variables: Sequence[sp.Symbol], ctx: Context) -> list[sp.Expr]:
    """Functions F with dF = a * covector (in ``variables``), for a = 1 and a = 1 / (each entry)."""
    found = []
    scales = [sp.Integer(1)] + [1 / c for c in covector if not is_zero(c)]
    for a in scales:
        nu = [simplify(a * c) for c in covector]
        closed = all(
            is_zero(sp.diff(nu[i], variables[j]) - sp.diff(nu[j], variables[i]))
            for i, j in itertools.combinations(range(len(nu)), 2)
        )
        if not closed:
            continue
        F = _integrate_gradient(nu, variables, ctx)
        if F is not None and all(not is_zero(F - other) for other in found):
            found.append(F)
    return found


def _real_at_samples(expr: sp.Expr, ctx: Context) -> bool:
    """Finite at the reference and at a quarter of the sample states at least."""
    try:
        f = ctx.numeric(sp.Matrix([expr]))
        with np.errstate(all="ignore"):
            values = f(ctx.samples)[..., 0, 0]
    except Exception:
        return False
    try:
        at_reference = ctx.numeric(sp.Matrix([expr]))(ctx.reference)[0, 0]
    except Exception:
        return False
    return bool(np.isfinite(at_reference) and np.mean(np.isfinite(values)) >= 0.25)


def _real_logs(expr: sp.Expr, ctx: Context) -> sp.Expr:
    """Replace log(u) by log(-u) where u < 0 at the reference: the same derivative, and real there."""
    replacements = {}
    for term in expr.atoms(sp.log):
        try:
            value = ctx.numeric(sp.Matrix([term.args[0]]))(ctx.reference)[0, 0]
        except Exception:
            continue
        if np.isfinite(value) and value < 0:
            replacements[term] = sp.log(-term.args[0])
    if not replacements:
        return expr
    out = sp.expand_log(expr.xreplace(replacements), force=True)
    return sp.logcombine(out, force=True)


def _integrate_gradient(
    nu: Sequence[sp.Expr], variables: Sequence[sp.Symbol], ctx: Context
) -> sp.Expr | None:
    """F with ``dF = nu``, integrating one variable at a time (None when sympy cannot, or F is not real)."""
    F = sp.Integer(0)
    for k, (component, var) in enumerate(zip(nu, variables)):
        remainder = simplify(component - sp.diff(F, var))
        if is_zero(remainder):
            continue
        if any(not is_zero(sp.diff(remainder, v)) for v in variables[:k]):
            return None
        term = None
        for manual in (False, True):
            try:
                candidate = sp.integrate(remainder, var, manual=manual)
            except Exception:
                continue
            candidate = _real_logs(candidate, ctx)
            if candidate.has(sp.Integral) or not _real_at_samples(candidate, ctx):
                continue
            term = candidate
            break
        if term is None:
            return None
        F = F + term
    return sp.simplify(F) if sp.count_ops(F) < 40 else F


def _h1_from_delta1(ctx: Context, order: tuple[int, int]) -> list[tuple[sp.Expr, str]]:
    """Murray-Sastry: f1 = g_order[0], Delta1 from it; h1 with dh1 . Delta1 = 0."""
    q, n = ctx.states, len(ctx.states)
    g1, g2 = (ctx.system.fields[i] for i in order)
    ads = [g2]
    for _ in range(n - 2):
        ads.append(_raw_bracket(g1, ads[-1], q))
    if ctx.generic_rank(ads) != n - 1 or not _involutive(ctx, ads, n - 1):
        return []
    found = [(s, "state") for s in q if _annihilates(s, ads, q) and not is_zero(_lie(s, g1, q))]
    if not found:
        covector = _cofactor_covector(ads)
        found = [(F, "integrated") for F in _potentials(covector, q, ctx) if not is_zero(_lie(F, g1, q))]
    return found


def _h2_candidates(ctx: Context, h1: sp.Expr, delta2: Sequence[sp.Matrix]) -> list[sp.Expr]:
    """States, then integrated potentials, whose differential annihilates Delta2 (independent of h1)."""
    q = ctx.states
    dh1 = sp.Matrix([h1]).jacobian(q)
    found = []
    for s in q:
        if _annihilates(s, delta2, q) and ctx.generic_rank([dh1.T, sp.Matrix([s]).jacobian(q).T]) == 2:
            found.append(s)
    if h1 in q:  # integrate the annihilator of Delta2 in the other coordinates (h1 a parameter)
        k = q.index(h1)
        rest = [s for s in q if s != h1]
        columns = [X.extract([i for i in range(len(q)) if i != k], [0]) for X in delta2]
        if columns:
            covector = _cofactor_covector(columns)
            for F in _potentials(covector, rest, ctx):
                if F not in found and _annihilates(F, delta2, q):
                    found.append(F)
    return found


def _complete(
    ctx: Context, h1: sp.Expr, h2: sp.Expr, f1: sp.Matrix, f2: sp.Matrix, choice: str, conditions
) -> Candidate:
    """The chained coordinates ``x_k = L_f1 x_(k+1)`` from h2, beta and the singular factors (or Failure)."""
    q, n = ctx.states, len(ctx.states)
    chain = [h2]
    for _ in range(n - 2):
        chain.append(_lie(chain[-1], f1, q))
        if sp.count_ops(chain[-1]) > _MAX_OPERATIONS:
            raise Failure(
                "h2",
                f"the chained coordinates from h2 = {h2} grow too large to handle "
                f"(> {_MAX_OPERATIONS} operations)",
            )
    x = sp.Matrix([h1, *reversed(chain)])
    g1, g2 = ctx.system.fields
    # large expressions stay as the chain rule gives them: expanded trigonometric polynomials lose accuracy
    lie = _lie if sp.count_ops(x[1]) < _MAX_SIMPLIFIED else _lie_raw
    beta = sp.Matrix([[_lie(x[0], g1, q), _lie(x[0], g2, q)], [lie(x[1], g1, q), lie(x[1], g2, q)]])
    det = simplify(beta.det())
    if is_zero(det):
        raise Failure("h2", f"with h2 = {h2} the top x2 is not driven by the inputs (det beta = 0)")
    candidate = Candidate(
        h1=h1, h2=h2, f1=f1, f2=f2, choice=choice, conditions=dict(conditions), map=x, beta=beta
    )
    candidate.factors = _singular_factors(ctx, x, beta, det)
    values = factor_values(ctx, candidate.factors, ctx.reference[None, :])[0]
    candidate.reference_inside = bool(np.all(np.isfinite(values)) and np.all(np.abs(values) > 1e-6))
    return candidate


def _canonical(factor: sp.Expr) -> sp.Expr:
    """The factor without its numeric coefficient."""
    factor = sp.factor_terms(sp.sympify(factor))
    _, factor = factor.as_coeff_Mul()
    return factor


def _recognize(factor: sp.Expr) -> list[sp.Expr]:
    """Short factors with the same zero set as ``factor``.

    trig_reduce expands products such as ``cos(theta)^2 cos(theta - theta1)^7`` into long polynomials in the
    sines and cosines of each angle.  A least-squares fit of ``log|factor|`` on ``log|c|`` at random points,
    for c = sin and cos of each angle and of sums and differences of two, finds the integer powers of such
    a product; the fit is confirmed at fresh points.  Returns ``[factor]`` when no product fits.
    """
    if sp.count_ops(factor) < 12:
        return [factor]
    angles = sorted({a.args[0] for a in factor.atoms(sp.sin, sp.cos)}, key=sp.default_sort_key)
    simple = [f(a) for a in angles for f in (sp.cos, sp.sin)]
    for a, b in itertools.combinations(angles, 2):
        simple += [f(a - b) for f in (sp.cos, sp.sin)] + [f(a + b) for f in (sp.cos, sp.sin)]
    symbols = sorted(factor.free_symbols, key=str)
    if not simple or set(symbols) - set().union(*(c.free_symbols for c in simple)):
        return [factor]
    rng = np.random.default_rng(5)
    value = sp.lambdify(symbols, factor, modules="numpy")
    pieces = sp.lambdify(symbols, simple, modules="numpy")

    def evaluate(points):
        with np.errstate(all="ignore"):
            F = np.array([value(*p) for p in points], dtype=float)
            C = np.array([pieces(*p) for p in points], dtype=float)
        return F, C

    F, C = evaluate(rng.uniform(-1.3, 1.3, (8 * len(simple) + 20, len(symbols))))
    keep = np.isfinite(F) & (np.abs(F) > 1e-3) & np.all(np.abs(C) > 1e-2, axis=1)  # no cancellation noise
    F, C = F[keep], C[keep]
    if len(F) < 2 * len(simple) + 2:
        return [factor]
    A = np.column_stack([np.ones(len(F)), np.log(np.abs(C))])
    solution = np.linalg.lstsq(A, np.log(np.abs(F)), rcond=None)[0]
    powers = np.round(solution[1:])
    if np.any(powers < 0) or not np.any(powers > 0) or np.max(np.abs(solution[1:] - powers)) > 1e-6:
        return [factor]
    F2, C2 = evaluate(rng.uniform(-1.3, 1.3, (40, len(symbols))))
    keep = np.isfinite(F2) & (np.abs(F2) > 1e-3) & np.all(np.abs(C2) > 1e-2, axis=1)
    F2, C2 = F2[keep], C2[keep]
    model = np.prod(C2**powers, axis=1)
    ratio = F2 / model
    if len(ratio) < 10 or not (
        np.all(np.isfinite(ratio)) and np.ptp(ratio) < 1e-7 * max(1.0, np.max(np.abs(ratio)))
    ):
        return [factor]
    return [c for c, k in zip(simple, powers) if k > 0]


def _singular_factors(ctx: Context, x: sp.Matrix, beta: sp.Matrix, det: sp.Expr) -> list[sp.Expr]:
    """The model's singular factors, then the new ones of the denominators of x, beta and of det beta."""
    states = set(ctx.states)
    factors: list[sp.Expr] = [s.expression for s in ctx.system.singularities]
    pieces = denominator_factors(x) + denominator_factors(beta)
    numerator, _ = sp.fraction(sp.together(to_sin_cos(det)))
    _, numerator_factors = sp.factor_list(numerator)
    pieces += [f for f, _ in numerator_factors]
    for piece in [short for long in pieces for short in _recognize(_canonical(long))]:
        if not (piece.free_symbols & states):
            continue
        if any(is_zero(piece - other) or is_zero(piece + other) for other in factors):
            continue
        factors.append(piece)
    return factors


def factor_values(ctx: Context, factors: Sequence[sp.Expr], q: np.ndarray) -> np.ndarray:
    """The factors at the states q, shape (N, k)."""
    if not factors:
        return np.ones((len(q), 0))
    with np.errstate(all="ignore"):
        return ctx.numeric(sp.Matrix(factors))(q)[..., 0]


# ------------------------------------------------------------------------------------------ the search
class NoConversion(Exception):
    """Every choice of h1, h2 failed: the first failure and the log of attempts."""

    def __init__(self, failure: Failure, attempts: Sequence[str]) -> None:
        super().__init__(failure.text)
        self.failure = failure
        self.attempts = list(attempts)


class _Search:
    """Murray's conditions for each choice of h1, then each h2; the conversions that pass, and a log."""

    def __init__(self, ctx: Context, h1: sp.Expr | None, h2: sp.Expr | None) -> None:
        self.ctx, self.h1, self.h2 = ctx, h1, h2
        self.attempts: list[str] = []
        self.first_failure: Failure | None = None
        self.passed: list[Candidate] = []

    def run(self) -> Candidate:
        """The first conversion valid at the reference, else the best that passed (or NoConversion)."""
        seen: list[sp.Expr] = []
        deferred: list[tuple[sp.Expr, str, tuple]] = []
        for h1, origin in self._h1_choices():
            if any(is_zero(h1 - other) for other in seen):
                continue
            seen.append(h1)
            try:
                fields = _fields_for_h1(self.ctx, h1)
            except Failure as failure:
                self._failed(h1, origin, failure)
                continue
            if not self._defined_at_reference(fields[0]):  # the generator is undefined there: try it last
                deferred.append((h1, origin, fields))
                continue
            found = self._evaluate(h1, origin, fields)
            if found is not None:
                return found
        for h1, origin, fields in deferred:
            self.attempts.append(
                f"h1 = {h1} ({origin}): its generator f1 is undefined at the reference; tried last"
            )
            self._evaluate(h1, origin, fields)
        if self.passed:
            return min(self.passed, key=lambda c: c.score)
        raise NoConversion(self.first_failure or Failure("h2", "no h2 found"), self.attempts)

    def _h1_choices(self) -> list[tuple[sp.Expr, str]]:
        """The given h1, else the Murray-Sastry candidates (inputs as given, then swapped) and each state."""
        if self.h1 is not None:
            return [(self.h1, "given")]
        choices: list[tuple[sp.Expr, str]] = []
        for order, label in (
            ((0, 1), "Murray-Sastry test, inputs as given"),
            ((1, 0), "Murray-Sastry test, inputs swapped"),
        ):
            try:
                choices += [(h, f"{label} ({how})") for h, how in _h1_from_delta1(self.ctx, order)]
            except Failure:
                pass
        return choices + [(s, "a state") for s in self.ctx.states]

    def _defined_at_reference(self, f1: sp.Matrix) -> bool:
        """Whether the generator f1 is finite at the reference configuration."""
        with np.errstate(all="ignore"):
            at_reference = self.ctx.numeric(f1)(self.ctx.reference)
        return bool(np.all(np.isfinite(at_reference)))

    def _failed(self, h1: sp.Expr, origin: str, failure: Failure) -> None:
        """Log a failed choice of h1 (the first failure is the one reported)."""
        self.attempts.append(f"h1 = {h1} ({origin}): {failure.condition} fails: {failure.text}")
        if self.first_failure is None:
            self.first_failure = failure

    def _evaluate(self, h1: sp.Expr, origin: str, fields: tuple) -> Candidate | None:
        """The conditions for this h1, then each h2: a conversion valid at the reference, or None."""
        f1, f2, choice = fields
        try:
            delta2, conditions = self._delta2(h1, f1, f2)
            h2_choices = self._h2_choices(h1, delta2)
        except Failure as failure:
            self._failed(h1, origin, failure)
            return None
        conditions["Delta2 is involutive"] = "yes: Delta2 = ker dh1 ∩ ker dh2"
        return self._complete_each(h1, origin, h2_choices, fields, conditions)

    def _delta2(self, h1: sp.Expr, f1: sp.Matrix, f2: sp.Matrix) -> tuple[list, dict]:
        """Delta2 and the conditions measured on Delta0, Delta1, Delta2 (raises Failure)."""
        ads, conditions = _distributions(self.ctx, f1, f2)
        # L_f1 h1 = 1 and L_f2 h1 = 0 make dh1 annihilate every ad_f1^k f2: with rank n - 1, Delta1 = ker dh1
        if not _numerically_annihilates(self.ctx, h1, ads):  # pragma: no cover - excluded by the above
            raise Failure("Delta1 is involutive", f"dh1 does not annihilate Delta1 for h1 = {h1}")
        conditions["Delta1 is involutive"] = "yes: Delta1 = ker dh1"
        return ads[: len(self.ctx.states) - 2], conditions

    def _h2_choices(self, h1: sp.Expr, delta2: Sequence[sp.Matrix]) -> list[sp.Expr]:
        """The given h2 (verified), else the h2 found for this h1 (raises Failure when there is none)."""
        q = self.ctx.states
        if self.h2 is not None:
            return [self._verified_h2(h1, delta2)]
        found = _h2_candidates(self.ctx, h1, delta2)
        if found:
            return found
        if not _involutive(self.ctx, delta2, len(q) - 2):
            raise Failure("Delta2 is involutive", "Delta2 = span{f2, ..., ad_f1^(n-3) f2} is not involutive")
        raise Failure(
            "h2",
            "the conditions hold, but no h2 with dh2 . Delta2 = 0 was found among the states or by "
            "integrating the annihilator of Delta2; pass h2=...",
        )

    def _verified_h2(self, h1: sp.Expr, delta2: Sequence[sp.Matrix]) -> sp.Expr:
        """The given h2 when dh2 annihilates Delta2 and h2 is independent of h1 (raises Failure)."""
        q, h2 = self.ctx.states, self.h2
        if not _annihilates(h2, delta2, q):
            involutive = _involutive(self.ctx, delta2, len(q) - 2)
            raise Failure(
                "h2" if involutive else "Delta2 is involutive",
                f"dh2 does not annihilate Delta2 = span{{f2, ..., ad_f1^(n-3) f2}} for h2 = {h2}"
                + ("" if involutive else " (and Delta2 is not involutive)"),
            )
        dh = sp.Matrix([[h1], [h2]]).jacobian(q)
        if self.ctx.generic_rank([dh.T]) != 2:
            raise Failure("h2", f"h2 = {h2} is not independent of h1 = {h1}")
        return h2

    def _complete_each(
        self, h1: sp.Expr, origin: str, h2_choices: Sequence[sp.Expr], fields: tuple, conditions: dict
    ) -> Candidate | None:
        """Complete each h2 to a conversion; the first valid at the reference (keeping all that pass)."""
        f1, f2, choice = fields
        for h2 in h2_choices:
            try:
                candidate = _complete(self.ctx, h1, h2, f1, f2, choice, conditions)
            except Failure as failure:
                self.attempts.append(f"h1 = {h1}, h2 = {h2}: {failure.text}")
                continue
            self.attempts.append(
                f"h1 = {h1} ({origin}), h2 = {h2}: passes; "
                f"{len(candidate.factors)} singular condition(s), reference "
                f"{'inside' if candidate.reference_inside else 'outside'} the domain"
            )
            self.passed.append(candidate)
            if candidate.reference_inside:
                return candidate
        return None


def search(ctx: Context, h1: sp.Expr | None = None, h2: sp.Expr | None = None) -> tuple[Candidate, list[str]]:
    """All choices of (h1, h2) that pass the conditions: the best one and the log of attempts.

    Raises :class:`NoConversion` when none passes.
    """
    run = _Search(ctx, h1, h2)
    return run.run(), run.attempts
