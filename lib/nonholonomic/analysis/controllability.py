"""Controllability of driftless systems: Chow's theorem, the LARC and linear tests.

* :func:`accessibility` builds the filtration Delta_1 ⊂ Delta_2 ⊂ ... of seed eq. (2.9), whose
  dimensions form the growth vector; the system is controllable where the final distribution
  has full rank n (Chow's theorem, seed eq. (2.8)).
* :func:`rank_at` evaluates that rank at one configuration (SVD, stated tolerance).
* :func:`nilpotency` reports which left-normed brackets of each length are non-zero.
* :func:`kalman_rank` and :func:`ltv_gramian` are the linear tests used for linearizations at a
  point (seed eq. (2.12)-(2.13)) and along a trajectory (seed §2.6.3, §3.2.2).

Generic ranks are computed numerically at random configurations away from the singular set
(probability-one genericity); symbolic results (determinants, singular sets) are exact.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from ..core.errors import ArgumentError, SingularConfigurationError
from ..core.lie import bracket
from ..core.numeric import CompiledMatrix, compile_matrix
from ..core.singularity import Singularity, refuse_singular
from ..core.symbolic import denominator_factors
from ..core.system import DriftlessSystem
from ..core.validation import (
    check_array,
    check_callable,
    check_finite_result,
    check_instance,
    check_integer,
    check_returned,
    check_scalar,
    check_tolerance,
)

__all__ = [
    "DEFAULT_MAX_EVALUATIONS",
    "DEFAULT_RANK_TOLERANCE",
    "Accessibility",
    "BracketField",
    "NilpotencyReport",
    "SingularSet",
    "accessibility",
    "is_involutive",
    "kalman_matrix_numeric",
    "kalman_rank",
    "ltv_gramian",
    "nilpotency",
    "rank_at",
]

#: Relative tolerance of numeric ranks: singular values below ``1e-9 * max(1, s_max)`` count
#: as zero.
DEFAULT_RANK_TOLERANCE = 1e-9

_SAMPLES = 6  # random configurations used for generic ranks and zero tests
#: Default bound on the right-hand-side evaluations of one Gramian integration (a 3 s window along the
#: AUV's sinusoid takes about 1,000).
DEFAULT_MAX_EVALUATIONS = 20_000


@dataclass(frozen=True)
class BracketField:
    """A vector field of the accessibility filtration: a generator or an iterated bracket.

    Attributes
    ----------
    label : str
        Readable name, for example ``"g2"`` or ``"[g1,[g1,g2]]"``.
    field : sympy.Matrix
        The vector field as an (n, 1) column.
    length : int
        Number of generators in the bracket (1 for a generator).
    generator : int or None
        For a generator, its index (0-based); ``None`` for a bracket.

    Examples
    --------
    >>> from nonholonomic.models import unicycle
    >>> [(b.label, b.length, b.generator) for b in accessibility(unicycle()).basis]
    [('g1', 1, 0), ('g2', 1, 1), ('[g1,g2]', 2, None)]
    """

    label: str
    field: sp.Matrix
    length: int
    generator: int | None = None


def _numeric_rank(M: np.ndarray, tol: float = DEFAULT_RANK_TOLERANCE) -> int:
    """Rank by SVD after scaling every non-zero column to unit length.

    Scaling does not change the rank but keeps a large bracket (near a singular set) from hiding
    the others below a relative tolerance.  Columns are divided by their largest entry before
    their norm is taken, so that huge entries do not overflow.
    """
    peak = np.abs(M).max(axis=0) if M.size else np.zeros(M.shape[-1])
    scaled = np.divide(M, peak, out=np.zeros_like(M), where=peak > 0)
    unit = np.linalg.norm(scaled, axis=0)
    with np.errstate(over="ignore"):
        keep = (unit > 0) & (peak * unit > tol)
    if not np.any(keep):
        return 0
    s = np.linalg.svd(scaled[:, keep] / unit[keep], compute_uv=False)
    return int(np.sum(s > tol * max(1.0, s[0])))


def _rank(stack: np.ndarray) -> int:
    """Largest numeric rank over a stack of matrices (P, n, r)."""
    if stack.shape[-1] == 0:
        return 0
    ranks = [_numeric_rank(M) for M in stack if np.all(np.isfinite(M))]
    return max(ranks) if ranks else 0


class _Sampler:
    """Evaluates candidate fields at a fixed set of random configurations."""

    def __init__(self, system: DriftlessSystem, samples: int = _SAMPLES):
        self.system = system
        self.points = system.sample_states(np.random.default_rng(20240613), samples)
        self.arguments = system.numerics.arguments(self.points)

    def values(self, column: sp.Matrix) -> np.ndarray:
        return compile_matrix(column, self.system.arguments)(self.arguments)[..., 0]

    def is_zero(self, values: np.ndarray) -> bool:
        return bool(np.all(np.abs(values) < 1e-10))


@dataclass
class SingularSet:
    """Where the accessibility rank condition fails or the fields are undefined.

    Attributes
    ----------
    determinant : sympy.Expr
        ``det M`` for the square matrix M of independent fields (or ``det(M^T M)`` when the
        generic rank is below n), simplified.
    rank_drop : tuple of sympy.Expr
        State-dependent factors of the numerator of the determinant: the rank drops where one
        of them vanishes.
    undefined : tuple of sympy.Expr
        State-dependent factors of the denominators of the fields and brackets: the fields
        are undefined where one vanishes.
    solutions : dict
        For each factor in one state, its zero set in (-pi, pi] (a sympy set), when sympy can
        solve it.

    Examples
    --------
    >>> from nonholonomic.models import kinematic_car
    >>> accessibility(kinematic_car()).singular_set.conditions()
    ['cos(phi) = 0 (fields undefined)']
    """

    determinant: sp.Expr
    rank_drop: tuple[sp.Expr, ...]
    undefined: tuple[sp.Expr, ...]
    solutions: dict = field(default_factory=dict)

    @property
    def is_empty(self) -> bool:
        """True when the rank is full and the fields are defined everywhere."""
        return not self.rank_drop and not self.undefined

    def conditions(self) -> list[str]:
        """Readable conditions, for example ``["cos(theta) = 0 (fields undefined)"]``.

        Returns
        -------
        list of str

        Examples
        --------
        >>> from nonholonomic.models import unicycle
        >>> accessibility(unicycle()).singular_set.conditions()
        []
        """
        rows = [f"{sp.sstr(f)} = 0 (rank drops)" for f in self.rank_drop]
        rows += [f"{sp.sstr(f)} = 0 (fields undefined)" for f in self.undefined]
        return rows


@dataclass
class Accessibility:
    """The accessibility filtration of a driftless system (seed eq. (2.9)).

    Attributes
    ----------
    system : DriftlessSystem
        The system analysed.
    growth_vector : tuple of int
        Generic dimensions (dim Delta_1, dim Delta_2, ...).
    rank : int
        Generic rank of the accessibility distribution (n means the LARC holds generically).
    degree : int
        Degree of nonholonomy: the bracket length at which the rank stops growing.
    basis : tuple of BracketField
        The generators followed by the independent brackets chosen, in order.
    candidates : tuple of BracketField
        Every non-zero bracket computed (including dependent ones); used by :func:`rank_at`.

    Examples
    --------
    >>> from nonholonomic.models import kinematic_car
    >>> acc = accessibility(kinematic_car())
    >>> acc.controllable, acc.degree, acc.labels
    (True, 3, ('g1', 'g2', '[g1,g2]', '[g1,[g1,g2]]'))
    """

    system: DriftlessSystem
    growth_vector: tuple[int, ...]
    rank: int
    degree: int
    basis: tuple[BracketField, ...]
    candidates: tuple[BracketField, ...]

    @property
    def brackets(self) -> tuple[BracketField, ...]:
        """The independent brackets (length >= 2) that complete the generators."""
        return tuple(b for b in self.basis if b.length >= 2)

    @property
    def labels(self) -> tuple[str, ...]:
        """Labels of the basis, for example ``("g1", "g2", "[g1,g2]")``."""
        return tuple(b.label for b in self.basis)

    @property
    def controllable(self) -> bool:
        """True when the generic rank equals the number of states (Chow's theorem)."""
        return self.rank == self.system.n

    @cached_property
    def matrix(self) -> sp.Matrix:
        """The n x r matrix of the basis fields (square when the LARC holds)."""
        return sp.Matrix.hstack(*(b.field for b in self.basis))

    @cached_property
    def _all_fields(self) -> CompiledMatrix:
        M = sp.Matrix.hstack(*(b.field for b in self.candidates))
        return compile_matrix(M, self.system.arguments)

    @cached_property
    def _undefined_compiled(self) -> CompiledMatrix | None:
        undefined = self.singular_set.undefined
        if not undefined:
            return None
        return compile_matrix(sp.Matrix(undefined), self.system.arguments)

    @cached_property
    def singular_set(self) -> SingularSet:
        """Closed-form singular set: see :class:`SingularSet`."""
        states = set(self.system.states)
        M = self.matrix
        square = M if M.shape[0] == M.shape[1] else M.T * M
        determinant = sp.factor(sp.simplify(square.det(method="berkowitz")))
        numerator, _ = sp.fraction(sp.together(determinant))
        _, pieces = sp.factor_list(numerator)
        rank_drop = tuple(b for b, _ in pieces if b.free_symbols & states)
        undefined = tuple(f for f in denominator_factors(M) if f.free_symbols & states)
        solutions = {}
        for f in (*rank_drop, *undefined):
            involved = sorted(f.free_symbols & states, key=str)
            if len(involved) == 1:
                try:
                    solutions[f] = sp.solveset(f, involved[0], sp.Interval.Lopen(-sp.pi, sp.pi))
                except (NotImplementedError, ValueError):  # pragma: no cover - sympy limits
                    pass
        return SingularSet(determinant, rank_drop, undefined, solutions)

    def rank_at(
        self, q, *, tol: float | None = None, parameters=None, where: str = "Accessibility.rank_at"
    ) -> int:
        """Numeric rank of the distribution at ``q``; see :func:`rank_at`.

        Parameters
        ----------
        q : array_like, shape (n,)
            One configuration.
        tol : float, optional
            Relative singular-value threshold (default :data:`DEFAULT_RANK_TOLERANCE`).
        parameters : mapping, optional
            Parameter overrides.
        where : str, optional
            The caller, for messages.

        Returns
        -------
        int

        Examples
        --------
        >>> from nonholonomic.models import unicycle
        >>> accessibility(unicycle()).rank_at([0.0, 0.0, 0.5])
        3
        """
        system = self.system
        tol = check_tolerance(tol, "tol", where=where, allow_none=True, default=DEFAULT_RANK_TOLERANCE)
        q = check_array(q, "q", where=where, shape=(..., system.n), labels=system.state_names)
        if q.ndim != 1:
            raise ArgumentError(
                where,
                "q",
                f"one configuration of shape ({system.n},) (rank_at takes one configuration)",
                received_text=f"an array of shape {q.shape}",
            )
        q, args = system.numerics.guard(q, parameters, where=where)
        names = system.state_names
        if self._undefined_compiled is not None:
            conditions = [Singularity(f, system.states) for f in self.singular_set.undefined]
            refuse_singular(
                self._undefined_compiled(args)[:, 0],
                conditions,
                system.singular_tolerance,
                owner=system.name,
                what="the brackets are undefined where",
            )
        M = self._all_fields(args)
        if not np.all(np.isfinite(M)):
            raise SingularConfigurationError(
                f"{system.name}: the brackets are not finite at q = {q.tolist()}",
                states=names,
                reason="non-finite bracket",
            )
        return _numeric_rank(M, tol)


def accessibility(system: DriftlessSystem, *, max_length: int | None = None) -> Accessibility:
    """The accessibility filtration Delta_1 ⊂ Delta_2 ⊂ ... (seed eq. (2.9)).

    Delta_1 is spanned by the input fields; Delta_k adds the brackets [g_i, b] of the
    generators with the fields b added at level k - 1.  The construction stops when the
    rank reaches n or stops growing.  Results are cached on the system.

    Parameters
    ----------
    system : DriftlessSystem
    max_length : int, optional
        Longest bracket to try (default ``n``, enough for any growth to show).

    Examples
    --------
    >>> from nonholonomic.models import unicycle, kinematic_car
    >>> acc = accessibility(unicycle())
    >>> acc.growth_vector, acc.degree, acc.labels
    ((2, 3), 2, ('g1', 'g2', '[g1,g2]'))
    >>> accessibility(kinematic_car()).growth_vector
    (2, 3, 4)
    """
    where = "accessibility"
    check_instance(system, "system", where=where, types=DriftlessSystem)
    limit = (
        system.n if max_length is None else check_integer(max_length, "max_length", where=where, minimum=1)
    )
    return system.numerics.derived.get(("accessibility", limit), lambda: _filtration(system, limit))


def _filtration(system: DriftlessSystem, limit: int) -> Accessibility:
    sampler = _Sampler(system)
    states = system.states
    generators = [BracketField(f"g{i + 1}", g, 1, i) for i, g in enumerate(system.fields)]
    basis = list(generators)
    candidates = list(generators)
    values = [sampler.values(b.field) for b in basis]
    rank = _rank(np.stack(values, axis=-1))
    growth = [rank]
    newest = list(generators)
    length = 1
    while rank < system.n and length < limit:
        length += 1
        added: list[BracketField] = []
        for i, g in enumerate(generators):
            for b in newest:
                if b.generator is not None and b.generator <= i:
                    continue  # [g_i, g_j] with j <= i is zero or a repeat up to sign
                field_ = bracket(g.field, b.field, states)
                v = sampler.values(field_)
                if field_.is_zero_matrix or sampler.is_zero(v):
                    continue
                term = BracketField(f"[{g.label},{b.label}]", field_, length)
                candidates.append(term)
                trial = _rank(np.stack([*values, v], axis=-1))
                if trial > rank:
                    basis.append(term)
                    added.append(term)
                    values.append(v)
                    rank = trial
        if not added:
            break
        growth.append(rank)
        newest = added
    return Accessibility(
        system=system,
        growth_vector=tuple(growth),
        rank=rank,
        degree=len(growth),
        basis=tuple(basis),
        candidates=tuple(candidates),
    )


def rank_at(system: DriftlessSystem, q, *, tol: float | None = None, parameters=None) -> int:
    """Rank of the accessibility distribution at the configuration ``q``.

    The rank is that of the matrix of all non-zero brackets computed by :func:`accessibility`
    (generators and brackets up to the degree of nonholonomy), by SVD after scaling each
    non-zero column to unit length: singular values below ``tol * max(1, s_max)`` count as
    zero, ``tol`` defaulting to :data:`DEFAULT_RANK_TOLERANCE` (1e-9).

    Parameters
    ----------
    system : DriftlessSystem
        The system.
    q : array_like, shape (n,)
        One configuration.
    tol : float, optional
        Relative singular-value threshold.
    parameters : mapping, optional
        Parameter overrides.

    Returns
    -------
    int

    Raises
    ------
    SingularConfigurationError
        Where a field or bracket is undefined (within the system's ``singular_tolerance``) or
        not finite; the error names the states and the condition.  Never returns NaN.

    Examples
    --------
    >>> import numpy as np
    >>> from nonholonomic.models import kinematic_car
    >>> rank_at(kinematic_car(), [0.0, 0.0, 0.3, 0.2])
    4
    >>> rank_at(kinematic_car(), [0.0, 0.0, 0.3, np.pi / 2 - 1e-3])  # brackets ~1e9, still rank 4
    4
    >>> rank_at(kinematic_car(), [0.0, 0.0, 0.3, np.pi / 2])
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.SingularConfigurationError: car: ... undefined where cos(phi) = 0; ...
    """
    check_instance(system, "system", where="rank_at", types=DriftlessSystem)
    return accessibility(system).rank_at(q, tol=tol, parameters=parameters, where="rank_at")


@dataclass
class NilpotencyReport:
    """Which left-normed brackets of each length are non-zero.

    Attributes
    ----------
    nonzero : dict of int to tuple of str
        For each length L, the labels of the non-zero brackets [g_i1,[g_i2,...,g_iL]].
    max_length : int
        Longest length examined.
    order : int or None
        The nilpotency order k when every bracket of length k + 1 vanishes (then all longer
        brackets vanish too, so this is conclusive); None when a non-zero bracket exists at
        every length examined.

    Examples
    --------
    >>> from nonholonomic.models import unicycle
    >>> nilpotency(unicycle(), max_length=3).max_length
    3
    """

    nonzero: dict[int, tuple[str, ...]]
    max_length: int
    order: int | None

    @property
    def is_nilpotent(self) -> bool | None:
        """True if nilpotent (proved); None if undecided up to ``max_length``."""
        return True if self.order is not None else None


def nilpotency(system: DriftlessSystem, *, max_length: int = 4) -> NilpotencyReport:
    """Check nilpotency of the Lie algebra generated by the input fields (seed §3.2.1).

    Computes every left-normed bracket up to ``max_length`` and tests it for zero at random
    configurations (values below 1e-10).  Left-normed brackets span all brackets of a given
    length, so the first length at which all vanish proves nilpotency.

    Parameters
    ----------
    system : DriftlessSystem
        The system.
    max_length : int, optional
        Longest bracket examined (default 4).

    Returns
    -------
    NilpotencyReport

    Examples
    --------
    >>> from nonholonomic.models import unicycle
    >>> report = nilpotency(unicycle(), max_length=4)
    >>> report.order is None, report.nonzero[2]
    (True, ('[g1,g2]',))
    """
    check_instance(system, "system", where="nilpotency", types=DriftlessSystem)
    max_length = check_integer(max_length, "max_length", where="nilpotency", minimum=1)
    sampler = _Sampler(system)
    states = system.states
    generators = [BracketField(f"g{i + 1}", g, 1, i) for i, g in enumerate(system.fields)]
    nonzero: dict[int, tuple[str, ...]] = {1: tuple(g.label for g in generators)}
    level = generators
    for length in range(2, max_length + 1):
        new = []
        for i, g in enumerate(generators):
            for b in level:
                if b.generator is not None and b.generator <= i:
                    continue  # [g_i, g_j] with j <= i is zero or a repeat up to sign
                field_ = bracket(g.field, b.field, states, simplify=False)
                if not sampler.is_zero(sampler.values(field_)):
                    new.append(BracketField(f"[{g.label},{b.label}]", field_, length))
        nonzero[length] = tuple(b.label for b in new)
        if not new:
            return NilpotencyReport(nonzero, length, length - 1)
        level = new
    return NilpotencyReport(nonzero, max_length, None)


def is_involutive(system: DriftlessSystem) -> bool:
    """True when every bracket [g_i, g_j] lies in span{g_1..g_m} (generic rank test).

    Static feedback linearization requires an involutive input distribution; a nonholonomic
    system never has one (seed §2.6.5).

    Parameters
    ----------
    system : DriftlessSystem
        The system.

    Returns
    -------
    bool

    Examples
    --------
    >>> from nonholonomic.models import unicycle
    >>> is_involutive(unicycle())
    False
    """
    check_instance(system, "system", where="is_involutive", types=DriftlessSystem)
    acc = accessibility(system, max_length=2)
    return acc.growth_vector[-1] == acc.growth_vector[0]


def kalman_matrix_numeric(A, B) -> np.ndarray:
    """The numeric Kalman matrix [B, AB, ..., A^(n-1) B] (seed eq. (2.12)) via :func:`control.ctrb`.

    The symbolic one is :func:`nonholonomic.analysis.linearization.kalman_matrix`.

    Parameters
    ----------
    A : array_like
        The square state matrix.
    B : array_like
        The input matrix, as many rows as A.

    Returns
    -------
    numpy.ndarray
        Shape ``(n, n m)``: the blocks B, AB, ... side by side.

    Examples
    --------
    >>> import numpy as np
    >>> kalman_matrix_numeric(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]))
    array([[0., 1.],
           [1., 0.]])
    """
    import control

    return _kalman_matrix(A, B, "kalman_matrix_numeric", control)


def _kalman_matrix(A, B, where: str, control=None) -> np.ndarray:
    if control is None:
        import control
    A = check_array(A, "A", where=where, ndim=(0, 1, 2))
    A = np.atleast_2d(A)
    B = check_array(B, "B", where=where, ndim=(1, 2))
    if B.ndim == 1:
        B = B[:, None]
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ArgumentError(where, "A", "a square matrix", received_text=f"an array of shape {A.shape}")
    if B.shape[0] != A.shape[0]:
        raise ArgumentError(
            where, "B", f"a matrix with as many rows as A ({A.shape[0]})", received_text=f"shape {B.shape}"
        )
    with np.errstate(over="ignore", invalid="ignore"):
        K = np.asarray(control.ctrb(A, B), dtype=float)
    return check_finite_result(K, where=where, arguments="A, B")


def kalman_rank(A, B, *, tol: float | None = None) -> int:
    """Rank of the Kalman matrix [B, AB, ..., A^(n-1) B] (seed eq. (2.12)).

    Uses :func:`control.ctrb`; singular values below ``tol * max(1, s_max)`` count as zero
    (``tol`` defaults to :data:`DEFAULT_RANK_TOLERANCE`).

    Parameters
    ----------
    A : array_like
        The square state matrix.
    B : array_like
        The input matrix.
    tol : float, optional
        Relative singular-value threshold.

    Returns
    -------
    int

    Examples
    --------
    >>> import numpy as np
    >>> kalman_rank(np.zeros((3, 3)), np.eye(3)[:, :2])
    2
    """
    where = "kalman_rank"
    tolerance = check_tolerance(tol, "tol", where=where, allow_none=True, default=DEFAULT_RANK_TOLERANCE)
    s = np.linalg.svd(_kalman_matrix(A, B, where), compute_uv=False)
    return int(np.sum(s > tolerance * max(1.0, s[0])))


def ltv_gramian(
    A: Callable[[float], np.ndarray],
    B: Callable[[float], np.ndarray],
    t0: float,
    t1: float,
    *,
    rtol: float = 1e-9,
    atol: float = 1e-12,
    max_evaluations: int = DEFAULT_MAX_EVALUATIONS,
) -> np.ndarray:
    """Controllability Gramian of x' = A(t) x + B(t) u over [t0, t1].

    ``W = integral_{t0}^{t1} Phi(t0, s) B(s) B(s)^T Phi(t0, s)^T ds``, computed by integrating
    ``d/ds Phi(t0, s) = -Phi(t0, s) A(s)`` alongside W.  The LTV system is controllable on the
    window if and only if W is nonsingular (seed §2.6.3).

    Parameters
    ----------
    A, B : callable
        ``t -> A(t)`` of shape (n, n) and ``t -> B(t)`` of shape (n, m) (or (n,)); their values
        are checked (finite, right shape) at every evaluation.
    t0, t1 : float
        The window, ``t1 > t0``.
    rtol, atol : float
        Integrator tolerances (DOP853).
    max_evaluations : int
        Bound on the evaluations of A and B: a window too long or data too stiff to integrate is
        refused after this many (default :data:`DEFAULT_MAX_EVALUATIONS`), never left running.

    Examples
    --------
    >>> import numpy as np
    >>> W = ltv_gramian(lambda t: np.array([[0.0, 1.0], [0.0, 0.0]]),
    ...                 lambda t: np.array([[0.0], [1.0]]), 0.0, 1.0)
    >>> bool(np.linalg.matrix_rank(W) == 2)
    True
    """
    where = "ltv_gramian"
    check_callable(A, "A", where=where, expected="a callable of time returning the (n, n) matrix A(t)")
    check_callable(B, "B", where=where, expected="a callable of time returning the (n, m) matrix B(t)")
    t0 = check_scalar(t0, "t0", where=where)
    t1 = check_scalar(t1, "t1", where=where)
    if not t1 > t0:
        raise ArgumentError(where, "t1", f"later than t0 = {t0:g} (the window must have t1 > t0)", t1)
    rtol = check_tolerance(rtol, "rtol", where=where)
    limit = check_integer(max_evaluations, "max_evaluations", where=where, minimum=1)
    atol = check_tolerance(atol, "atol", where=where)
    A0 = check_returned(A(t0), f"A({t0:g})", where=where, shape=(None, None))
    n = A0.shape[0]
    if A0.shape != (n, n):
        raise ArgumentError(where, f"A({t0:g})", "a square matrix", received_text=f"shape {A0.shape}")
    rhs = _GramianEquations(A, B, n, (t0, t1), limit)
    y0 = np.concatenate([np.eye(n).ravel(), np.zeros(n * n)])
    sol = solve_ivp(rhs, (t0, t1), y0, rtol=rtol, atol=atol, method="DOP853")
    if not sol.success:
        raise ArgumentError(
            where,
            "A, B",
            f"smooth enough to integrate on [{t0:g}, {t1:g}]",
            received_text=f"data on which the integration failed ({sol.message})",
        )
    W = sol.y[n * n :, -1].reshape(n, n)
    return 0.5 * (W + W.T)


class _GramianEquations:
    """``d/ds (Phi(t0, s), W)`` for :func:`ltv_gramian`: A and B checked, their evaluations bounded."""

    where = "ltv_gramian"

    def __init__(self, A: Callable, B: Callable, n: int, window: tuple[float, float], limit: int) -> None:
        self.A, self.B, self.n, self.window, self.limit = A, B, n, window, limit
        self.calls = 0

    def __call__(self, s: float, y: np.ndarray) -> np.ndarray:
        """The right-hand side at s: ``-Psi A(s)`` and ``Psi B B^T Psi^T`` (y holds Psi, then W)."""
        self._count(s)
        n = self.n
        As, Bs = self._matrices(s)
        Psi = y[: n * n].reshape(n, n)
        with np.errstate(over="ignore", invalid="ignore"):
            PB = Psi @ Bs
            out = np.concatenate([(-Psi @ As).ravel(), (PB @ PB.T).ravel()])
        return check_finite_result(out, where=self.where, arguments="A, B")

    def _count(self, s: float) -> None:
        """Refuse data that needs more than ``limit`` evaluations (never left running)."""
        self.calls += 1
        if self.calls > self.limit:
            t0, t1 = self.window
            raise ArgumentError(
                self.where,
                "A, B",
                f"moderate enough to integrate on [{t0:g}, {t1:g}] within {self.limit} evaluations",
                received_text=f"data that stalled the integration at s = {s:.6g}",
                detail="the Gramian equations are too stiff or the window too long; split the window",
            )

    def _matrices(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        """A(s) of shape (n, n) and B(s) as an (n, m) matrix, checked."""
        where, n = self.where, self.n
        As = check_returned(self.A(s), f"A({s:g})", where=where, shape=(n, n))
        Bs = check_returned(self.B(s), f"B({s:g})", where=where)
        if Bs.ndim not in (1, 2) or Bs.shape[0] != n:
            raise ArgumentError(
                where, f"B({s:g})", f"an array of shape ({n}, m) or ({n},)", received_text=f"shape {Bs.shape}"
            )
        return As, Bs.reshape(n, -1)
