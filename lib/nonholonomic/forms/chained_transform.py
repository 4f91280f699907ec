"""Any two-input driftless system to the chained form, with the conditions checked (Murray 1994).

A two-input system ``q' = g1(q) v1 + g2(q) v2`` on n states is converted to the single-chain chained form
(``chained_form((n - 1,))``)

    x1' = u1,   x2' = u2,   x3' = x2 u1,   ...,   xn' = x_{n-1} u1

by coordinates ``x = Phi(q)`` and inputs ``u = beta(q) v`` built from two functions h1, h2 (Murray and
Sastry 1993, *Nonholonomic motion planning: steering using sinusoids*, §IV; Murray 1994, *Nilpotent bases
for distributions and control systems*).  With a generator field f1 (``L_f1 h1 = 1``) and a second field f2
of the same distribution (``L_f2 h1 = 0``), the **conditions** are, on an open region:

* ``Delta0 = span{f1, f2, ad_f1 f2, ..., ad_f1^(n-2) f2}`` has rank n;
* ``Delta1 = span{f2, ad_f1 f2, ..., ad_f1^(n-2) f2}`` has constant rank n - 1 and is involutive (dh1
  annihilates it);
* ``Delta2 = span{f2, ad_f1 f2, ..., ad_f1^(n-3) f2}`` has constant rank n - 2 and is involutive, and h2 is
  a function, independent of h1, whose differential annihilates Delta2.

Then (brackets with the seed's convention (2.10), ``[f, g] = (dg/dq) f - (df/dq) g``)

    x1 = h1,   x_n = h2,   x_k = L_f1 x_(k+1)  (k = n-1, ..., 2),

    u = beta(q) v,   beta = [[L_g1 x1, L_g2 x1], [L_g1 x2, L_g2 x2]]   (the rates of x1 and x2),

and the push-forward identity ``(dPhi/dq) G(q) = G_chained(Phi(q)) beta(q)`` holds (it is proved
symbolically for every conversion, entry by entry).

**Choosing the inputs.**  The conditions depend on which combination of the inputs drives the generator.
:func:`chained_transform` tries, in order: the Murray-Sastry test on the fields as given (``f1 = g1``, h1
from ``dh1 . Delta1 = 0``), the same with the inputs swapped, and then each state as h1, with f2 the field
of ``span{g1, g2}`` that h1 does not feel (``f2 = (L_g2 h1) g1 - (L_g1 h1) g2``, a feedback transformation
when both derivatives are non-zero) and ``f1 = g_i / L_gi h1``.  h2 is searched among the states and by
integrating the covector that annihilates Delta2 (sympy's ``integrate``).  Of the conversions that pass,
the one whose domain contains the reference configuration (default: the origin) with the fewest
singular conditions is kept.  User-supplied h1, h2 are verified the same way.

**Domain.**  The transform is valid on the cell of ``{d_k(q) != 0}`` that contains the reference
configuration, where the d_k are the singular factors of the model, the denominators of Phi and beta and
the factors of ``det beta`` (where the chain loses its input, which is also where ``dPhi/dq`` is
singular).  Outside it (within ``tolerance``) every map raises
:class:`~nonholonomic.SingularConfigurationError` naming the condition.

A system that fails a condition for every choice gets :class:`NotConvertibleError`, whose ``condition``
names what failed (for an involutive system: ``"Delta0 spans R^n"``).

Examples
--------
>>> import numpy as np
>>> import nonholonomic as nh
>>> T = chained_transform(nh.models.unicycle())
>>> T.map.T
Matrix([[theta, x*cos(theta) + y*sin(theta), x*sin(theta) - y*cos(theta)]])
>>> q = np.array([1.0, 2.0, 0.3])
>>> np.allclose(T.from_chained(T.to_chained(q)), q)
True
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from ..core.errors import ArgumentError, NonholonomicError, SingularConfigurationError
from ..core.numeric import compile_matrix
from ..core.symbolic import denominator_factors, is_zero, to_sin_cos, trig_reduce
from ..core.system import DEFAULT_SINGULAR_TOLERANCE, DriftlessSystem
from ..core.validation import check_array, check_expression, check_instance, check_integer, check_tolerance
from .chained import ChainedSystem, as_rows, chained_form, finish, pair_rows, refuse

__all__ = ["CONDITIONS", "ChainedTransform", "NotConvertibleError", "chained_transform"]

#: The conditions :func:`chained_transform` checks, in order; :attr:`NotConvertibleError.condition` is one.
CONDITIONS = (
    "two inputs",
    "Delta0 spans R^n",
    "Delta1 has rank n-1",
    "Delta1 is involutive",
    "Delta2 has rank n-2",
    "Delta2 is involutive",
    "h1",
    "h2",
    "domain",
)

_RANK_TOLERANCE = 1e-9
_SAMPLES = 24
_MAX_SIMPLIFIED = 400  # larger expressions are not simplified further
_MAX_OPERATIONS = 4000  # a chained coordinate larger than this abandons the choice of h1, h2


class NotConvertibleError(NonholonomicError, ValueError):
    """A system that :func:`chained_transform` cannot convert, naming the condition that failed.

    Attributes
    ----------
    condition : str
        One of :data:`CONDITIONS`.
    system : str
        The system's name.
    attempts : tuple of str
        What was tried (one line per choice of h1) and why it failed.

    Parameters
    ----------
    message : str
        The sentence shown (it names the function, the system and the failed condition).
    condition, system, attempts
        Stored as the attributes above.

    Examples
    --------
    >>> import nonholonomic as nh
    >>> try:
    ...     chained_transform(nh.models.auv())
    ... except NotConvertibleError as error:
    ...     print(error.condition, isinstance(error, ValueError))
    two inputs True
    """

    def __init__(self, message: str, *, condition: str, system: str, attempts: Sequence[str] = ()) -> None:
        self.condition = condition
        self.system = system
        self.attempts = tuple(attempts)
        super().__init__(message)


class _Failure(Exception):
    def __init__(self, condition: str, text: str) -> None:
        super().__init__(text)
        self.condition = condition
        self.text = text


# --------------------------------------------------------------------------------------------- helpers
def _simplify(expr) -> sp.Expr:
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


def _simplify_matrix(M: sp.Matrix) -> sp.Matrix:
    return M.applyfunc(_simplify)


def _bracket(f: sp.Matrix, g: sp.Matrix, q) -> sp.Matrix:
    return _simplify_matrix(g.jacobian(q) * f - f.jacobian(q) * g)


def _raw_bracket(f: sp.Matrix, g: sp.Matrix, q) -> sp.Matrix:
    """[f, g] unsimplified (for numeric ranks)."""
    return g.jacobian(q) * f - f.jacobian(q) * g


def _lie(h, f, q) -> sp.Expr:
    return _simplify((sp.Matrix([h]).jacobian(q) * f)[0, 0])


def _lie_raw(h, f, q) -> sp.Expr:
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
class _Context:
    system: DriftlessSystem
    states: tuple
    values: dict  # parameter symbol -> value
    samples: np.ndarray
    reference: np.ndarray

    def numeric(self, M: sp.Matrix):
        return compile_matrix(sp.Matrix(M).xreplace(self.values), self.states)

    def generic_rank(self, columns: Sequence[sp.Matrix], extra: Sequence[sp.Matrix] = ()) -> int:
        if not columns and not extra:
            return 0
        M = sp.Matrix.hstack(*columns, *extra)
        with np.errstate(all="ignore"):
            values = self.numeric(M)(self.samples)
        ranks = [_rank(v) for v in values if np.all(np.isfinite(v)) and np.max(np.abs(v)) < 1e8]
        return max(ranks) if ranks else -1


@dataclass
class _Candidate:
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
        return (0 if self.reference_inside else 1, len(self.factors), sp.count_ops(self.map))


# ------------------------------------------------------------------------------- the candidate search
def _fields_for_h1(ctx: _Context, h1: sp.Expr) -> tuple[sp.Matrix, sp.Matrix, str]:
    q = ctx.states
    g1, g2 = ctx.system.fields
    a1, a2 = _lie(h1, g1, q), _lie(h1, g2, q)
    zero1, zero2 = is_zero(a1), is_zero(a2)
    v1, v2 = ctx.system.inputs
    if zero1 and zero2:
        raise _Failure("h1", f"h1 = {h1} is constant along both fields (L_g1 h1 = L_g2 h1 = 0)")
    if zero2:
        return _simplify_matrix(g1 / a1), g2, f"{v1} drives the generator (f1 = g1 / ({a1})), f2 = g2"
    if zero1:
        return (
            _simplify_matrix(g2 / a2),
            g1,
            f"inputs swapped: {v2} drives the generator (f1 = g2 / ({a2})), f2 = g1",
        )
    f2 = _simplify_matrix(a2 * g1 - a1 * g2)
    return (
        _simplify_matrix(g1 / a1),
        f2,
        f"feedback: f1 = g1 / ({a1}), f2 = ({a2}) g1 - ({a1}) g2",
    )


def _involutive(ctx: _Context, columns: Sequence[sp.Matrix], rank: int) -> bool:
    if len(columns) <= 1:
        return True
    brackets = [_raw_bracket(a, b, ctx.states) for a, b in itertools.combinations(columns, 2)]
    return ctx.generic_rank(columns, brackets) == rank


def _distributions(ctx: _Context, f1: sp.Matrix, f2: sp.Matrix) -> tuple[list, dict]:
    """ad_f1^k f2 for k = 0..n-2 and the Murray conditions on Delta0, Delta1, Delta2 (raises _Failure)."""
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
        raise _Failure(
            "Delta0 spans R^n", f"Delta0 = span{{f1, f2, ad_f1 f2, ...}} has rank {r0} < {n}: {why}"
        )
    delta1 = ads
    r1 = ctx.generic_rank(delta1)
    conditions["Delta1 has rank n-1"] = f"rank {r1} of {n - 1}"
    if r1 != n - 1:
        raise _Failure(
            "Delta1 has rank n-1", f"Delta1 = span{{f2, ..., ad_f1^{n - 2} f2}} has rank {r1}, not {n - 1}"
        )
    delta2 = ads[: n - 2]
    r2 = ctx.generic_rank(delta2)
    conditions["Delta2 has rank n-2"] = f"rank {r2} of {n - 2}"
    if r2 != n - 2:
        raise _Failure(
            "Delta2 has rank n-2", f"Delta2 = span{{f2, ..., ad_f1^{n - 3} f2}} has rank {r2}, not {n - 2}"
        )
    return ads, conditions


def _growth_note(ctx: _Context) -> str:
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


def _numerically_annihilates(ctx: _Context, h: sp.Expr, columns: Sequence[sp.Matrix]) -> bool:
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
    return all(is_zero(_lie(h, X, q)) for X in columns)


def _cofactor_covector(columns: Sequence[sp.Matrix]) -> list[sp.Expr]:
    """The covector annihilating k = m - 1 independent columns in R^m (generalized cross product)."""
    M = sp.Matrix.hstack(*columns)
    m = M.shape[0]
    out = []
    for i in range(m):
        minor = M.extract([r for r in range(m) if r != i], list(range(M.shape[1])))
        out.append(_simplify((-1) ** i * minor.det(method="berkowitz")) if M.shape[1] else sp.Integer(1))
    return out


def _potentials(covector: Sequence[sp.Expr], variables: Sequence[sp.Symbol], ctx: _Context) -> list[sp.Expr]:
    """Functions F with dF = a * covector (in ``variables``), for a = 1 and a = 1 / (each entry)."""
    found = []
    scales = [sp.Integer(1)] + [1 / c for c in covector if not is_zero(c)]
    for a in scales:
        nu = [_simplify(a * c) for c in covector]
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


def _real_at_samples(expr: sp.Expr, ctx: _Context) -> bool:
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


def _real_logs(expr: sp.Expr, ctx: _Context) -> sp.Expr:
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
    nu: Sequence[sp.Expr], variables: Sequence[sp.Symbol], ctx: _Context
) -> sp.Expr | None:
    F = sp.Integer(0)
    for k, (component, var) in enumerate(zip(nu, variables)):
        remainder = _simplify(component - sp.diff(F, var))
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


def _h1_from_delta1(ctx: _Context, order: tuple[int, int]) -> list[tuple[sp.Expr, str]]:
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


def _h2_candidates(ctx: _Context, h1: sp.Expr, delta2: Sequence[sp.Matrix]) -> list[sp.Expr]:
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
    ctx: _Context, h1: sp.Expr, h2: sp.Expr, f1: sp.Matrix, f2: sp.Matrix, choice: str, conditions
) -> _Candidate:
    q, n = ctx.states, len(ctx.states)
    chain = [h2]
    for _ in range(n - 2):
        chain.append(_lie(chain[-1], f1, q))
        if sp.count_ops(chain[-1]) > _MAX_OPERATIONS:
            raise _Failure(
                "h2",
                f"the chained coordinates from h2 = {h2} grow too large to handle "
                f"(> {_MAX_OPERATIONS} operations)",
            )
    x = sp.Matrix([h1, *reversed(chain)])
    g1, g2 = ctx.system.fields
    # large expressions stay as the chain rule gives them: expanded trigonometric polynomials lose accuracy
    lie = _lie if sp.count_ops(x[1]) < _MAX_SIMPLIFIED else _lie_raw
    beta = sp.Matrix([[_lie(x[0], g1, q), _lie(x[0], g2, q)], [lie(x[1], g1, q), lie(x[1], g2, q)]])
    det = _simplify(beta.det())
    if is_zero(det):
        raise _Failure("h2", f"with h2 = {h2} the top x2 is not driven by the inputs (det beta = 0)")
    candidate = _Candidate(
        h1=h1, h2=h2, f1=f1, f2=f2, choice=choice, conditions=dict(conditions), map=x, beta=beta
    )
    candidate.factors = _singular_factors(ctx, x, beta, det)
    values = _factor_values(ctx, candidate.factors, ctx.reference[None, :])[0]
    candidate.reference_inside = bool(np.all(np.isfinite(values)) and np.all(np.abs(values) > 1e-6))
    return candidate


def _canonical(factor: sp.Expr) -> sp.Expr:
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


def _singular_factors(ctx: _Context, x: sp.Matrix, beta: sp.Matrix, det: sp.Expr) -> list[sp.Expr]:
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


def _factor_values(ctx: _Context, factors: Sequence[sp.Expr], q: np.ndarray) -> np.ndarray:
    if not factors:
        return np.ones((len(q), 0))
    with np.errstate(all="ignore"):
        return ctx.numeric(sp.Matrix(factors))(q)[..., 0]


def _search(ctx: _Context, h1=None, h2=None) -> tuple[_Candidate, list[str]]:
    """All choices of (h1, h2) that pass the conditions; the best one and the log of attempts."""
    q = ctx.states
    attempts: list[str] = []
    first_failure: _Failure | None = None
    h1_choices: list[tuple[sp.Expr, str]] = []
    if h1 is not None:
        h1_choices.append((h1, "given"))
    else:
        for order, label in (
            ((0, 1), "Murray-Sastry test, inputs as given"),
            ((1, 0), "Murray-Sastry test, inputs swapped"),
        ):
            try:
                h1_choices += [(h, f"{label} ({how})") for h, how in _h1_from_delta1(ctx, order)]
            except _Failure:
                pass
        h1_choices += [(s, "a state") for s in q]
    seen = []
    passed: list[_Candidate] = []
    deferred: list[tuple[sp.Expr, str, tuple]] = []

    def evaluate(h1_choice, origin, fields) -> _Candidate | None:
        nonlocal first_failure
        try:
            f1, f2, choice = fields
            ads, conditions = _distributions(ctx, f1, f2)
            delta2 = ads[: len(q) - 2]
            # L_f1 h1 = 1 and L_f2 h1 = 0 make dh1 annihilate every ad_f1^k f2:
            # with rank n - 1, Delta1 = ker dh1
            if not _numerically_annihilates(ctx, h1_choice, ads):  # pragma: no cover - excluded by the above
                raise _Failure("Delta1 is involutive", f"dh1 does not annihilate Delta1 for h1 = {h1_choice}")
            conditions["Delta1 is involutive"] = "yes: Delta1 = ker dh1"
            if h2 is not None:
                if not _annihilates(h2, delta2, q):
                    involutive = _involutive(ctx, delta2, len(q) - 2)
                    raise _Failure(
                        "h2" if involutive else "Delta2 is involutive",
                        f"dh2 does not annihilate Delta2 = span{{f2, ..., ad_f1^(n-3) f2}} for h2 = {h2}"
                        + ("" if involutive else " (and Delta2 is not involutive)"),
                    )
                dh = sp.Matrix([[h1_choice], [h2]]).jacobian(q)
                if ctx.generic_rank([dh.T]) != 2:
                    raise _Failure("h2", f"h2 = {h2} is not independent of h1 = {h1_choice}")
                h2_choices = [h2]
            else:
                h2_choices = _h2_candidates(ctx, h1_choice, delta2)
                if not h2_choices:
                    if not _involutive(ctx, delta2, len(q) - 2):
                        conditions["Delta2 is involutive"] = "no"
                        raise _Failure(
                            "Delta2 is involutive", "Delta2 = span{f2, ..., ad_f1^(n-3) f2} is not involutive"
                        )
                    raise _Failure(
                        "h2",
                        "the conditions hold, but no h2 with dh2 . Delta2 = 0 was found among the states or "
                        "by "
                        "integrating the annihilator of Delta2; pass h2=...",
                    )
            conditions["Delta2 is involutive"] = "yes: Delta2 = ker dh1 ∩ ker dh2"
            for h2_choice in h2_choices:
                try:
                    candidate = _complete(ctx, h1_choice, h2_choice, f1, f2, choice, conditions)
                except _Failure as failure:
                    attempts.append(f"h1 = {h1_choice}, h2 = {h2_choice}: {failure.text}")
                    continue
                attempts.append(
                    f"h1 = {h1_choice} ({origin}), h2 = {h2_choice}: passes; "
                    f"{len(candidate.factors)} singular condition(s), reference "
                    f"{'inside' if candidate.reference_inside else 'outside'} the domain"
                )
                passed.append(candidate)
                if candidate.reference_inside:
                    return candidate
        except _Failure as failure:
            attempts.append(f"h1 = {h1_choice} ({origin}): {failure.condition} fails: {failure.text}")
            if first_failure is None:
                first_failure = failure
        return None

    for h1_choice, origin in h1_choices:
        if any(is_zero(h1_choice - other) for other in seen):
            continue
        seen.append(h1_choice)
        try:
            fields = _fields_for_h1(ctx, h1_choice)
        except _Failure as failure:
            attempts.append(f"h1 = {h1_choice} ({origin}): {failure.condition} fails: {failure.text}")
            first_failure = first_failure or failure
            continue
        with np.errstate(all="ignore"):
            at_reference = ctx.numeric(fields[0])(ctx.reference)
        if not np.all(np.isfinite(at_reference)):  # the generator is undefined at the reference: try it last
            deferred.append((h1_choice, origin, fields))
            continue
        found = evaluate(h1_choice, origin, fields)
        if found is not None:
            return found, attempts  # the first conversion valid at the reference
    for h1_choice, origin, fields in deferred:
        attempts.append(
            f"h1 = {h1_choice} ({origin}): its generator f1 is undefined at the reference; tried last"
        )
        evaluate(h1_choice, origin, fields)
    if passed:
        return min(passed, key=lambda c: c.score), attempts
    failure = first_failure or _Failure("h2", "no h2 found")
    raise NotConvertibleError(
        f"chained_transform: {ctx.system.name} cannot be converted to the chained form: the condition "
        f"'{failure.condition}' fails ({failure.text}). Tried:\n  " + "\n  ".join(attempts),
        condition=failure.condition,
        system=ctx.system.name,
        attempts=attempts,
    )


# -------------------------------------------------------------------------------------- the inverse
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
    A = sp.Matrix(equations).jacobian(variables)
    if A.free_symbols & set(variables):
        return None
    rest = sp.Matrix(equations).xreplace(dict.fromkeys(variables, 0))
    det = _simplify(A.det())
    if is_zero(det):
        return None
    solution = _simplify_matrix(-(A.adjugate() / det) * rest)
    return dict(zip(variables, solution))


def _symbolic_inverse(
    ctx: _Context, x: sp.Matrix, X: Sequence[sp.Symbol], cell: np.ndarray
) -> sp.Matrix | None:
    """Solve x = Phi(q) for q equation by equation, choosing the branch that reproduces q on ``cell``."""
    q = ctx.states
    n = len(q)
    if len(cell) == 0 or any(sp.count_ops(e) > 400 for e in x):
        return None  # Newton's method
    values = ctx.numeric(x)(cell)[..., 0]
    solved: dict[sp.Symbol, sp.Expr] = {}
    remaining = list(range(n))

    def matches(var, expr) -> bool:
        try:
            f = compile_matrix(sp.Matrix([expr]).xreplace(ctx.values), tuple(X))
            with np.errstate(all="ignore"):
                got = f(values)[..., 0, 0]
        except Exception:
            return False
        want = cell[:, q.index(var)]
        return bool(np.all(np.isfinite(got)) and np.allclose(got, want, rtol=1e-8, atol=1e-8))

    for _ in range(2 * n + 2):
        if not remaining:
            break
        progress = False
        equations = {i: x[i].xreplace(solved) - X[i] for i in remaining}
        unknown_sets = {i: equations[i].free_symbols & set(q) for i in remaining}
        for i in sorted(remaining, key=lambda i: len(unknown_sets[i])):
            if len(unknown_sets[i]) == 0:
                remaining.remove(i)
                progress = True
                break
            if len(unknown_sets[i]) != 1:
                continue
            (var,) = unknown_sets[i]
            good = [s for s in _solve_one(equations[i], var) if matches(var, s)]
            if good:
                solved[var] = _simplify_inverse(good[0])
                remaining.remove(i)
                progress = True
                break
        if progress:
            continue
        for size in (2, 3):
            for subset in itertools.combinations(remaining, size):
                variables = sorted(set().union(*(unknown_sets[i] for i in subset)), key=q.index)
                if len(variables) != size:
                    continue
                solution = _solve_linear([equations[i] for i in subset], variables)
                if solution is not None and all(matches(v, solution[v]) for v in variables):
                    solved.update(solution)
                    for i in subset:
                        remaining.remove(i)
                    progress = True
                    break
            if progress:
                break
        if not progress:
            return None
    if set(solved) != set(q):
        return None
    return sp.Matrix([solved[s] for s in q])


def _simplify_inverse(expr: sp.Expr) -> sp.Expr:
    return _simplify(expr) if sp.count_ops(expr) < 60 else expr


# --------------------------------------------------------------------------------------- the result
class ChainedTransform:
    """A two-input system's transformation to the chained form and back (built by :func:`chained_transform`).

    Numeric maps accept one state ``(n,)`` or a batch ``(N, n)``; inputs ``(2,)`` or ``(N, 2)``.  They use the
    system's parameter values (for example the wheelbase).

    Attributes
    ----------
    system : DriftlessSystem
        The system converted, ``q' = g1 v1 + g2 v2``.
    chained : ChainedSystem
        The target, ``chained_form((n - 1,))``: states x1..xn, inputs u1, u2.
    h : tuple of sympy.Expr
        ``(h1, h2)``: ``x1 = h1``, ``xn = h2``.
    f1, f2 : sympy.Matrix
        The generator (``L_f1 h1 = 1``) and the chain field (``L_f2 h1 = 0``) of ``span{g1, g2}``.
    choice : str
        How the inputs were combined (ordering as given, swapped or a feedback).
    conditions : dict of str to str
        Each of Murray's conditions with what was measured (generic ranks, involutivity).
    attempts : tuple of str
        The choices of h1, h2 tried, and their outcome.
    map : sympy.Matrix
        ``x = Phi(q)``, a column of n entries.
    jacobian : sympy.Matrix
        ``dPhi/dq``.
    beta, beta_inverse : sympy.Matrix
        ``u = beta(q) v`` and ``v = beta(q)^{-1} u`` (2 x 2).
    inverse_map : sympy.Matrix or None
        ``q = Phi^{-1}(x)`` in the chained symbols when sympy could solve for it (else the inverse is
        computed by Newton's method).
    singular_factors : tuple of sympy.Expr
        The factors d_k(q) that must not vanish; the domain is the cell of ``{d_k != 0}`` holding the
        reference.
    reference : ndarray
        The configuration whose cell is the domain.
    identity_proved : bool
        Whether ``(dPhi/dq) G = G_chained(Phi) beta`` was proved entry by entry (for large expressions it
        follows from the conditions checked symbolically and is confirmed numerically).
    numeric_gap : float
        The push-forward gap at 200 random states of the domain (see :meth:`push_forward_gap`).
    tolerance : float
        Distance to the domain's boundary below which the maps refuse a state.

    Parameters
    ----------
    ctx, candidate
        The search's internal state and the conversion it chose (built by :func:`chained_transform`;
        not for direct use).
    attempts, tolerance
        Stored as the attributes above.

    Examples
    --------
    >>> import numpy as np
    >>> import nonholonomic as nh
    >>> T = chained_transform(nh.models.unicycle())
    >>> T.h, T.identity_proved, T.singular_conditions
    ((theta, x*sin(theta) - y*cos(theta)), True, ())
    >>> T.beta
    Matrix([
    [0,                         1],
    [1, -x*sin(theta) + y*cos(theta)]])
    """

    def __init__(
        self, ctx: _Context, candidate: _Candidate, attempts: Sequence[str], tolerance: float
    ) -> None:
        system = ctx.system
        self.system = system
        self.states = ctx.states
        self.tolerance = tolerance
        self.reference = ctx.reference.copy()
        n = system.n
        self.chained: ChainedSystem = chained_form((n - 1,), name=f"{system.name} chained form")
        self.chained_states = self.chained.states
        self.h = (candidate.h1, candidate.h2)
        self.f1, self.f2 = candidate.f1, candidate.f2
        self.choice = candidate.choice
        self.conditions = dict(candidate.conditions)
        self.attempts = tuple(attempts)
        self.map = candidate.map
        self.beta = candidate.beta
        self.jacobian = self.map.jacobian(self.states)
        det = _simplify(self.beta.det())
        self.beta_determinant = det
        inverse = self.beta.adjugate() / det
        self.beta_inverse = _simplify_matrix(inverse) if sp.count_ops(inverse) < 400 else inverse
        self.singular_factors = tuple(candidate.factors)
        self._values = ctx.values
        self._ctx = ctx

        factor_values = _factor_values(ctx, self.singular_factors, self.reference[None, :])[0]
        self._signs = np.sign(factor_values)
        self._conditions = tuple(
            (
                f"{sp.sstr(f)} {'>' if s > 0 else '<'} 0",
                tuple(str(v) for v in self.states if v in f.free_symbols),
            )
            for f, s in zip(self.singular_factors, self._signs)
        )
        self._guards = ctx.numeric(sp.Matrix(self.singular_factors)) if self.singular_factors else None
        self._map = ctx.numeric(self.map)
        self._jacobian = ctx.numeric(self.jacobian)
        self._beta = ctx.numeric(self.beta)
        self._beta_inverse = ctx.numeric(self.beta_inverse)

        self.identity_proved = self._prove_identity()
        cell = self.sample_states(np.random.default_rng(7), 12, margin=0.05)
        self.inverse_map = _symbolic_inverse(ctx, self.map, self.chained_states, cell)
        self._inverse = None
        if self.inverse_map is not None:
            self._inverse = compile_matrix(self.inverse_map.xreplace(self._values), self.chained_states)

    # ---------------------------------------------------------------------------- verification
    def _prove_identity(self) -> bool:
        """``(dPhi/dq) G = G_chained(Phi) beta``, entry by entry, symbolically (for moderate sizes).

        Rows x1, x2 hold by the definition of beta.  Row k >= 3 reads ``L_gj x_k = x_(k-1) L_gj h1``: with
        ``g_j = (L_gj h1) f1 + c_j f2`` and ``x_(k-1) = L_f1 x_k`` it is ``c_j L_f2 x_k = 0``, which follows
        from
        ``dh2 . Delta2 = 0`` (checked symbolically by the search).  Large expressions are therefore checked
        numerically only (200 random states of the domain); the result says which.
        """
        lhs = self.jacobian * self.system.G
        rhs = self.chained.G.xreplace(dict(zip(self.chained_states, self.map))) * self.beta
        small = sum(sp.count_ops(e) for e in self.map) < 600
        proved = small and all(is_zero(_simplify(a - b)) for a, b in zip(lhs, rhs))
        gap = self.push_forward_gap(self.sample_states(np.random.default_rng(3), 200))
        if not gap < 1e-7:  # pragma: no cover - a derivation error would land here
            raise AssertionError(f"chained_transform: the push-forward identity fails (gap {gap:.3g})")
        self.numeric_gap = gap
        return proved

    def push_forward_gap(self, q) -> float:
        """``max |(dPhi/dq) G(q) beta(q)^{-1} - G_chained(Phi(q))|`` over the states q.

        Each entry's gap is divided by ``1 + `` the sum of the magnitudes of the terms that make it up (near
        the
        boundary of the domain the terms are large and cancel), so round-off counts as ~1e-16.

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            As for :meth:`to_chained` (each in the domain).

        Examples
        --------
        >>> import numpy as np
        >>> import nonholonomic as nh
        >>> T, q = chained_transform(nh.models.unicycle()), np.array([1.0, 2.0, 0.3])
        >>> T.push_forward_gap([q, [0.0, 0.0, 1.0]]) < 1e-12
        True
        """
        rows, _ = self._checked(q, "chained_transform.push_forward_gap")
        J = self._jacobian(rows)
        G = self.system.G_numeric(rows)
        B = self._beta_inverse(rows)
        pushed = np.einsum("nij,njk,nkl->nil", J, G, B)
        scale = np.einsum("nij,njk,nkl->nil", np.abs(J), np.abs(G), np.abs(B))  # size of the terms summed
        target = self.chained.G_numeric(self._map(rows)[..., 0])
        return float(np.max(np.abs(pushed - target) / (1.0 + scale)))

    # ---------------------------------------------------------------------------- domain
    @property
    def singular_conditions(self) -> tuple[str, ...]:
        """The domain as inequalities, for example ``("cos(theta) > 0", "cos(phi) > 0")``."""
        return tuple(text for text, _ in self._conditions)

    @property
    def domain_description(self) -> str:
        """One sentence saying where the transform is valid."""
        if not self._conditions:
            return f"{self.system.name}: the chained coordinates are defined for every state"
        return f"{self.system.name}: the chained coordinates are valid where " + ", ".join(
            self.singular_conditions
        )

    def domain_margins(self, q) -> np.ndarray:
        """The singular factors at q, signed to be positive inside the domain: shape (k,) or (N, k).

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            The state(s), as for :meth:`to_chained`.

        Examples
        --------
        >>> import nonholonomic as nh
        >>> T = chained_transform(nh.models.kinematic_car(wheelbase=1.0))  # states (x, y, theta, phi)
        >>> T.singular_conditions, T.domain_margins([0.0, 0.0, 0.3, 0.2]).round(4)
        (('cos(phi) > 0', 'cos(theta) > 0'), array([0.9801, 0.9553]))
        """
        rows, single = as_rows(q, self.system.n, name="chained_transform.domain_margins", what="q")
        if self._guards is None:
            return finish(np.ones((len(rows), 0)), single)
        return finish(self._guards(rows)[..., 0] * self._signs, single)

    def _checked(self, q, name: str, what: str = "q") -> tuple[np.ndarray, bool]:
        rows, single = as_rows(q, self.system.n, name=name, what=what)
        if self._guards is not None:
            values = self._guards(rows)[..., 0] * self._signs
            refuse(
                name,
                values,
                self._conditions,
                single,
                domain=self.domain_description,
                tolerance=self.tolerance,
            )
        return rows, single

    def check_domain(self, q) -> np.ndarray:
        """Return q as an array, or raise :class:`~nonholonomic.SingularConfigurationError` outside.

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            The state(s) to check (each a state of the system).

        Examples
        --------
        >>> import nonholonomic as nh
        >>> T = chained_transform(nh.models.kinematic_car(wheelbase=1.0))
        >>> T.check_domain([0.0, 0.0, 2.0, 0.0])  # theta = 2 rad: cos(theta) < 0
        Traceback (most recent call last):
        ...
        nonholonomic.core.errors.SingularConfigurationError: chained_transform.check_domain: ... cos(theta)...
        """
        rows, single = self._checked(q, "chained_transform.check_domain")
        return finish(rows, single)

    def in_domain(self, q) -> np.ndarray | bool:
        """Boolean mask (or bool) of the states inside the domain (by more than the tolerance).

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            The state(s), as for :meth:`to_chained`.

        Examples
        --------
        >>> import nonholonomic as nh
        >>> T = chained_transform(nh.models.kinematic_car(wheelbase=1.0))  # states (x, y, theta, phi)
        >>> T.in_domain([0.0, 0.0, 0.3, 0.2]), T.in_domain([[0, 0, 0.3, 0.2], [0, 0, 2.0, 0]]).tolist()
        (True, [True, False])
        """
        margins = np.asarray(self.domain_margins(q))
        inside = np.all(margins > self.tolerance, axis=-1)
        return bool(inside) if inside.ndim == 0 else inside

    def sample_states(self, rng: np.random.Generator, count: int, *, margin: float = 0.05) -> np.ndarray:
        """``count`` random states (from ``state_ranges``) inside the domain by at least ``margin``.

        Parameters
        ----------
        rng : numpy.random.Generator
            The random generator.
        count : int
            How many states (non-negative).
        margin : float, default 0.05
            How far inside the domain (and inside the system's ``state_ranges``) every state lies.

        Examples
        --------
        >>> import numpy as np
        >>> import nonholonomic as nh
        >>> T = chained_transform(nh.models.kinematic_car(wheelbase=1.0))
        >>> q = T.sample_states(np.random.default_rng(0), 5)
        >>> q.shape, bool(np.all(T.domain_margins(q) > 0.05))
        ((5, 4), True)
        """
        count = check_integer(count, "count", where="chained_transform.sample_states", minimum=0)
        kept: list[np.ndarray] = []
        for _ in range(200):
            if sum(len(k) for k in kept) >= count:
                break
            q = self.system.sample_states(rng, max(4 * count, 16), margin=margin)
            inside = np.all(np.asarray(self.domain_margins(q)).reshape(len(q), -1) > margin, axis=1)
            kept.append(q[inside])
        states = np.concatenate(kept) if kept else np.zeros((0, self.system.n))
        return states[:count]

    # ---------------------------------------------------------------------------- maps
    def to_chained(self, q) -> np.ndarray:
        """Chained coordinates ``x = Phi(q)`` of one state (n,) or a batch (N, n).

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            State(s) of the system.
            Each must lie in the domain.

        Examples
        --------
        >>> import numpy as np
        >>> import nonholonomic as nh
        >>> T, q = chained_transform(nh.models.unicycle()), np.array([1.0, 2.0, 0.3])
        >>> T.to_chained(q).round(4)  # (theta, x cos(theta) + y sin(theta), x sin(theta) - y cos(theta))
        array([ 0.3   ,  1.5464, -1.6152])
        """
        rows, single = self._checked(q, "chained_transform.to_chained")
        return finish(self._map(rows)[..., 0], single)

    def from_chained(self, x, *, guess=None) -> np.ndarray:
        """The state ``q = Phi^{-1}(x)`` in the domain: the closed form if sympy found one, else Newton.

        Parameters
        ----------
        x : array_like, shape (n,) or (N, n)
            Chained coordinates.
        guess : array_like, optional
            Starting states for Newton's method (default: the reference configuration); used only when
            there is no closed-form inverse.

        Raises
        ------
        SingularConfigurationError
            When the preimage is outside the domain (or Newton's method finds none).

        Examples
        --------
        >>> import numpy as np
        >>> import nonholonomic as nh
        >>> T = chained_transform(nh.models.unicycle())
        >>> T.from_chained([0.3, 1.5463769, -1.61515277]).round(6)
        array([1. , 2. , 0.3])
        """
        name = "chained_transform.from_chained"
        rows, single = as_rows(x, self.system.n, name=name, what="x")
        if self._inverse is not None:
            with np.errstate(all="ignore"):
                q = self._inverse(rows)[..., 0]
        else:
            q = self._newton(rows, guess, name)
        bad = ~np.all(np.isfinite(q), axis=1)
        if np.any(bad):
            row = int(np.argmax(bad))
            raise SingularConfigurationError(
                f"{name}: x{'' if single else f' in row {row}'} has no preimage in the domain "
                f"({self.domain_description})",
                states=tuple(self.system.state_names),
                reason="x outside the image of the domain",
                row=None if single else row,
            )
        rows_q, _ = self._checked(q, name)
        return finish(rows_q, single)

    def _newton(self, x: np.ndarray, guess, name: str) -> np.ndarray:
        if guess is None:
            q = np.broadcast_to(self.reference, x.shape).copy()
        else:
            q = np.array(
                np.broadcast_to(check_array(guess, "guess", where=name, shape=(..., self.system.n)), x.shape)
            )
        for _ in range(60):
            with np.errstate(all="ignore"):
                residual = self._map(q)[..., 0] - x
                step = np.linalg.solve(self._jacobian(q), residual[..., None])[..., 0]
            q = q - step
            if np.all(np.abs(step) < 1e-13 * (1 + np.abs(q))):
                break
        with np.errstate(all="ignore"):
            residual = np.max(np.abs(self._map(q)[..., 0] - x) / (1 + np.abs(x)), axis=1)
        q[~(residual < 1e-9)] = np.nan
        return q

    def jacobian_at(self, q) -> np.ndarray:
        """``dPhi/dq`` at one state (n, n) or a batch (N, n, n).

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            As for :meth:`to_chained` (each in the domain).

        Examples
        --------
        >>> import numpy as np
        >>> import nonholonomic as nh
        >>> T, q = chained_transform(nh.models.unicycle()), np.array([1.0, 2.0, 0.3])
        >>> T.jacobian_at(q)[0]  # x1 = theta
        array([0., 0., 1.])
        """
        rows, single = self._checked(q, "chained_transform.jacobian_at")
        out = self._jacobian(rows)
        return out[0] if single else out

    def inputs_to_chained(self, q, v) -> np.ndarray:
        """Chained inputs ``u = beta(q) v``.

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            State(s) of the system.
        v : array_like, shape (2,) or (N, 2)
            The system's inputs; a single state or input is paired with every row of the other
            argument's batch.

        Examples
        --------
        >>> import numpy as np
        >>> import nonholonomic as nh
        >>> T, q = chained_transform(nh.models.unicycle()), np.array([1.0, 2.0, 0.3])
        >>> u = T.inputs_to_chained(q, [1.0, 0.5])  # v = (forward speed, turn rate): u1 = theta' = 0.5
        >>> u.round(4)
        array([0.5   , 1.8076])
        """
        return self._apply(self._beta, q, v, "chained_transform.inputs_to_chained", "v")

    def inputs_from_chained(self, q, u) -> np.ndarray:
        """The system's inputs ``v = beta(q)^{-1} u``.

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            State(s) of the system.
        u : array_like, shape (2,) or (N, 2)
            Chained inputs; a single state or input is paired with every row of the other argument's
            batch.

        Examples
        --------
        >>> import numpy as np
        >>> import nonholonomic as nh
        >>> T, q = chained_transform(nh.models.unicycle()), np.array([1.0, 2.0, 0.3])
        >>> T.inputs_from_chained(q, T.inputs_to_chained(q, [1.0, 0.5]))
        array([1. , 0.5])
        """
        return self._apply(self._beta_inverse, q, u, "chained_transform.inputs_from_chained", "u")

    def _apply(self, matrix, q, w, name: str, what: str) -> np.ndarray:
        rows, single_q = self._checked(q, name)
        inputs, single_w = as_rows(w, 2, name=name, what=what)
        rows, inputs = pair_rows(rows, inputs, name=name, what=what)
        out = np.einsum("nij,nj->ni", matrix(rows), inputs)
        return finish(out, single_q and single_w)

    def input_expression(self, u: sp.Matrix) -> sp.Matrix:
        """``beta(q)^{-1} u`` as a sympy column (``u`` a column of two expressions, for example of time).

        Parameters
        ----------
        u : sympy.Matrix or sequence of two expressions
            The chained inputs ``(u1, u2)``, for example functions of time of an open-loop steering law.

        Examples
        --------
        >>> import sympy as sp
        >>> import nonholonomic as nh
        >>> T = chained_transform(nh.models.unicycle())
        >>> t = sp.Symbol("t")
        >>> T.input_expression([1, sp.cos(t)])
        Matrix([
        [x*sin(theta) - y*cos(theta) + cos(t)],
        [                                   1]])
        """
        u = sp.Matrix(u)
        if u.shape != (2, 1):
            raise ArgumentError(
                "chained_transform.input_expression",
                "u",
                "a column of 2 expressions",
                received_text=f"shape {u.shape}",
            )
        return self.beta_inverse * u

    def __repr__(self) -> str:
        return (
            f"ChainedTransform({self.system.name} -> chained({self.system.n - 1}), "
            f"h1 = {self.h[0]}, h2 = {self.h[1]}; {self.choice})"
        )


_CACHE: dict[tuple, ChainedTransform] = {}


def _system_key(system: DriftlessSystem) -> tuple:
    return (
        system.name,
        sp.srepr(system.G),
        tuple(sp.srepr(s) for s in system.states),
        tuple((sp.srepr(p), v) for p, v in system.parameters.items()),
    )


def chained_transform(
    system: DriftlessSystem,
    h1=None,
    h2=None,
    *,
    reference=None,
    tolerance: float = DEFAULT_SINGULAR_TOLERANCE,
) -> ChainedTransform:
    """Convert a two-input driftless system to the chained form, checking Murray's conditions.

    Parameters
    ----------
    system : DriftlessSystem
        ``q' = g1(q) v1 + g2(q) v2`` on n >= 2 states, states in any order.
    h1, h2 : sympy expressions, optional
        The functions that become ``x1`` and ``xn``.  When omitted they are searched (see the module
        docstring); when given they are verified (``dh1`` annihilates Delta1, ``dh2`` annihilates Delta2,
        independent).  ``h2`` may be given without ``h1``.
    reference : array_like, optional
        A configuration inside the wanted domain (default: the origin).  The domain is the cell of
        ``{d_k(q) != 0}`` that contains it.
    tolerance : float
        Distance to the domain's boundary below which the numeric maps refuse a state.

    Returns
    -------
    ChainedTransform
        Built once per (system, h1, h2, reference, tolerance) and cached.

    Raises
    ------
    NotConvertibleError
        If a condition fails for every choice tried; ``condition`` names it (see :data:`CONDITIONS`).

    Examples
    --------
    The kinematic car: h1 = x, h2 = y (its flat outputs), generator ``f1 = g1 / cos(theta)``.

    >>> import nonholonomic as nh
    >>> T = chained_transform(nh.models.kinematic_car(wheelbase=1.0))
    >>> T.h
    (x, y)
    >>> T.map.T
    Matrix([[x, sin(phi)/(l*cos(phi)*cos(theta)**3), sin(theta)/cos(theta), y]])
    >>> T.singular_conditions
    ('cos(phi) > 0', 'cos(theta) > 0')

    An involutive system cannot be converted:

    >>> import sympy as sp
    >>> a, b, c = sp.symbols("a b c", real=True)
    >>> flat = nh.DriftlessSystem((a, b, c), [[1, 0, 0], [0, 1, 0]], name="planar")
    >>> chained_transform(flat)
    Traceback (most recent call last):
    ...
    nonholonomic.forms.chained_transform.NotConvertibleError: ... 'Delta0 spans R^n' fails ...
    """
    where = "chained_transform"
    system = check_instance(
        system, "system", where=where, types=DriftlessSystem, expected="a DriftlessSystem"
    )
    tolerance = check_tolerance(tolerance, "tolerance", where=where)
    if system.m != 2:
        raise NotConvertibleError(
            f"{where}: {system.name} has {system.m} inputs; the conversion of this function is for two-input "
            "systems (the AUV's four-input form is nh.forms.auv_chained())",
            condition="two inputs",
            system=system.name,
        )
    if system.n < 2:
        raise ArgumentError(where, "system", "a system with at least 2 states", system.n)
    given = []
    for label, h in (("h1", h1), ("h2", h2)):
        if h is None:
            given.append(None)
            continue
        expr = check_expression(h, label, where=where)
        stray = expr.free_symbols - set(system.states) - set(system.parameters)
        by_name = {s.name: s for s in (*system.states, *system.parameters)}
        expr = expr.xreplace({s: by_name[s.name] for s in stray if s.name in by_name})
        stray = expr.free_symbols - set(system.states) - set(system.parameters)
        if stray:
            raise ArgumentError(
                where,
                label,
                "an expression in the system's states and parameters",
                received_text=f"{expr}, which depends on {sorted(map(str, stray))}",
            )
        given.append(expr)
    if reference is None:
        ref = np.zeros(system.n)
    else:
        ref = check_array(reference, "reference", where=where, shape=(system.n,))
    key = (_system_key(system), *(None if h is None else sp.srepr(h) for h in given), tuple(ref), tolerance)
    if key in _CACHE:
        return _CACHE[key]
    samples = system.sample_states(np.random.default_rng(20240613), _SAMPLES, margin=0.1)
    ctx = _Context(
        system=system, states=system.states, values=dict(system.parameters), samples=samples, reference=ref
    )
    candidate, attempts = _search(ctx, *given)
    if not candidate.reference_inside:
        if reference is not None:
            raise NotConvertibleError(
                f"{where}: the reference configuration {ref.tolist()} is on the boundary of the domain of "
                "the "
                f"conversion with h1 = {candidate.h1}, h2 = {candidate.h2}",
                condition="domain",
                system=system.name,
                attempts=attempts,
            )
        values = _factor_values(ctx, candidate.factors, samples)
        inside = np.all(np.isfinite(values) & (np.abs(values) > 0.05), axis=1)
        if not np.any(inside):
            raise NotConvertibleError(
                f"{where}: no sample state lies inside the domain of the conversion",
                condition="domain",
                system=system.name,
            )
        ctx.reference = samples[int(np.argmax(inside))]
    transform = ChainedTransform(ctx, candidate, attempts, tolerance)
    _CACHE[key] = transform
    return transform
