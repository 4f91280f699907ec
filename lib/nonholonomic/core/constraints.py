"""From Pfaffian constraints C(q) q' = 0 to a kinematic model q' = G(q) v (seed §2.4).

The admissible velocities are the right null space of C(q); any basis of it, taken as columns
of G, gives a driftless model whose inputs are "pseudo-velocities" (seed eqs. (2.4)-(2.7)).
:func:`null_space_basis` computes a basis free of denominators; :func:`from_constraints` builds
the model, either with that basis or with a basis the caller prefers (for example one whose
inputs are physical velocities), which it then verifies.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import sympy as sp

from .errors import ArgumentError, ArgumentTypeError
from .numeric import compile_matrix
from .symbolic import is_zero, to_sin_cos, trig_reduce
from .system import DriftlessSystem
from .validation import check_keywords, check_matrix, check_parameter_mapping, check_symbol_sequence

__all__ = [
    "constraint_residual",
    "from_constraints",
    "input_change",
    "null_space_basis",
]


def _generic_rank(matrix: sp.Matrix, symbols: Sequence[sp.Symbol], parameters: Mapping) -> int:
    """Rank of a symbolic matrix at random points (probability-one generic rank)."""
    free = [s for s in symbols if s not in parameters]
    f = compile_matrix(matrix.subs(parameters), free)
    rng = np.random.default_rng(2024)
    points = rng.uniform(-1.4, 1.4, size=(6, len(free)))
    ranks = [np.linalg.matrix_rank(_scaled(M)) for M in f(points) if np.all(np.isfinite(M))]
    return max(ranks) if ranks else 0


def _scaled(M: np.ndarray) -> np.ndarray:
    """Rows, then columns, scaled to unit length (zeros kept): same rank, no entry hides the others."""
    for axis in (1, 0):
        for norms in (np.abs(M).max(axis=axis, keepdims=True), None):  # max first: no overflow in the norm
            norms = np.linalg.norm(M, axis=axis, keepdims=True) if norms is None else norms
            M = np.divide(M, norms, out=np.zeros_like(M), where=norms > 0)
    return M


def _clear_denominators(vector: sp.Matrix) -> sp.Matrix:
    """Scale a column by the lcm of its denominators and cancel common factors."""
    entries = [sp.together(to_sin_cos(sp.simplify(e))) for e in vector]
    dens = [sp.fraction(e)[1] for e in entries]
    scale = sp.lcm(dens) if len(dens) > 1 else dens[0]
    scaled = [sp.simplify(sp.cancel(e * scale)) for e in entries]
    nonzero = [e for e in scaled if e != 0]
    if len(nonzero) > 1:
        common = sp.gcd(nonzero)
        if common.free_symbols or common not in (0, 1):
            scaled = [sp.simplify(e / common) for e in scaled]
    # a deterministic sign: first non-zero entry with a positive leading coefficient
    first = next((e for e in scaled if e != 0), None)
    if first is not None:
        at_generic_point = first.subs({s: sp.Rational(3, 10) for s in first.free_symbols})
        if float(at_generic_point) < 0:
            scaled = [-e for e in scaled]
    return sp.Matrix(scaled)


def null_space_basis(C: sp.Matrix, states: Sequence[sp.Symbol] | None = None) -> list[sp.Matrix]:
    """A basis of the right null space of C(q) with the denominators cleared.

    Each basis vector is scaled so that it has no denominators (it stays defined wherever C
    is), which also means it may vanish where C loses rank.

    Parameters
    ----------
    C : sympy.Matrix
        Constraint matrix of shape (k, n).
    states : sequence of sympy.Symbol, optional
        Only used to check the number of columns.

    Examples
    --------
    The unicycle constraint ``x' sin(theta) - y' cos(theta) = 0`` (seed eq. (2.16)):

    >>> import sympy as sp
    >>> th = sp.Symbol("theta")
    >>> [v.T for v in null_space_basis(sp.Matrix([[sp.sin(th), -sp.cos(th), 0]]))]
    [Matrix([[cos(theta), sin(theta), 0]]), Matrix([[0, 0, 1]])]
    """
    where = "null_space_basis"
    n = None if states is None else len(_states(states, where))
    C = check_matrix(C, "C", where=where, shape=(None, n), shape_meaning=f"one column per state ({n})")
    return [_clear_denominators(v) for v in C.nullspace(simplify=True)]


def _states(states, where: str) -> tuple[sp.Symbol, ...]:
    return check_symbol_sequence(states, "states", where=where)


def _parameters(parameters, where: str) -> dict:
    return check_parameter_mapping(parameters, "parameters", where=where)


def constraint_residual(C: sp.Matrix, G: sp.Matrix) -> sp.Matrix:
    """``C(q) G(q)`` simplified entry by entry: the zero matrix for an admissible basis.

    Parameters
    ----------
    C : sympy.Matrix
        The k x n constraint matrix of ``C(q) q' = 0``.
    G : sympy.Matrix
        An n x m matrix whose columns are candidate input fields.

    Returns
    -------
    sympy.Matrix
        The k x m product ``C G``, each entry simplified (exactly 0 where it vanishes identically).

    Raises
    ------
    ArgumentError
        If ``G`` does not have as many rows as ``C`` has columns.

    Examples
    --------
    The unicycle's fields satisfy its rolling constraint; a sideways field does not:

    >>> import sympy as sp
    >>> th = sp.Symbol("theta")
    >>> C = sp.Matrix([[sp.sin(th), -sp.cos(th), 0]])
    >>> constraint_residual(C, sp.Matrix([[sp.cos(th), 0], [sp.sin(th), 0], [0, 1]]))
    Matrix([[0, 0]])
    >>> constraint_residual(C, sp.Matrix([-sp.sin(th), sp.cos(th), 0]))
    Matrix([[-1]])
    """
    where = "constraint_residual"
    C = check_matrix(C, "C", where=where)
    n = C.shape[1]
    G = check_matrix(
        G, "G", where=where, shape=(n, None), shape_meaning=f"as many rows as C has columns ({n})"
    )
    return (C * G).applyfunc(lambda e: 0 if is_zero(e) else sp.simplify(e))


def from_constraints(
    C: sp.Matrix,
    states: Sequence[sp.Symbol],
    *,
    basis: Sequence | None = None,
    inputs: Sequence[str] | None = None,
    parameters: Mapping[sp.Symbol, float] | None = None,
    name: str = "system",
    **kwargs,
) -> DriftlessSystem:
    """Build the kinematic model of a system with Pfaffian constraints ``C(q) q' = 0``.

    Parameters
    ----------
    C : sympy.Matrix
        The k x n constraint matrix; its rows must be independent (rank k).
    states : sequence of sympy.Symbol
        The n configuration variables.
    basis : sequence of columns, optional
        The input vector fields to use.  There must be exactly n - k of them, independent,
        with ``C G = 0``; this is checked.  If omitted, :func:`null_space_basis` is used.
    inputs, parameters, name, **kwargs
        Passed to :class:`~nonholonomic.core.system.DriftlessSystem`.

    Raises
    ------
    ValueError
        If the constraints are dependent (C rank-deficient), if the given basis does not
        have n - k columns (so that C stacked on the basis is not square) or is dependent,
        or if it violates the constraints.

    Examples
    --------
    >>> import sympy as sp
    >>> x, y, th = sp.symbols("x y theta")
    >>> uni = from_constraints(sp.Matrix([[sp.sin(th), -sp.cos(th), 0]]), (x, y, th),
    ...                        inputs=("v", "omega"), name="unicycle")
    >>> uni.G.T  # the fields, one per row
    Matrix([
    [cos(theta), sin(theta), 0],
    [         0,          0, 1]])
    >>> from_constraints(sp.Matrix([[sp.sin(th), -sp.cos(th), 0]]), (x, y, th),
    ...                  basis=[[1, 0, 0], [0, 0, 1]])
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: system: fields must be admissible ...; got constraint row 1 ...
    """
    where = "from_constraints"
    given = ("states", "fields", "inputs", "constraints", "parameters", "name")
    kwargs = check_keywords(kwargs, DriftlessSystem, where=where, exclude=given)
    C = check_matrix(C, "C", where=where)
    states = _states(states, where)
    params = _checked_constraints(C, states, parameters, where)
    columns = null_space_basis(C, states) if basis is None else _given_basis(basis, C, states, params, where)
    return DriftlessSystem(
        states, columns, inputs=inputs, constraints=C, parameters=params, name=name, **kwargs
    )


def _checked_constraints(C: sp.Matrix, states: tuple, parameters, where: str) -> dict:
    """The checked parameters, once C has one column per state, entries in them and independent rows."""
    n, k = len(states), C.shape[0]
    if C.shape[1] != n:
        raise ArgumentError(
            where,
            "C",
            f"a matrix with one column per state ({n})",
            received_text=f"shape {C.shape}: C has {C.shape[1]} columns but there are {n} states",
        )
    params = _parameters(parameters, where)
    stray = C.free_symbols - set(states) - set(params)
    if stray:
        raise ArgumentError(
            where,
            "C",
            "an expression in the states and parameters",
            received_text=f"a matrix that depends on {sorted(map(str, stray))}",
        )
    rank = _generic_rank(C, (*states, *params), params)
    if rank < k:
        raise ArgumentError(
            where,
            "C",
            "a matrix of independent rows",
            received_text=f"{k} constraints of generic rank {rank}",
            detail="the constraints are dependent; remove the redundant rows",
        )
    return params


def _given_basis(basis, C: sp.Matrix, states: tuple, params: dict, where: str) -> list[sp.Matrix]:
    """The user's basis as columns: n - k of them, independent (admissibility is checked by the system)."""
    n, k = len(states), C.shape[0]
    if isinstance(basis, (str, bytes, sp.MatrixBase)) or not isinstance(basis, Sequence):
        raise ArgumentTypeError(where, "basis", "a sequence of columns", basis)
    columns = [check_matrix(b, f"basis[{i}]", where=where, shape=(n, 1)) for i, b in enumerate(basis)]
    if len(columns) != n - k:
        raise ArgumentError(
            where,
            "basis",
            f"{n - k} columns ({k} independent constraints on {n} states leave "
            f"{n - k} admissible directions)",
            received_text=f"{len(columns)} columns, so [C; basis^T] is not square",
        )
    if columns and _generic_rank(sp.Matrix.hstack(*columns), (*states, *params), params) < n - k:
        raise ArgumentError(
            where,
            "basis",
            "independent columns",
            received_text="a rank-deficient basis (dependent columns)",
        )
    return columns


def input_change(G_from: sp.Matrix, G_to: sp.Matrix) -> sp.Matrix:
    """The matrix T(q) with ``G_to = G_from T``: how two bases of one distribution differ.

    Inputs transform as ``v_from = T v_to``.

    Parameters
    ----------
    G_from : sympy.Matrix
        An n x m matrix of independent columns (the basis the inputs are changed from).
    G_to : sympy.Matrix
        An n x m' matrix whose columns lie in the span of the columns of ``G_from``.

    Returns
    -------
    sympy.Matrix
        The m x m' matrix ``T(q)``, simplified.

    Raises
    ------
    ArgumentError
        (a ``ValueError``) if ``G_from`` has dependent columns, if the row counts differ, or if the
        columns of ``G_to`` do not lie in the span of those of ``G_from``.

    Examples
    --------
    >>> import sympy as sp
    >>> th = sp.Symbol("theta")
    >>> G1 = sp.Matrix([[sp.cos(th), 0], [sp.sin(th), 0], [0, 1]])
    >>> input_change(G1, 2 * G1)
    Matrix([
    [2, 0],
    [0, 2]])
    """
    where = "input_change"
    G_from = check_matrix(G_from, "G_from", where=where)
    n = G_from.shape[0]
    G_to = check_matrix(
        G_to, "G_to", where=where, shape=(n, None), shape_meaning=f"as many rows as G_from ({n})"
    )
    gram = (G_from.T * G_from).applyfunc(sp.simplify)
    if is_zero(gram.det()):
        raise ArgumentError(
            where, "G_from", "a matrix of independent columns", received_text="dependent columns"
        )
    T = (gram.inv() * G_from.T * G_to).applyfunc(lambda e: sp.trigsimp(sp.simplify(trig_reduce(e))))
    residual = G_from * T - G_to
    if not all(is_zero(e) for e in residual):
        raise ArgumentError(
            where,
            "G_to",
            "a matrix whose columns lie in the span of the columns of G_from",
            received_text="columns outside that span",
        )
    return T
