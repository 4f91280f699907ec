"""Linearization of a driftless system about a reference trajectory (seed §3.2.2, eq. (3.17)-(3.18)).

Along a feasible reference ``q_d(t)``, ``v_d(t)`` of ``q' = G(q) v`` the errors ``q_e = q - q_d`` and
``v_e = v - v_d`` obey, to first order, the linear time-varying (LTV) system

    q_e' = A(t) q_e + B(t) v_e,   A(t) = d(G(q) v)/dq at (q_d(t), v_d(t)),   B(t) = G(q_d(t))

(seed eq. (3.18), where ``A = sum_i (dg_i/dq) v_di``).  This module provides

* :func:`along_reference` - A(t) and B(t) as numeric functions of time for a reference given by
  callables, with the frozen-time Kalman rank and the controllability Gramian over windows
  (:func:`nonholonomic.analysis.controllability.ltv_gramian`);
* :func:`reference_from_simulation` - a reference interpolated from a simulated run;
* :func:`symbolic_matrices` - A and B in reference symbols ``x_d, ..., v_d1, ...`` (complete: the
  seed prints only the block A1 of the AUV);
* :func:`kalman_matrix` and :func:`frozen_kalman_condition` - the symbolic Kalman matrix of the
  frozen system and the exact condition on the reference under which its rank is full (for the
  AUV: ``v_d1 != 0``, the minor being ``v_d1**2 / cos(theta_d)``; the seed's
  ``v_d1 = v_d3 = v_d4 != 0`` is wrong);
* :func:`silverman_matrix` and :func:`silverman_condition` - the same for the LTV
  (Silverman-Meadows) matrix with constant reference inputs, which is a theorem where the frozen
  test is a heuristic;
* :func:`reference_symbols`, :func:`to_reference`, :func:`default_blocks` - helpers.

The frozen-time rank (A and B evaluated at one instant, as in the seed) is only a heuristic for
an LTV system; the Gramian over a window, or the Silverman-Meadows matrix
``[M_0, M_1, ...]`` with ``M_0 = B``, ``M_{k+1} = A M_k - M_k'``, is the actual test: rank n at one
instant of an interval implies controllability on that interval.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import sympy as sp
from sympy.polys.matrices import DomainMatrix

from ..core.errors import ArgumentError, ArgumentTypeError, SingularConfigurationError
from ..core.numeric import compile_matrix
from ..core.symbolic import denominator_factors, is_zero, to_sin_cos, trig_reduce
from ..core.system import DriftlessSystem
from ..core.validation import (
    check_array,
    check_callable,
    check_instance,
    check_integer,
    check_keywords,
    check_matrix,
    check_returned,
    check_scalar,
    check_time_grid,
    check_tolerance,
)
from .controllability import DEFAULT_RANK_TOLERANCE, kalman_rank, ltv_gramian


def _system(system, where: str) -> DriftlessSystem:
    return check_instance(system, "system", where=where, types=DriftlessSystem)


def _blocks(blocks, where: str, what: str) -> int:
    return check_integer(
        blocks,
        "blocks",
        where=where,
        minimum=1,
        expected=f"a positive integer ({what} needs at least one block)",
    )


__all__ = [
    "LTVLinearization",
    "RankCondition",
    "along_reference",
    "default_blocks",
    "frozen_kalman_condition",
    "kalman_matrix",
    "reference_from_simulation",
    "reference_symbols",
    "silverman_condition",
    "silverman_matrix",
    "symbolic_matrices",
    "to_reference",
]

TimeFunction = Callable[[float], np.ndarray]


# ----------------------------------------------------------------------------- symbolic side
def reference_symbols(system: DriftlessSystem) -> tuple[tuple[sp.Symbol, ...], tuple[sp.Symbol, ...]]:
    """Symbols of the reference: states ``<name>_d`` and inputs ``v_d1, ..., v_dm`` (seed §3.2.2).

    Parameters
    ----------
    system : DriftlessSystem
        The model.

    Returns
    -------
    tuple of tuple of sympy.Symbol
        The reference's states and inputs.

    Examples
    --------
    >>> from nonholonomic.models import unicycle
    >>> reference_symbols(unicycle())
    ((x_d, y_d, theta_d), (v_d1, v_d2))
    """
    _system(system, "reference_symbols")
    states = tuple(sp.Symbol(f"{name}_d", real=True) for name in system.state_names)
    inputs = tuple(sp.Symbol(f"v_d{i + 1}", real=True) for i in range(system.m))
    return states, inputs


def to_reference(system: DriftlessSystem, M) -> sp.Matrix:
    """Rewrite an expression in the states and input symbols of ``system`` in the reference symbols.

    Parameters
    ----------
    system : DriftlessSystem
        The model.
    M : sympy.Matrix
        An expression matrix in ``system.states`` and ``system.input_symbols`` (parameters are kept).

    Examples
    --------
    >>> import sympy as sp
    >>> from nonholonomic.models import unicycle
    >>> uni = unicycle()
    >>> to_reference(uni, uni.G * sp.Matrix(uni.input_symbols)).T
    Matrix([[v_d1*cos(theta_d), v_d1*sin(theta_d), v_d2]])
    """
    _system(system, "to_reference")
    M = check_matrix(M, "M", where="to_reference")
    q_d, v_d = reference_symbols(system)
    mapping = dict(zip(system.states, q_d)) | dict(zip(system.input_symbols, v_d))
    return M.xreplace(mapping)


def symbolic_matrices(system: DriftlessSystem) -> tuple[sp.Matrix, sp.Matrix]:
    """A(q_d, v_d) and B(q_d) of seed eq. (3.18) in the reference symbols, simplified.

    ``A = d(G v)/dq = sum_i (dg_i/dq) v_di`` (all blocks) and ``B = G(q_d)``.

    Parameters
    ----------
    system : DriftlessSystem
        The model, whose :func:`reference_symbols` the matrices are written in.

    Returns
    -------
    tuple of sympy.Matrix
        A (n x n) and B (n x m).

    Examples
    --------
    >>> from nonholonomic.models import unicycle
    >>> A, B = symbolic_matrices(unicycle())
    >>> A
    Matrix([
    [0, 0, -v_d1*sin(theta_d)],
    [0, 0,  v_d1*cos(theta_d)],
    [0, 0,                  0]])
    """
    _system(system, "symbolic_matrices")
    A, B = system.linearization_matrices()
    A = A.applyfunc(lambda e: trig_reduce(e) if e != 0 else e)
    return to_reference(system, A), to_reference(system, B)


def kalman_matrix(A: sp.Matrix, B: sp.Matrix, blocks: int | None = None) -> sp.Matrix:
    """The symbolic Kalman matrix ``[B, AB, ..., A^(k-1) B]`` (seed eq. (2.12)), entries simplified.

    Parameters
    ----------
    A, B : sympy.Matrix
        Square A (n x n) and B (n x m).
    blocks : int, optional
        Number k of blocks (default n).  The expressions grow quickly with k; the rank cannot
        grow after :func:`default_blocks` blocks (``n - rank B + 1``), so ask for no more.

    Examples
    --------
    >>> import sympy as sp
    >>> kalman_matrix(sp.Matrix([[0, 1], [0, 0]]), sp.Matrix([0, 1]))
    Matrix([
    [0, 1],
    [1, 0]])
    """
    where = "linearization.kalman_matrix"
    A = check_matrix(A, "A", where=where, square=True)
    rows = A.shape[0]
    B = check_matrix(B, "B", where=where, shape=(rows, None), shape_meaning=f"as many rows as A ({rows})")
    k = A.shape[0] if blocks is None else _blocks(blocks, where, "the Kalman matrix")
    columns = [B]
    for _ in range(k - 1):
        columns.append((A * columns[-1]).applyfunc(_simplify_entry))
    return sp.Matrix.hstack(*columns)


def silverman_matrix(system: DriftlessSystem, blocks: int = 2) -> sp.Matrix:
    """The LTV controllability matrix ``[M_0, ..., M_(k-1)]`` for constant reference inputs.

    ``M_0 = B``, ``M_(j+1) = A M_j - dM_j/dt`` with ``dM_j/dt = sum_l (dM_j/dq_l) q_l'`` and
    ``q' = G(q_d) v_d`` along the reference (the inputs being constant).  If it has rank n at one
    instant of an interval, the LTV linearization is controllable on that interval
    (Silverman-Meadows); for analytic data (constant inputs give analytic references) it is also
    necessary: a linearization controllable on an interval has rank n at some instant of it.  For
    a driftless system ``M_(j+1) = -[G v_d, X]`` for each column X of ``M_j``: iterated brackets
    with the reference field.

    Returned in the reference symbols of :func:`reference_symbols`.

    Parameters
    ----------
    system : DriftlessSystem
        The model.
    blocks : int, default 2
        Number k of blocks ``M_0 .. M_(k-1)`` (positive).

    Examples
    --------
    >>> from nonholonomic.models import unicycle
    >>> silverman_matrix(unicycle())
    Matrix([
    [cos(theta_d), 0,  v_d2*sin(theta_d), -v_d1*sin(theta_d)],
    [sin(theta_d), 0, -v_d2*cos(theta_d),  v_d1*cos(theta_d)],
    [           0, 1,                  0,                  0]])
    """
    _system(system, "silverman_matrix")
    blocks = _blocks(blocks, "silverman_matrix", "the Silverman matrix")
    A, B = system.linearization_matrices()
    velocity = system.vector_field
    columns = [B]
    for _ in range(blocks - 1):
        M = columns[-1]
        rate = sp.zeros(*M.shape)
        for l, q_l in enumerate(system.states):
            rate += M.diff(q_l) * velocity[l]
        columns.append((A * M - rate).applyfunc(_simplify_entry))
    return to_reference(system, sp.Matrix.hstack(*columns))


def _simplify_entry(e: sp.Expr) -> sp.Expr:
    return trig_reduce(e) if e != 0 else e


def default_blocks(system: DriftlessSystem) -> int:
    """``n - m + 1``: blocks after which neither rank test can grow any more.

    The rank grows by at least one per block until it stalls, and once it stalls it stays
    (for the Kalman matrix by the Cayley-Hamilton argument; for the Silverman-Meadows matrix with
    constant inputs because ``M_(k+1) = -ad_f M_k`` and an ``ad_f``-invariant span stays
    invariant), so starting from rank m it is reached within ``n - m + 1`` blocks.

    Parameters
    ----------
    system : DriftlessSystem
        The model (n states, m inputs).

    Examples
    --------
    >>> import nonholonomic as nh
    >>> default_blocks(nh.models.unicycle()), default_blocks(nh.models.kinematic_car())
    (2, 3)
    """
    _system(system, "default_blocks")
    return system.n - system.m + 1


@dataclass
class RankCondition:
    """The exact condition on the reference under which a controllability matrix has full rank.

    Computed by :func:`frozen_kalman_condition` (the frozen-time Kalman matrix) and
    :func:`silverman_condition` (the LTV matrix for constant reference inputs).

    Attributes
    ----------
    system : DriftlessSystem
    matrix : str
        ``"frozen Kalman"`` or ``"Silverman-Meadows"``.
    fixed : dict
        Reference symbols held at given values (the subset of references examined).
    rank : int
        Generic rank of the matrix (with ``default_blocks`` blocks) over the references.
    blocks : int
        Number of blocks that already reach that rank (the minor is taken among them).
    columns : tuple of str
        Labels of the columns of the chosen minor, for example ``("B[v]", "AB[wy]")`` or
        ``("M0[v]", "M1[wz]")``.
    rows : tuple of int
        Rows of the minor (all rows when the rank is n).
    minor : sympy.Matrix
        The square submatrix.
    determinant : sympy.Expr
        Its determinant in closed form (factored), in the reference symbols.
    vanishing : tuple of sympy.Expr
        Reference-dependent factors of the numerator: the minor vanishes where one of them does.
    undefined : tuple of sympy.Expr
        Reference-dependent factors of the denominators: the model is undefined where one
        vanishes.
    rank_where_vanishing : dict
        For each vanishing factor, the generic rank of the whole matrix on its real zero set,
        sampled at random points of each solution branch (None if that set could not be
        parametrized).

    Notes
    -----
    When the rank is below n, the minor depends on the rows chosen and ``exact`` is usually
    False: the conditions then only say where that particular minor is non-zero.

    Examples
    --------
    >>> from nonholonomic.models import unicycle
    >>> condition = frozen_kalman_condition(unicycle())
    >>> condition.matrix, condition.columns, condition.vanishing, condition.rank_where_vanishing
    ('frozen Kalman', ('B[v]', 'B[omega]', 'AB[omega]'), (v_d1,), {v_d1: 2})
    """

    system: DriftlessSystem
    matrix: str
    fixed: dict
    rank: int
    blocks: int
    columns: tuple[str, ...]
    rows: tuple[int, ...]
    minor: sp.Matrix
    determinant: sp.Expr
    vanishing: tuple[sp.Expr, ...]
    undefined: tuple[sp.Expr, ...]
    rank_where_vanishing: dict = field(default_factory=dict)

    @property
    def exact(self) -> bool:
        """True when the rank drops on the zero set of every vanishing factor.

        Then "no vanishing factor is zero" is necessary and sufficient for the generic rank
        (where the model is defined): sufficient because the minor is non-zero; necessary
        because the rank is lower semicontinuous, so on a zero set where it is generically below
        its maximum it is below it everywhere.
        """
        return all(r is not None and r < self.rank for r in self.rank_where_vanishing.values())

    def conditions(self) -> list[str]:
        """Readable conditions, for example ``["v_d1 != 0", "cos(theta_d) != 0 (model defined)"]``.

        Examples
        --------
        >>> from nonholonomic.models import unicycle
        >>> frozen_kalman_condition(unicycle()).conditions()
        ['v_d1 != 0']
        """
        rows = [f"{sp.sstr(f)} != 0" for f in self.vanishing]
        rows += [f"{sp.sstr(f)} != 0 (model defined)" for f in self.undefined]
        return rows

    @cached_property
    def _factors_compiled(self):
        q_d, v_d = reference_symbols(self.system)
        factors = [*self.vanishing, *self.undefined] or [sp.Integer(1)]
        return compile_matrix(sp.Matrix(factors).subs(self.fixed), (*q_d, *v_d))

    def holds(self, q, v, *, tol: float = 1e-9) -> bool:
        """Whether the condition holds at a reference state ``q`` and input ``v`` (numeric).

        Parameters
        ----------
        q : array_like, shape (n,)
            Reference state.
        v : array_like, shape (m,)
            Reference input.
        tol : float, default 1e-9
            A factor counts as non-zero when its magnitude exceeds ``tol``.

        Examples
        --------
        >>> from nonholonomic.models import unicycle
        >>> condition = frozen_kalman_condition(unicycle())  # v_d1 != 0
        >>> condition.holds([0.0, 0.0, 0.0], [1.0, 0.0]), condition.holds([0.0, 0.0, 0.0], [0.0, 1.0])
        (True, False)
        """
        where = "RankCondition.holds"
        system = self.system
        q = check_array(q, "q", where=where, shape=(system.n,), labels=system.state_names)
        v = check_array(v, "v", where=where, shape=(system.m,), labels=system.inputs)
        tol = check_tolerance(tol, "tol", where=where)
        args = np.concatenate([q, v])
        with np.errstate(all="ignore"):
            values = self._factors_compiled(args)[:, 0]
        return bool(np.all(np.abs(values) > tol))


def _numeric_rank(M: np.ndarray) -> int:
    if M.size == 0 or not np.all(np.isfinite(M)):
        return 0
    s = np.linalg.svd(M, compute_uv=False)
    return int(np.sum(s > DEFAULT_RANK_TOLERANCE * max(1.0, s[0])))


class _Evaluator:
    """A matrix-valued function of the reference, evaluated at random references.

    ``numeric`` maps points of shape (N, n + m) (reference states, then inputs) to matrices
    (N, n, columns).
    """

    def __init__(self, system: DriftlessSystem, numeric, fixed: dict, rng, samples: int):
        self.system = system
        q_d, v_d = reference_symbols(system)
        self.symbols = (*q_d, *v_d)
        self.fixed = fixed
        self.compiled = numeric
        self.rng = rng
        self.samples = samples

    def points(self) -> np.ndarray:
        q = self.system.sample_states(self.rng, self.samples, margin=0.1)
        v = self.rng.uniform(-2.0, 2.0, size=(self.samples, self.system.m))
        pts = np.concatenate([q, v], axis=-1)
        for symbol, value in self.fixed.items():
            pts[:, self.symbols.index(symbol)] = value
        return pts

    def generic_rank(self, pts: np.ndarray, columns=slice(None)) -> int:
        return max(_numeric_rank(M[:, columns]) for M in self.compiled(pts))

    def rank_on_zero_set(self, factor: sp.Expr) -> int | None:
        """Generic rank on the real zero set of ``factor`` (None if it cannot be parametrized).

        A positive sum of even powers (``v_d3**2 + v_d4**2``) vanishes only where all its
        symbols do; any other factor is solved for one of its symbols (inputs first) and its
        real solution branches are sampled.
        """
        involved = [s for s in self.symbols if s in factor.free_symbols and s not in self.fixed]
        if not involved:
            return None
        try:
            poly = sp.Poly(factor, *involved)
        except sp.PolynomialError:
            poly = None
        if poly is not None and all(
            c > 0 and all(e % 2 == 0 for e in monomial) for monomial, c in poly.terms()
        ):
            pts = self.points()
            for symbol in involved:
                pts[:, self.symbols.index(symbol)] = 0.0
            return self.generic_rank(pts)
        v_d = set(self.symbols[self.system.n :])
        for symbol in sorted(involved, key=lambda s: (s not in v_d, str(s))):  # prefer inputs
            try:
                solutions = sp.solve(factor, symbol)
            except NotImplementedError:  # pragma: no cover - sympy limits
                continue
            index = self.symbols.index(symbol)
            others = [s for s in self.symbols if s != symbol]
            ranks = []
            for solution in solutions:
                value = sp.lambdify(others, solution, modules="numpy")
                pts = self.points()
                rest = np.delete(pts, index, axis=-1)
                with np.errstate(all="ignore"):
                    values = np.asarray(value(*rest.T), dtype=complex)
                values = np.broadcast_to(values, (len(pts),))
                if not np.all(np.isfinite(values)) or np.any(np.abs(values.imag) > 1e-12):
                    continue  # a complex branch: no real references there
                pts[:, index] = values.real
                ranks.append(self.generic_rank(pts))
            if ranks:
                return max(ranks)
        return None


def _column_labels(system: DriftlessSystem, blocks: int, kind: str) -> list[str]:
    if kind == "frozen Kalman":
        powers = ["", "A", *(f"A^{k}" for k in range(2, blocks))]
        return [f"{powers[k]}B[{u}]" for k in range(blocks) for u in system.inputs]
    return [f"M{k}[{u}]" for k in range(blocks) for u in system.inputs]


def _trig_det(M: sp.Matrix) -> sp.Expr:
    """Determinant of a matrix of rational functions of sines and cosines, reduced and factored.

    The sines and cosines become independent symbols, the determinant is computed over the field
    of rational functions (fast, exact), and the result is reduced with ``sin^2 + cos^2 = 1``.
    """
    M = sp.Matrix(M).applyfunc(lambda e: sp.expand_trig(to_sin_cos(e)))
    angles = sorted({f.args[0] for f in M.atoms(sp.sin, sp.cos)}, key=sp.default_sort_key)
    forward = {}
    for i, angle in enumerate(angles):
        forward[sp.sin(angle)] = sp.Dummy(f"s{i}")
        forward[sp.cos(angle)] = sp.Dummy(f"c{i}")
    backward = {v: k for k, v in forward.items()}
    field_matrix = DomainMatrix.from_Matrix(M.xreplace(forward)).to_field()
    determinant = field_matrix.domain.to_sympy(field_matrix.det())
    return sp.factor(trig_reduce(determinant.xreplace(backward)))


def _simplest_minor(evaluator, symbolic, point, rank, blocks, m, budget: int = 8):
    """A rank x rank minor among the first ``blocks`` blocks with the simplest determinant.

    All columns of the first block (B has full column rank) are kept; the others, and the rows,
    are chosen among the combinations that reach the rank at ``point``; up to ``budget`` column
    choices times ``budget`` row choices are computed in closed form and the determinant with the
    fewest factors (then operations) is kept.
    """
    n = symbolic.shape[0]
    K0 = evaluator.compiled(point[None])[0][:, : blocks * m]
    base = [j for j in range(m) if _numeric_rank(K0[:, : j + 1]) == j + 1]
    extra = rank - len(base)
    combos = [
        c
        for c in itertools.islice(itertools.combinations(range(m, blocks * m), extra), 5000)
        if _numeric_rank(K0[:, [*base, *c]]) == rank
    ]
    if not combos:  # pragma: no cover - the greedy choice always exists
        raise RuntimeError("no minor reaches the generic rank")
    combos.sort(key=lambda c: (max(c, default=0) // m, sum(sp.count_ops(symbolic[:, j]) for j in c)))
    best = None
    for combo in combos[:budget]:
        chosen = [*base, *combo]
        row_sets = [
            list(r)
            for r in itertools.islice(itertools.combinations(range(n), rank), 200)
            if _numeric_rank(K0[list(r)][:, chosen]) == rank
        ]
        for rows in row_sets[:budget]:
            minor = symbolic.extract(rows, chosen)
            determinant = _trig_det(minor)
            numerator = sp.fraction(sp.together(determinant))[0]
            score = (len(sp.factor_list(numerator)[1]), sp.count_ops(determinant))
            if best is None or score < best[0]:
                best = (score, rows, chosen, minor, determinant)
    return best[1:]


def _rank_condition(
    system, kind, numeric, symbolic_blocks, denominators, fixed, samples, seed
) -> RankCondition:
    """Shared analysis: ``numeric`` evaluates the whole matrix, ``symbolic_blocks(k)`` gives k blocks."""
    where = "silverman_condition" if kind == "Silverman-Meadows" else "frozen_kalman_condition"
    _system(system, where)
    samples = check_integer(samples, "samples", where=where, minimum=1)
    seed = check_integer(seed, "seed", where=where, minimum=0)
    m = system.m
    resolved = _fixed_references(system, fixed, where)
    evaluator = _Evaluator(system, numeric, resolved, np.random.default_rng(seed), samples)
    pts = evaluator.points()
    rank = evaluator.generic_rank(pts)
    total = evaluator.compiled(pts[:1]).shape[-1] // m
    blocks = next(k for k in range(1, total + 1) if evaluator.generic_rank(pts, slice(0, k * m)) == rank)
    restricted = symbolic_blocks(blocks).subs(resolved)
    _refuse_degenerate_fixed(evaluator, pts, rank, resolved, where)
    rows, chosen, minor, determinant = _simplest_minor(evaluator, restricted, pts[0], rank, blocks, m)
    vanishing, undefined = _determinant_factors(system, determinant, denominators)
    labels = _column_labels(system, blocks, kind)
    return RankCondition(
        system=system,
        matrix=kind,
        fixed=resolved,
        rank=rank,
        blocks=blocks,
        columns=tuple(labels[j] for j in chosen),
        rows=tuple(rows),
        minor=minor,
        determinant=determinant,
        vanishing=vanishing,
        undefined=undefined,
        rank_where_vanishing={f: evaluator.rank_on_zero_set(f) for f in vanishing},
    )


def _fixed_references(system: DriftlessSystem, fixed, where: str) -> dict:
    """The ``fixed`` argument as reference symbols -> floats (keys may be the symbols' names)."""
    q_d, v_d = reference_symbols(system)
    by_name = {str(s): s for s in (*q_d, *v_d)}
    if fixed is not None and not isinstance(fixed, Mapping):
        raise ArgumentTypeError(where, "fixed", "a mapping of reference symbols (or names) to numbers", fixed)
    resolved = {}
    for key, value in dict(fixed or {}).items():
        if not isinstance(key, (str, sp.Symbol)):
            raise ArgumentTypeError(where, "fixed", "keyed by reference symbols or their names", key)
        symbol = by_name.get(str(key))
        if symbol is None:
            raise ArgumentError(
                where,
                "fixed",
                f"keyed by reference symbols ({', '.join(sorted(by_name))})",
                str(key),
                detail=f"{str(key)!r} is not a reference symbol",
            )
        resolved[symbol] = check_scalar(value, f"fixed[{str(key)!r}]", where=where)
    return resolved


def _refuse_degenerate_fixed(evaluator: _Evaluator, pts: np.ndarray, rank: int, resolved: dict, where: str):
    """Refuse fixed values at which the matrices overflow or fall below the rank of B."""
    values = evaluator.compiled(pts)
    base_rank = evaluator.generic_rank(pts, slice(0, evaluator.system.m))
    if resolved and (not np.all(np.isfinite(values)) or np.abs(values).max() > 1e150 or rank < base_rank):
        raise ArgumentError(
            where,
            "fixed",
            "moderate values (the matrices overflow or lose their numeric rank at these references)",
            {str(k): v for k, v in resolved.items()},
        )


def _determinant_factors(system: DriftlessSystem, determinant: sp.Expr, denominators) -> tuple[tuple, tuple]:
    """The reference-dependent factors of the determinant's numerator and of the denominators."""
    q_d, v_d = reference_symbols(system)
    reference = set(q_d) | set(v_d)
    numerator, denominator = sp.fraction(sp.together(determinant))
    vanishing = tuple(b for b, _ in sp.factor_list(numerator)[1] if b.free_symbols & reference)
    undefined: tuple[sp.Expr, ...] = ()
    for f in [b for b, _ in sp.factor_list(denominator)[1]] + list(denominators):
        if f.free_symbols & reference and not any(is_zero(f - u) or is_zero(f + u) for u in undefined):
            undefined += (f,)
    return vanishing, undefined


def _compiled_in_reference(system: DriftlessSystem, M: sp.Matrix):
    q_d, v_d = reference_symbols(system)
    return compile_matrix(sp.Matrix(M).subs(system.parameters), (*q_d, *v_d))


def frozen_kalman_condition(
    system: DriftlessSystem,
    *,
    fixed: Mapping | None = None,
    samples: int = 6,
    seed: int = 0,
) -> RankCondition:
    """The exact condition on the reference for full rank of the frozen Kalman matrix (seed §3.2.2).

    The frozen-time Kalman matrix ``[B, AB, ..., A^(k-1) B]`` is formed with ``A(q_d, v_d)`` and
    ``B(q_d)`` at one instant (k = :func:`default_blocks`, enough for the rank to settle).  Its
    generic rank r is computed at random references; among the r x r minors of the fewest blocks
    that reach it, the one with the simplest closed-form determinant is chosen and factored; and
    on the zero set of each factor the generic rank of the whole matrix is evaluated (the factor
    is solved for one of its symbols, inputs first).

    Parameters
    ----------
    system : DriftlessSystem
    fixed : mapping, optional
        Reference symbols (or their names, for example ``{"v_d1": 0}``) held at given values:
        the analysis is then restricted to those references.
    samples : int
        Number of random references used for generic ranks.
    seed : int
        Seed of the random references.

    Examples
    --------
    The unicycle along a reference: full rank iff the reference speed is non-zero.

    >>> from nonholonomic.models import unicycle
    >>> condition = frozen_kalman_condition(unicycle())
    >>> condition.rank, condition.blocks, condition.determinant
    (3, 2, -v_d1)
    >>> condition.conditions(), condition.exact
    (['v_d1 != 0'], True)
    """
    _system(system, "frozen_kalman_condition")
    A, B = symbolic_matrices(system)
    A_num, B_num = _compiled_in_reference(system, A), _compiled_in_reference(system, B)
    total = default_blocks(system)

    def numeric(points: np.ndarray) -> np.ndarray:
        A_values, columns = A_num(points), [B_num(points)]
        for _ in range(total - 1):
            columns.append(A_values @ columns[-1])
        return np.concatenate(columns, axis=-1)

    def symbolic(blocks: int) -> sp.Matrix:
        return kalman_matrix(A, B, blocks)

    denominators = denominator_factors(sp.Matrix.hstack(A, B))
    return _rank_condition(system, "frozen Kalman", numeric, symbolic, denominators, fixed, samples, seed)


def silverman_condition(
    system: DriftlessSystem,
    *,
    blocks: int | None = None,
    fixed: Mapping | None = None,
    samples: int = 6,
    seed: int = 0,
) -> RankCondition:
    """The condition for full rank of the LTV (Silverman-Meadows) matrix, constant reference inputs.

    Like :func:`frozen_kalman_condition` for :func:`silverman_matrix` with ``blocks`` blocks
    (default :func:`default_blocks`).  Full rank at one instant implies that the LTV
    linearization is controllable on every interval containing it; this, unlike the frozen-time
    test, is a theorem.

    Parameters
    ----------
    system : DriftlessSystem
        The model.
    blocks : int, optional
        Number of blocks of the Silverman-Meadows matrix (default :func:`default_blocks`).
    fixed : mapping, optional
        Reference symbols (or their names) held at given values, as in :func:`frozen_kalman_condition`.
    samples : int, default 6
        Number of random references used for generic ranks.
    seed : int, default 0
        Seed of the random references.

    Examples
    --------
    >>> from nonholonomic.models import unicycle
    >>> condition = silverman_condition(unicycle())
    >>> condition.determinant, condition.rank_where_vanishing, condition.exact
    (v_d2, {v_d2: 3}, False)
    >>> silverman_condition(unicycle(), fixed={"v_d2": 0}).conditions()  # driving straight
    ['v_d1 != 0']

    A turning unicycle is LTV-controllable even at rest; one that does not turn needs speed.
    """
    _system(system, "silverman_condition")
    k = (
        default_blocks(system)
        if blocks is None
        else _blocks(blocks, "silverman_condition", "the Silverman matrix")
    )
    full = silverman_matrix(system, k)
    numeric = _compiled_in_reference(system, full)
    m = system.m
    return _rank_condition(
        system,
        "Silverman-Meadows",
        numeric,
        lambda b: full[:, : b * m],
        denominator_factors(full),
        fixed,
        samples,
        seed,
    )


# ----------------------------------------------------------------------------- numeric side
def _check_reference(function, name: str, size: int) -> Callable[[float], np.ndarray]:
    return check_callable(
        function,
        name,
        where="along_reference",
        expected=f"a callable of time t returning an array of shape ({size},)",
    )


class LTVLinearization:
    """The LTV linearization ``q_e' = A(t) q_e + B(t) v_e`` along a reference (seed eq. (3.18)).

    Built by :func:`along_reference`.  ``A`` and ``B`` are callables of time; the object also
    unpacks as ``A, B = along_reference(...)``.

    Attributes
    ----------
    system : DriftlessSystem
        The model.
    q_ref, v_ref : callable
        The reference state and input as functions of time.
    parameters : dict
        Parameter values overriding the system's defaults (checked when the object is built).

    Examples
    --------
    >>> import numpy as np
    >>> from nonholonomic.models import unicycle
    >>> L = along_reference(unicycle(), lambda t: np.array([t, 0.0, 0.0]), lambda t: np.array([1.0, 0.0]))
    >>> isinstance(L, LTVLinearization), L.frozen_kalman_rank(0.5)
    (True, 3)
    """

    def __init__(
        self,
        system: DriftlessSystem,
        q_ref: TimeFunction,
        v_ref: TimeFunction,
        *,
        parameters: Mapping | None = None,
    ) -> None:
        check_instance(system, "system", where="along_reference", types=DriftlessSystem)
        self.system = system
        self.q_ref = _check_reference(q_ref, "q_ref", system.n)
        self.v_ref = _check_reference(v_ref, "v_ref", system.m)
        system.parameter_vector(parameters, where="along_reference")  # refused now, not at the first call
        self.parameters = dict(parameters or {})
        self._last: tuple | None = None  # (t, (A, B)) of the last scalar time: A(t) then B(t) evaluate once

    def _reference(self, t: float, where: str) -> tuple[np.ndarray, np.ndarray]:
        t = check_scalar(t, "t", where=where)
        out = []
        for name, function, size, labels in (
            ("q_ref", self.q_ref, self.system.n, self.system.state_names),
            ("v_ref", self.v_ref, self.system.m, self.system.inputs),
        ):
            value = check_returned(function(t), f"{name}({t:g})", where=where)
            if value.shape != (size,):
                raise ArgumentError(
                    where,
                    name,
                    f"a callable returning an array of shape ({size},) ({', '.join(labels)})",
                    received_text=f"{name}({t:g}) has shape {value.shape}",
                )
            out.append(value)
        return out[0], out[1]

    def matrices(
        self, t: float, *, where: str = "LTVLinearization.matrices"
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(A(t), B(t))``; raises :class:`SingularConfigurationError` where the reference is singular.

        Parameters
        ----------
        t : float
            Time (the reference callables are evaluated there).
        where : str, optional
            The function named in error messages.

        Examples
        --------
        >>> import numpy as np
        >>> from nonholonomic.models import unicycle
        >>> straight = along_reference(unicycle(), lambda t: np.r_[t, 0, 0], lambda t: np.r_[1.0, 0])
        >>> A, B = straight.matrices(1.0)
        >>> (A + 0.0)[1], B[:, 0]  # y_e' = v_d1 theta_e; the first input drives along x
        (array([0., 0., 1.]), array([1., 0., 0.]))
        """
        last = self._last
        scalar = isinstance(t, (float, int)) and not isinstance(t, bool)
        if last is not None and scalar and last[0] == t:  # A(t) then B(t): one evaluation
            return last[1]
        result = self._matrices(t, where)
        self._last = (t, result) if scalar else None
        return result

    def _matrices(self, t: float, where: str) -> tuple[np.ndarray, np.ndarray]:
        q, v = self._reference(t, where)
        try:
            return self.system.linearize(q, v, parameters=self.parameters)
        except SingularConfigurationError as error:
            raise SingularConfigurationError(
                f"at t = {t:.6g} s the reference is singular: {error}",
                states=error.states,
                reason=error.reason,
                time=float(t),
            ) from error

    def A(self, t: float) -> np.ndarray:
        """A(t) = d(G v)/dq at the reference (n x n).

        Parameters
        ----------
        t : float
            As for :meth:`matrices`.

        Examples
        --------
        >>> import numpy as np
        >>> from nonholonomic.models import unicycle
        >>> straight = along_reference(unicycle(), lambda t: np.r_[t, 0, 0], lambda t: np.r_[1.0, 0])
        >>> float(straight.A(3.0)[1, 2])
        1.0
        """
        return self.matrices(t, where="LTVLinearization.A")[0]

    def B(self, t: float) -> np.ndarray:
        """B(t) = G(q_ref(t)) (n x m).

        Parameters
        ----------
        t : float
            The time, in seconds (see :meth:`matrices`).

        Examples
        --------
        >>> import numpy as np
        >>> from nonholonomic.models import unicycle
        >>> straight = along_reference(unicycle(), lambda t: np.r_[t, 0, 0], lambda t: np.r_[1.0, 0])
        >>> straight.B(3.0)
        array([[1., 0.],
               [0., 0.],
               [0., 1.]])
        """
        return self.matrices(t, where="LTVLinearization.B")[1]

    def __iter__(self):
        return iter((self.A, self.B))

    def frozen_kalman_rank(self, t: float, *, tol: float | None = None) -> int:
        """Rank of ``[B, AB, ..., A^(n-1) B]`` with A and B frozen at time t (seed §3.2.2).

        Parameters
        ----------
        t : float
            As for :meth:`matrices`.
        tol : float, optional
            Rank tolerance of :func:`~nonholonomic.analysis.controllability.kalman_rank`.

        Examples
        --------
        >>> import numpy as np
        >>> from nonholonomic.models import unicycle
        >>> straight = along_reference(unicycle(), lambda t: np.r_[t, 0, 0], lambda t: np.r_[1.0, 0])
        >>> at_rest = along_reference(unicycle(), lambda t: np.zeros(3), lambda t: np.zeros(2))
        >>> straight.frozen_kalman_rank(0.0), at_rest.frozen_kalman_rank(0.0)
        (3, 2)
        """
        A, B = self.matrices(t, where="LTVLinearization.frozen_kalman_rank")
        return kalman_rank(A, B, tol=tol)

    def frozen_kalman_ranks(self, times: Sequence[float], *, tol: float | None = None) -> np.ndarray:
        """:meth:`frozen_kalman_rank` at each time.

        Parameters
        ----------
        times : float or 1-D array_like
            The times.
        tol : float, optional
            As for :meth:`frozen_kalman_rank`.

        Examples
        --------
        >>> import numpy as np
        >>> from nonholonomic.models import unicycle
        >>> straight = along_reference(unicycle(), lambda t: np.r_[t, 0, 0], lambda t: np.r_[1.0, 0])
        >>> straight.frozen_kalman_ranks([0.0, 1.0, 2.0])
        array([3, 3, 3])
        """
        times = check_array(times, "times", where="LTVLinearization.frozen_kalman_ranks", ndim=(0, 1))
        return np.array([self.frozen_kalman_rank(t, tol=tol) for t in np.atleast_1d(times)], dtype=int)

    def gramian(self, t0: float, t1: float, **kwargs) -> np.ndarray:
        """The controllability Gramian on ``[t0, t1]``
        (:func:`~nonholonomic.analysis.controllability.ltv_gramian`).

        Parameters
        ----------
        t0, t1 : float
            The window, ``t1 > t0``.
        **kwargs
            ``rtol``, ``atol``, ``max_evaluations`` of
            :func:`~nonholonomic.analysis.controllability.ltv_gramian`.

        Examples
        --------
        Driving straight, the Gramian on [0, 1] is non-singular; at rest the sideways direction is lost:

        >>> import numpy as np
        >>> from nonholonomic.models import unicycle
        >>> straight = along_reference(unicycle(), lambda t: np.r_[t, 0, 0], lambda t: np.r_[1.0, 0])
        >>> np.round(straight.gramian(0.0, 1.0), 6)
        array([[ 1.      ,  0.      ,  0.      ],
               [ 0.      ,  0.333333, -0.5     ],
               [ 0.      , -0.5     ,  1.      ]])
        >>> at_rest = along_reference(unicycle(), lambda t: np.zeros(3), lambda t: np.zeros(2))
        >>> np.linalg.eigvalsh(at_rest.gramian(0.0, 1.0)).round(12) + 0.0
        array([0., 1., 1.])
        """
        options = check_keywords(
            kwargs, ltv_gramian, where="LTVLinearization.gramian", exclude=("A", "B", "t0", "t1")
        )
        return ltv_gramian(self.A, self.B, t0, t1, **options)

    def sliding_gramian_eigenvalues(self, starts: Sequence[float], window: float, **kwargs) -> np.ndarray:
        """Eigenvalues (ascending) of the Gramian on ``[t, t + window]`` for each start t.

        Returns an array of shape ``(len(starts), n)``; column 0 is the smallest eigenvalue, which
        is positive exactly when the linearization is controllable on that window.

        Parameters
        ----------
        starts : 1-D array_like
            Start times of the windows.
        window : float
            The windows' length in seconds (positive).
        **kwargs
            Passed to :meth:`gramian`.

        Examples
        --------
        >>> import numpy as np
        >>> from nonholonomic.models import unicycle
        >>> straight = along_reference(unicycle(), lambda t: np.r_[t, 0, 0], lambda t: np.r_[1.0, 0])
        >>> straight.sliding_gramian_eigenvalues([0.0, 1.0], 1.0).round(4)  # the same on every window
        array([[0.0657, 1.    , 1.2676],
               [0.0657, 1.    , 1.2676]])
        """
        where = "LTVLinearization.sliding_gramian_eigenvalues"
        window = check_scalar(
            window, "window", where=where, positive=True, expected="positive (a finite length in seconds)"
        )
        starts = check_array(starts, "starts", where=where, ndim=1)
        options = check_keywords(kwargs, ltv_gramian, where=where, exclude=("A", "B", "t0", "t1"))
        return np.array([np.linalg.eigvalsh(self.gramian(t, t + window, **options)) for t in starts])

    def __repr__(self) -> str:
        return f"LTVLinearization(system={self.system.name!r})"


def along_reference(
    system: DriftlessSystem,
    q_ref: TimeFunction,
    v_ref: TimeFunction,
    *,
    parameters: Mapping | None = None,
) -> LTVLinearization:
    """The linearization of ``q' = G(q) v`` along ``(q_ref(t), v_ref(t))`` (seed eq. (3.17)-(3.18)).

    Parameters
    ----------
    system : DriftlessSystem
    q_ref, v_ref : callable ``t -> array``
        A feasible reference: ``q_ref' = G(q_ref) v_ref`` (for example from
        :func:`reference_from_simulation`).  Shapes (n,) and (m,).
    parameters : mapping, optional
        Parameter values overriding the system's defaults.

    Returns
    -------
    LTVLinearization
        With callables ``.A(t)``, ``.B(t)``; unpacks as ``A, B``.

    Examples
    --------
    The unicycle driving straight along x at unit speed:

    >>> import numpy as np
    >>> from nonholonomic.models import unicycle
    >>> A, B = along_reference(unicycle(), lambda t: np.array([t, 0.0, 0.0]),
    ...                        lambda t: np.array([1.0, 0.0]))
    >>> A(2.0) + 0.0
    array([[0., 0., 0.],
           [0., 0., 1.],
           [0., 0., 0.]])
    >>> along_reference(unicycle(), lambda t: np.array([t, 0.0, 0.0]),
    ...                 lambda t: np.array([1.0, 0.0])).frozen_kalman_rank(0.0)
    3
    """
    return LTVLinearization(system, q_ref, v_ref, parameters=parameters)


def reference_from_simulation(
    result, inputs: TimeFunction | None = None
) -> tuple[TimeFunction, TimeFunction]:
    """Callables ``q_ref(t)``, ``v_ref(t)`` interpolating a simulated run (cubic splines).

    Parameters
    ----------
    result : nonholonomic.sim.simulation.SimulationResult
        A run of the open-loop system (at least 4 time points).
    inputs : callable ``t -> v``, optional
        The exact input signal; by default the recorded inputs are interpolated too.

    Raises
    ------
    ValueError
        If the run is too short, or (when called) if t lies outside the simulated interval.

    Examples
    --------
    >>> import numpy as np
    >>> from nonholonomic.models import unicycle
    >>> from nonholonomic.sim.simulation import simulate
    >>> run = simulate(unicycle(), [0.0, 0.0, 0.0], 2.0, [1.0, 0.5])
    >>> q_ref, v_ref = reference_from_simulation(run)
    >>> np.round(q_ref(2.0), 6), v_ref(1.0)
    (array([1.682942, 0.919395, 1.      ]), array([1. , 0.5]))
    """
    from scipy.interpolate import CubicSpline

    where = "reference_from_simulation"
    if not all(hasattr(result, a) for a in ("time", "states", "inputs")):
        raise ArgumentTypeError(
            where,
            "result",
            "a simulated run (with time, states and inputs), for example from simulate()",
            result,
        )
    if inputs is not None:
        check_callable(inputs, "inputs", where=where, expected="a callable of time t (or None)")
    time = check_time_grid(result.time, "result.time", where=where, start=None, min_size=1)
    if time.size < 4:
        raise ArgumentError(
            where,
            "result",
            "a run of at least 4 simulated time points",
            received_text=f"{time.size} (a reference needs at least 4 simulated time points)",
        )
    states_values = check_array(result.states, "result.states", where=where, shape=(time.size, None))
    input_values = check_array(result.inputs, "result.inputs", where=where, shape=(time.size, None))
    t0, t1 = float(time[0]), float(time[-1])
    slack = 1e-9 * max(1.0, abs(t1))
    states = CubicSpline(time, states_values, axis=0)
    recorded = CubicSpline(time, input_values, axis=0)

    def inside(t: float) -> float:
        t = check_scalar(t, "t", where="reference_from_simulation: q_ref/v_ref")
        if not (t0 - slack <= t <= t1 + slack):
            raise ValueError(f"t = {t:g} s is outside the simulated interval [{t0:g}, {t1:g}] s")
        return min(max(float(t), t0), t1)

    def q_ref(t: float) -> np.ndarray:
        return states(inside(t))

    def v_ref(t: float) -> np.ndarray:
        t = inside(t)
        if inputs is None:
            return recorded(t)
        return check_returned(inputs(t), f"inputs({t:g})", where="reference_from_simulation: v_ref")

    return q_ref, v_ref
