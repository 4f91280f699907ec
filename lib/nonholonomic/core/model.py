"""The symbolic model of a driftless system: states, input fields, constraints, parameters (immutable).

:class:`SymbolicModel` checks its arguments once and never changes afterwards; everything numeric
(compiled functions and their caches) lives in :class:`~nonholonomic.core.numerics.CompiledNumerics`, which is
built from a model, and :class:`~nonholonomic.core.system.DriftlessSystem` puts the two together.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from functools import cached_property
from types import MappingProxyType

import numpy as np
import sympy as sp

from .errors import ArgumentError, ArgumentTypeError
from .singularity import DEFAULT_SINGULAR_TOLERANCE, Singularity
from .symbolic import denominator_factors, is_zero
from .validation import (
    check_array,
    check_matrix,
    check_name_sequence,
    check_parameter_mapping,
    check_symbol_sequence,
    check_tolerance,
)

__all__ = ["SymbolicModel"]


def _column(field, n: int, index: int, where: str) -> sp.Matrix:
    name = f"fields[{index}] (g{index + 1})"
    column = check_matrix(field, name, where=where, column=True)
    if column.shape == (1, n) and n != 1:
        raise ArgumentError(
            where, name, f"a column of shape ({n}, 1)", received_text=f"a row of shape {column.shape}"
        )
    if column.shape != (n, 1):
        raise ArgumentError(
            where,
            name,
            f"a column of shape ({n}, 1) matching the {n} states",
            received_text=f"shape {column.shape}",
        )
    return column


def _fields(fields, states: tuple[sp.Symbol, ...], parameters, where: str) -> tuple[sp.Matrix, ...]:
    if isinstance(fields, sp.MatrixBase):
        raise ArgumentTypeError(
            where, "fields", "a sequence of columns (use from_matrix for G)", received_text="a Matrix"
        )
    if isinstance(fields, (str, bytes)) or not isinstance(fields, Iterable):
        raise ArgumentTypeError(where, "fields", "a sequence of columns", fields)
    columns = tuple(_column(f, len(states), i, where) for i, f in enumerate(fields))
    if not columns:
        raise ArgumentError(where, "fields", "at least one input vector field", [])
    allowed = set(states) | set(parameters)
    for i, column in enumerate(columns):
        stray = column.free_symbols - allowed
        if stray:
            names = ", ".join(sorted(map(str, stray)))
            raise ArgumentError(
                where,
                f"fields[{i}] (g{i + 1})",
                f"an expression in the states and parameters only; it depends on {names}, which are "
                f"neither states ({', '.join(map(str, states))}) nor parameters",
                received_text="",
                verb="must be",
            )
    if len(columns) > len(states):
        raise ArgumentError(
            where,
            "fields",
            f"at most {len(states)} fields ({len(columns)} vector fields in {len(states)} states cannot be "
            "linearly independent)",
            len(columns),
        )
    return columns


def _ranges(state_ranges, names: tuple[str, ...], where: str) -> dict[str, tuple[float, float]]:
    if state_ranges is not None and not isinstance(state_ranges, Mapping):
        raise ArgumentTypeError(
            where, "state_ranges", "a mapping of state names to (low, high)", state_ranges
        )
    ranges = dict(state_ranges or {})
    unknown = set(ranges) - set(names)
    if unknown:
        raise ArgumentError(
            where,
            "state_ranges",
            f"keyed by state names ({', '.join(names)})",
            sorted(map(str, unknown)),
            detail="unknown states",
        )
    out = {}
    for s in names:
        bounds = ranges.get(s, (-np.pi, np.pi))
        label = f"state_ranges[{s!r}]"
        pair = check_array(bounds, label, where=where, shape=(2,))
        if not pair[0] < pair[1]:
            raise ArgumentError(where, label, "a pair (low, high) with low < high", bounds)
        out[s] = (float(pair[0]), float(pair[1]))
    return out


def _units(units, names: tuple[str, ...], where: str) -> dict[str, str]:
    if units is not None and not isinstance(units, Mapping):
        raise ArgumentTypeError(where, "units", "a mapping of state and input names to strings", units)
    units = dict(units or {})
    unknown = set(units) - set(names)
    if unknown:
        raise ArgumentError(
            where, "units", "keyed by state or input names", sorted(map(str, unknown)),
            verb="must be", detail="unknown names",
        )  # fmt: skip
    for key, unit in units.items():
        if not isinstance(unit, str):
            raise ArgumentTypeError(where, f"units[{key!r}]", "a string", unit)
    return {name: units.get(name, "") for name in names}


def _constraints(constraints, model: SymbolicModel, where: str) -> sp.Matrix:
    C = check_matrix(constraints, "constraints", where=where)
    if C.shape[1] != model.n:
        raise ArgumentError(
            where,
            "constraints",
            f"a matrix with one column per state ({model.n})",
            received_text=f"a matrix of shape {C.shape} ({C.shape[1]} columns)",
        )
    stray = C.free_symbols - set(model.arguments)
    if stray:
        raise ArgumentError(
            where,
            "constraints",
            "an expression in the states and parameters",
            received_text=f"a matrix that depends on unknown symbols {sorted(map(str, stray))}",
        )
    product = C * model.G
    for (i, j), entry in np.ndenumerate(np.array(product, dtype=object)):
        if not is_zero(entry):
            raise ArgumentError(
                model.name,
                "fields",
                "admissible for the constraints (C G = 0)",
                received_text=f"constraint row {i + 1} is violated by field g{j + 1}: "
                f"C G = {sp.simplify(entry)} instead of 0",
            )
    return C


class SymbolicModel:
    """The symbolic data of ``q' = g_1(q) v_1 + ... + g_m(q) v_m``, checked once and immutable.

    Parameters
    ----------
    states : sequence of sympy.Symbol
        The configuration variables q_1..q_n.
    fields : sequence of column vectors
        The input vector fields g_1..g_m, in the states and parameters only.
    inputs : sequence of str, optional
        Names of the inputs (default ``"v1"``, ..., ``"vm"``).
    constraints : sympy.Matrix, optional
        The Pfaffian constraint matrix C(q); ``C(q) G(q) = 0`` is verified symbolically.
    parameters : mapping of sympy.Symbol to float, optional
        Physical parameters and their default values.
    name : str, optional
        A short name used in messages.
    singular_tolerance : float, optional
        Distance to the singular set below which numeric evaluation is refused.
    state_ranges : mapping of str to (low, high), optional
        Ranges for random test states (default ``(-pi, pi)``).
    units : mapping of str to str, optional
        Units of states and inputs by name.
    where : str, optional
        The name of the caller for error messages (default ``"DriftlessSystem"``).

    Examples
    --------
    >>> import sympy as sp
    >>> x, y, th = sp.symbols("x y theta")
    >>> model = SymbolicModel((x, y, th), [[sp.cos(th), sp.sin(th), 0], [0, 0, 1]])
    >>> model.n, model.m, model.inputs, model.singularities
    (3, 2, ('v1', 'v2'), ())
    >>> model.name = "other"
    Traceback (most recent call last):
    ...
    AttributeError: SymbolicModel is immutable: name cannot be set
    """

    def __init__(
        self,
        states: Sequence[sp.Symbol],
        fields: Iterable,
        *,
        inputs: Sequence[str] | None = None,
        constraints: sp.Matrix | None = None,
        parameters: Mapping[sp.Symbol, float] | None = None,
        name: str = "system",
        singular_tolerance: float = DEFAULT_SINGULAR_TOLERANCE,
        state_ranges: Mapping[str, tuple[float, float]] | None = None,
        units: Mapping[str, str] | None = None,
        where: str = "DriftlessSystem",
    ) -> None:
        set_ = object.__setattr__
        states = check_symbol_sequence(states, "states", where=where, nonempty=True, distinct=True)
        parameters = check_parameter_mapping(parameters, "parameters", where=where)
        if set(parameters) & set(states):
            raise ArgumentError(
                where, "parameters", "symbols that are not states", sorted(map(str, parameters))
            )
        columns = _fields(fields, states, parameters, where)
        m = len(columns)
        if inputs is None:
            inputs = tuple(f"v{i + 1}" for i in range(m))
        inputs = check_name_sequence(inputs, "inputs", where=where)
        if len(inputs) != m:
            raise ArgumentError(where, "inputs", f"{m} input names (one per vector field)", inputs)
        if len(set(inputs)) != m:
            raise ArgumentError(where, "inputs", "distinct input names", inputs)
        if not isinstance(name, str):
            raise ArgumentTypeError(where, "name", "a string", name)
        set_(self, "states", states)
        set_(self, "inputs", inputs)
        set_(self, "fields", columns)
        set_(self, "parameters", MappingProxyType(parameters))
        set_(self, "name", name)
        set_(
            self,
            "singular_tolerance",
            float(check_tolerance(singular_tolerance, "singular_tolerance", where=where)),
        )
        set_(self, "state_ranges", MappingProxyType(_ranges(state_ranges, self.state_names, where)))
        set_(self, "units", MappingProxyType(_units(units, (*self.state_names, *inputs), where)))
        set_(self, "constraints", None if constraints is None else _constraints(constraints, self, where))

    def __setattr__(self, name: str, value) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable: {name} cannot be set")

    # ------------------------------------------------------------------ symbolic views
    @property
    def n(self) -> int:
        """Number of states."""
        return len(self.states)

    @property
    def m(self) -> int:
        """Number of inputs (vector fields)."""
        return len(self.fields)

    @cached_property
    def state_names(self) -> tuple[str, ...]:
        """The states as strings, in order."""
        return tuple(str(s) for s in self.states)

    @property
    def field_names(self) -> tuple[str, ...]:
        """Labels of the input vector fields: ``("g1", ..., "gm")``."""
        return tuple(f"g{i + 1}" for i in range(self.m))

    @cached_property
    def arguments(self) -> tuple[sp.Symbol, ...]:
        """The symbols of every compiled function: the states, then the parameters."""
        return (*self.states, *self.parameters)

    @cached_property
    def G(self) -> sp.Matrix:
        """The n x m input matrix whose columns are the vector fields."""
        return sp.Matrix.hstack(*self.fields)

    @cached_property
    def input_symbols(self) -> tuple[sp.Symbol, ...]:
        """Real symbols standing for the inputs (used in the linearization)."""
        return tuple(sp.Symbol(u, real=True) for u in self.inputs)

    @cached_property
    def vector_field(self) -> sp.Matrix:
        """The right-hand side ``G(q) v`` as a symbolic column in the input symbols."""
        return self.G * sp.Matrix(self.input_symbols)

    @cached_property
    def state_jacobian(self) -> sp.Matrix:
        """``A(q, v) = d(G(q) v)/dq`` (seed eq. (3.18)), in the states, input symbols and parameters."""
        return self.vector_field.jacobian(self.states)

    @cached_property
    def singularities(self) -> tuple[Singularity, ...]:
        """Where the fields are undefined: the state-dependent factors of their denominators."""
        factors = [f for f in denominator_factors(self.G) if f.free_symbols & set(self.states)]
        return tuple(Singularity(f, self.states) for f in factors)

    @cached_property
    def parameter_factors(self) -> tuple[sp.Expr, ...]:
        """Denominator factors of the fields in the parameters only (their values must keep them from 0)."""
        factors = []
        for column in self.fields:
            factors += [f for f in denominator_factors(column) if not (f.free_symbols & set(self.states))]
        return tuple(factors)

    def __repr__(self) -> str:
        return f"SymbolicModel(name={self.name!r}, states={self.state_names}, inputs={self.inputs})"
