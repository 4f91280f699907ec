"""The driftless control system q' = g_1(q) v_1 + ... + g_m(q) v_m (seed eq. (1.1), (2.7)).

:class:`DriftlessSystem` holds the symbolic model (states, input vector fields, optional
Pfaffian constraint matrix, parameters) and compiles, once, the numeric functions every later
stage needs: the right-hand side, the input matrix G(q), the linearization about a reference
and the guard that refuses configurations where the fields are undefined.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from functools import cached_property

import numpy as np
import sympy as sp

from .errors import ArgumentError, ArgumentIndexError, ArgumentTypeError, SingularConfigurationError
from .numeric import CompiledMatrix, compile_matrix
from .symbolic import denominator_factors, is_zero
from .validation import (
    check_array,
    check_finite_result,
    check_integer,
    check_matrix,
    check_parameter_value,
    check_parameters,
    check_rng,
    check_scalar,
    check_tolerance,
)

__all__ = ["DEFAULT_SINGULAR_TOLERANCE", "DriftlessSystem", "Singularity"]

#: Default distance to a singular set below which numeric evaluation is refused: a field is
#: treated as undefined where one of its denominators satisfies ``|d(q)| < 1e-6``.
DEFAULT_SINGULAR_TOLERANCE = 1e-6


class Singularity:
    """A factor ``d(q)`` of a denominator of the model: the model is undefined where ``d = 0``.

    Attributes
    ----------
    expression : sympy.Expr
        The factor d(q), for example ``cos(theta)``.
    states : tuple of str
        The states it depends on.
    description : str
        A sentence naming the condition, for example ``"cos(theta) = 0"``.
    """

    def __init__(self, expression: sp.Expr, states: Sequence[sp.Symbol], description: str = ""):
        self.expression = sp.sympify(expression)
        self.states = tuple(str(s) for s in states if s in self.expression.free_symbols)
        self.description = description or f"{sp.sstr(self.expression)} = 0"

    def __repr__(self) -> str:
        return f"Singularity({self.description!r})"


def _as_column(field, n: int, index: int) -> sp.Matrix:
    name = f"fields[{index}] (g{index + 1})"
    where = "DriftlessSystem"
    column = check_matrix(field, name, where=where, column=True)
    if column.shape == (1, n) and n != 1:
        raise ArgumentError(
            where,
            name,
            f"a column of shape ({n}, 1)",
            received_text=f"a row of shape {column.shape}",
        )
    if column.shape != (n, 1):
        raise ArgumentError(
            where,
            name,
            f"a column of shape ({n}, 1) matching the {n} states",
            received_text=f"shape {column.shape}",
        )
    return column


def _names(values, name: str, *, where: str) -> tuple[str, ...]:
    """A sequence of distinct strings (input names), refusing a bare string."""
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        raise ArgumentTypeError(where, name, "a sequence of strings", values)
    values = tuple(values)
    for i, v in enumerate(values):
        if not isinstance(v, str) or not v:
            raise ArgumentTypeError(where, f"{name}[{i}]", "a non-empty string", v)
    return values


class DriftlessSystem:
    """A driftless control-affine system ``q' = G(q) v`` (seed eq. (2.6)-(2.7)).

    Parameters
    ----------
    states : sequence of sympy.Symbol
        The configuration variables q_1..q_n.
    fields : sequence of column vectors
        The input vector fields g_1..g_m, each convertible to a sympy column of shape (n, 1),
        in the states and parameters only.
    inputs : sequence of str, optional
        Names of the inputs v_1..v_m (default ``"v1"``, ..., ``"vm"``).
    constraints : sympy.Matrix, optional
        The Pfaffian constraint matrix C(q) of shape (k, n) with ``C(q) q' = 0``.  When given,
        ``C(q) G(q) = 0`` is verified symbolically (seed eq. (2.5)).
    parameters : mapping of sympy.Symbol to float, optional
        Physical parameters and their default values (for example the wheelbase).
    name : str, optional
        A short name used in messages.
    singular_tolerance : float, optional
        Numeric evaluation is refused within this distance of the singular set: where a
        denominator factor d(q) of the fields has ``|d(q)| < singular_tolerance``
        (default :data:`DEFAULT_SINGULAR_TOLERANCE` = 1e-6).
    state_ranges : mapping of str to (low, high), optional
        Ranges used to draw random test states (default ``(-pi, pi)`` for every state).
    units : mapping of str to str, optional
        Units of states and inputs by name, for plot labels (for example ``{"x": "m"}``).

    Raises
    ------
    TypeError
        If a state is not a sympy Symbol or a field is not convertible to a matrix.
    ValueError
        If fields have the wrong shape, depend on symbols that are neither states nor
        parameters, are linearly dependent, or violate the constraints.

    Examples
    --------
    The unicycle of seed eq. (2.17):

    >>> import numpy as np, sympy as sp
    >>> x, y, th = sp.symbols("x y theta")
    >>> uni = DriftlessSystem((x, y, th), [[sp.cos(th), sp.sin(th), 0], [0, 0, 1]],
    ...                       inputs=("v", "omega"), name="unicycle")
    >>> uni.G
    Matrix([
    [cos(theta), 0],
    [sin(theta), 0],
    [         0, 1]])
    >>> uni.rhs(np.array([0.0, 0.0, np.pi / 2]), np.array([2.0, 0.5])).round(12)
    array([0. , 2. , 0.5])
    >>> uni.rhs(np.zeros((4, 3)), np.array([1.0, 0.0])).shape
    (4, 3)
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
    ) -> None:
        where = "DriftlessSystem"
        if isinstance(states, (str, bytes, sp.Basic)) or not isinstance(states, Iterable):
            raise ArgumentTypeError(where, "states", "a sequence of sympy Symbols", states)
        states = tuple(states)
        if not states:
            raise ArgumentError(
                where, "states", "a non-empty sequence (a system needs at least one state)", ()
            )
        for i, s in enumerate(states):
            if not isinstance(s, sp.Symbol):
                raise ArgumentTypeError(
                    where, f"states[{i}]", "a sympy Symbol (states must be sympy Symbols)", s
                )
        if len(set(states)) != len(states):
            raise ArgumentError(where, "states", "distinct symbols", states)
        n = len(states)

        if isinstance(fields, sp.MatrixBase):
            raise ArgumentTypeError(
                where, "fields", "a sequence of columns (use from_matrix for G)", received_text="a Matrix"
            )
        if isinstance(fields, (str, bytes)) or not isinstance(fields, Iterable):
            raise ArgumentTypeError(where, "fields", "a sequence of columns", fields)
        columns = tuple(_as_column(f, n, i) for i, f in enumerate(fields))
        if not columns:
            raise ArgumentError(where, "fields", "at least one input vector field", [])
        m = len(columns)

        if parameters is not None and not isinstance(parameters, Mapping):
            raise ArgumentTypeError(where, "parameters", "a mapping of sympy Symbols to numbers", parameters)
        parameters = dict(parameters or {})
        checked: dict[sp.Symbol, float] = {}
        for p, value in parameters.items():
            if not isinstance(p, sp.Symbol):
                raise ArgumentTypeError(where, "parameters", "keyed by sympy Symbols", p)
            checked[p] = check_parameter_value(value, p, f"parameters[{p.name!r}]", where=where)
        parameters = checked
        if set(parameters) & set(states):
            raise ArgumentError(
                where, "parameters", "symbols that are not states", sorted(map(str, parameters))
            )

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

        if inputs is None:
            inputs = tuple(f"v{i + 1}" for i in range(m))
        inputs = _names(inputs, "inputs", where=where)
        if len(inputs) != m:
            raise ArgumentError(where, "inputs", f"{m} input names (one per vector field)", inputs)
        if len(set(inputs)) != m:
            raise ArgumentError(where, "inputs", "distinct input names", inputs)
        if not isinstance(name, str):
            raise ArgumentTypeError(where, "name", "a string", name)

        singular_tolerance = check_tolerance(singular_tolerance, "singular_tolerance", where=where)

        self.states: tuple[sp.Symbol, ...] = states
        self.inputs: tuple[str, ...] = inputs
        self.fields: tuple[sp.Matrix, ...] = columns
        self.parameters: dict[sp.Symbol, float] = parameters
        self.name = name
        self.singular_tolerance = float(singular_tolerance)
        self.state_ranges = self._checked_ranges(state_ranges)

        if units is not None and not isinstance(units, Mapping):
            raise ArgumentTypeError(where, "units", "a mapping of state and input names to strings", units)
        units = dict(units or {})
        unknown = set(units) - set(self.state_names) - set(inputs)
        if unknown:
            raise ArgumentError(
                where,
                "units",
                "keyed by state or input names",
                sorted(map(str, unknown)),
                verb="must be",
                detail="unknown names",
            )
        for key, unit in units.items():
            if not isinstance(unit, str):
                raise ArgumentTypeError(where, f"units[{key!r}]", "a string", unit)
        self.units = {name: units.get(name, "") for name in (*self.state_names, *inputs)}

        self._check_parameters_valid(self.parameters, where=where, name="parameters")
        if m > n:
            raise ArgumentError(
                where,
                "fields",
                f"at most {n} fields ({m} vector fields in {n} states cannot be linearly independent)",
                m,
            )
        self._check_independent()

        self.constraints: sp.Matrix | None = None
        if constraints is not None:
            self.constraints = self._checked_constraints(constraints)

    # ------------------------------------------------------------------ construction helpers
    @classmethod
    def from_matrix(cls, states: Sequence[sp.Symbol], G: sp.Matrix, **kwargs) -> DriftlessSystem:
        """Build a system from its input matrix G (columns are the fields).

        Examples
        --------
        >>> import sympy as sp
        >>> a, b = sp.symbols("a b")
        >>> DriftlessSystem.from_matrix((a, b), sp.Matrix([[1], [a]])).fields
        (Matrix([
        [1],
        [a]]),)
        """
        where = "DriftlessSystem.from_matrix"
        G = check_matrix(G, "G", where=where)
        if isinstance(states, Sequence) and not isinstance(states, str) and G.shape[0] != len(states):
            raise ArgumentError(
                where,
                "G",
                f"a matrix with one row per state ({len(states)})",
                received_text=f"shape {G.shape}",
            )
        return cls(states, [G[:, j] for j in range(G.shape[1])], **kwargs)

    def label(self, name: str) -> str:
        """Axis label for a state or input, with its unit: ``"theta [rad]"``."""
        if not isinstance(name, str) or name not in self.units:
            raise ArgumentError(
                f"{self.name}.label", "name", f"a state or input name ({', '.join(self.units)})", name
            )
        unit = self.units[name]
        return f"{name} [{unit}]" if unit else name

    def _checked_ranges(self, state_ranges) -> dict[str, tuple[float, float]]:
        where = "DriftlessSystem"
        if state_ranges is not None and not isinstance(state_ranges, Mapping):
            raise ArgumentTypeError(
                where, "state_ranges", "a mapping of state names to (low, high)", state_ranges
            )
        ranges = dict(state_ranges or {})
        unknown = set(ranges) - set(self.state_names)
        if unknown:
            raise ArgumentError(
                where,
                "state_ranges",
                f"keyed by state names ({', '.join(self.state_names)})",
                sorted(map(str, unknown)),
                detail="unknown states",
            )
        out = {}
        for s in self.state_names:
            bounds = ranges.get(s, (-np.pi, np.pi))
            label = f"state_ranges[{s!r}]"
            pair = check_array(bounds, label, where=where, shape=(2,))
            if not pair[0] < pair[1]:
                raise ArgumentError(where, label, "a pair (low, high) with low < high", bounds)
            out[s] = (float(pair[0]), float(pair[1]))
        return out

    @cached_property
    def _parameter_factors(self) -> tuple[tuple[sp.Expr, Callable], ...]:
        """Denominator factors of the fields that depend on the parameters only, compiled."""
        factors = []
        for column in self.fields:
            for factor in denominator_factors(column):
                if not (factor.free_symbols & set(self.states)):
                    factors.append((factor, sp.lambdify(tuple(self.parameters), factor, modules="math")))
        return tuple(factors)

    def _check_parameters_valid(self, values: Mapping, *, where: str, name: str) -> None:
        """Refuse parameter values that make a denominator of the fields vanish."""
        if not self._parameter_factors:
            return
        args = [values[p] for p in self.parameters]
        for factor, function in self._parameter_factors:
            try:
                value = float(function(*args))
            except (ZeroDivisionError, OverflowError, ValueError):
                value = float("nan")
            if not (np.isfinite(value) and abs(value) >= self.singular_tolerance):
                shown = ", ".join(f"{p} = {values[p]:g}" for p in self.parameters)
                raise ArgumentError(
                    where,
                    name,
                    "values that keep the fields defined",
                    received_text=shown,
                    detail=f"the parameters make the fields undefined ({factor} = {value:g})",
                )

    def _check_independent(self) -> None:
        points = self.sample_states(np.random.default_rng(12345), 4)
        rank = max(np.linalg.matrix_rank(self.G_numeric(q)) for q in points)
        if rank < self.m:
            raise ValueError(
                f"{self.name}: the {self.m} vector fields are linearly dependent "
                f"(generic rank of G is {rank}); remove the redundant ones"
            )

    def _checked_constraints(self, constraints) -> sp.Matrix:
        where = "DriftlessSystem"
        C = check_matrix(constraints, "constraints", where=where)
        if C.shape[1] != self.n:
            raise ArgumentError(
                where,
                "constraints",
                f"a matrix with one column per state ({self.n})",
                received_text=f"a matrix of shape {C.shape} ({C.shape[1]} columns)",
            )
        stray = C.free_symbols - set(self.states) - set(self.parameters)
        if stray:
            raise ArgumentError(
                where,
                "constraints",
                "an expression in the states and parameters",
                received_text=f"a matrix that depends on unknown symbols {sorted(map(str, stray))}",
            )
        product = C * self.G
        for (i, j), entry in np.ndenumerate(np.array(product, dtype=object)):
            if not is_zero(entry):
                raise ArgumentError(
                    self.name,
                    "fields",
                    "admissible for the constraints (C G = 0)",
                    received_text=f"constraint row {i + 1} is violated by field g{j + 1}: "
                    f"C G = {sp.simplify(entry)} instead of 0",
                )
        return C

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
    def singularities(self) -> tuple[Singularity, ...]:
        """Where the fields are undefined: the state-dependent factors of their denominators."""
        factors = [f for f in denominator_factors(self.G) if f.free_symbols & set(self.states)]
        return tuple(Singularity(f, self.states) for f in factors)

    def linearization_matrices(self) -> tuple[sp.Matrix, sp.Matrix]:
        """Symbolic A(q, v) = d(G(q) v)/dq and B(q) = G(q) (seed eq. (3.18)).

        Examples
        --------
        >>> import sympy as sp
        >>> x, y, th = sp.symbols("x y theta")
        >>> uni = DriftlessSystem((x, y, th), [[sp.cos(th), sp.sin(th), 0], [0, 0, 1]])
        >>> A, B = uni.linearization_matrices()
        >>> A
        Matrix([
        [0, 0, -v1*sin(theta)],
        [0, 0,  v1*cos(theta)],
        [0, 0,              0]])
        """
        return self._A_symbolic, self.G

    @cached_property
    def _A_symbolic(self) -> sp.Matrix:
        return self.vector_field.jacobian(self.states)

    def _repr_latex_(self) -> str:
        qdot = sp.Matrix([sp.Symbol(rf"\dot{{{sp.latex(s)}}}") for s in self.states])
        terms = " + ".join(f"{sp.latex(g)} {sp.latex(v)}" for g, v in zip(self.fields, self.input_symbols))
        return rf"$$ {sp.latex(qdot)} = {terms} $$"

    def __repr__(self) -> str:
        return f"DriftlessSystem(name={self.name!r}, states={self.state_names}, inputs={self.inputs})"

    # ------------------------------------------------------------------ numeric functions
    @cached_property
    def _arguments(self) -> tuple[sp.Symbol, ...]:
        return (*self.states, *self.parameters)

    @cached_property
    def _G_compiled(self) -> CompiledMatrix:
        return compile_matrix(self.G, self._arguments)

    @cached_property
    def _A_compiled(self) -> CompiledMatrix:
        return compile_matrix(self._A_symbolic, (*self.states, *self.input_symbols, *self.parameters))

    @cached_property
    def _singular_compiled(self) -> CompiledMatrix | None:
        if not self.singularities:
            return None
        column = sp.Matrix([s.expression for s in self.singularities])
        return compile_matrix(column, self._arguments)

    def _parameter_values(self, parameters: Mapping | None, where: str | None = None) -> np.ndarray:
        """The parameter vector: defaults updated by ``parameters``, each checked like at construction."""
        if not parameters:
            if parameters is None or isinstance(parameters, Mapping):
                return np.array(list(self.parameters.values()), dtype=float)
        where = where or self.name
        values = check_parameters(parameters, self.parameters, where=where, owner=self.name)
        self._check_parameters_valid(values, where=where, name="parameters")
        return np.array([values[p] for p in self.parameters], dtype=float)

    def parameter_vector(self, parameters: Mapping | None = None, *, where: str | None = None) -> np.ndarray:
        """The values of :attr:`parameters` in order: the defaults updated by ``parameters`` (by symbol or
        name), each checked like at construction.

        Examples
        --------
        >>> from nonholonomic.models import kinematic_car
        >>> kinematic_car(wheelbase=2.0).parameter_vector({"l": 3.0})
        array([3.])
        """
        return self._parameter_values(parameters, where)

    def _checked_array(self, values, size: int, what: str, names: Sequence[str], where: str, name: str):
        """A float array whose last axis has ``size`` finite entries, or an :class:`ArgumentError`."""
        return check_array(values, name, where=where, shape=(..., size), labels=names)

    def _states_array(self, q, where: str | None = None, name: str = "q") -> np.ndarray:
        return self._checked_array(q, self.n, "state", self.state_names, where or self.name, name)

    def _inputs_array(self, v, where: str | None = None, name: str = "v") -> np.ndarray:
        return self._checked_array(v, self.m, "input", self.inputs, where or self.name, name)

    def _with_parameters(
        self, q: np.ndarray, parameters: Mapping | None, where: str | None = None
    ) -> np.ndarray:
        p = self._parameter_values(parameters, where)
        if p.size == 0:
            return q
        return np.concatenate([q, np.broadcast_to(p, (*q.shape[:-1], p.size))], axis=-1)

    def check_configuration(self, q, *, parameters: Mapping | None = None) -> np.ndarray:
        """Validate states (one or a batch) and refuse any within tolerance of a singularity.

        Returns the states as a float array.

        Raises
        ------
        ArgumentError
            If the shape is wrong, a value is not a finite real number, or a parameter override is
            invalid (checked like the values given at construction).
        SingularConfigurationError
            If ``|d(q)| < singular_tolerance`` for a denominator factor d of the fields; the
            message names the condition, the states involved and (for batches) the row.

        Examples
        --------
        >>> import numpy as np, sympy as sp
        >>> x, y, th, ph = sp.symbols("x y theta phi")
        >>> l = sp.Symbol("l", positive=True)
        >>> car = DriftlessSystem((x, y, th, ph),
        ...     [[sp.cos(th), sp.sin(th), sp.tan(ph) / l, 0], [0, 0, 0, 1]],
        ...     parameters={l: 1.0}, name="car")
        >>> car.check_configuration([[0, 0, 0, 0.1], [0, 0, 0, np.pi / 2]])
        Traceback (most recent call last):
        ...
        nonholonomic.errors.SingularConfigurationError: car: ... undefined where cos(phi) = 0; ...
        >>> car.check_configuration([0, 0, 0, 0.1], parameters={"l": 0.0})
        Traceback (most recent call last):
        ...
        nonholonomic.errors.ArgumentError: car.check_configuration: parameters['l'] must be positive ...
        """
        return self._guard(q, parameters, f"{self.name}.check_configuration")[0]

    def _guard(
        self, q, parameters: Mapping | None, where: str, name: str = "q"
    ) -> tuple[np.ndarray, np.ndarray]:
        """Checked states and the states stacked with the parameter values (the compiled arguments)."""
        q = self._states_array(q, where, name)
        args = self._with_parameters(q, parameters, where)
        compiled = self._singular_compiled
        if compiled is None:
            return q, args
        values = compiled(args)[..., 0]
        bad = ~(np.abs(values) >= self.singular_tolerance)  # nan counts as singular
        if np.any(bad):
            index = tuple(int(i) for i in np.argwhere(bad)[0])
            *row, k = index
            sing = self.singularities[k]
            row_index = int(np.ravel_multi_index(row, q.shape[:-1])) if row else None
            where_row = f" in row {row_index}" if row_index is not None else ""
            shown = ", ".join(
                f"{name} = {q[tuple(row)][self.state_names.index(name)]:.10g}" for name in sing.states
            )
            raise SingularConfigurationError(
                f"{self.name}: the vector fields are undefined where {sing.description}; "
                f"here {sp.sstr(sing.expression)} = {values[index]:.3g}{where_row} ({shown}), within "
                f"the tolerance {self.singular_tolerance:g}",
                states=sing.states,
                reason=sing.description,
                row=row_index,
            )
        return q, args

    def G_numeric(self, q, *, parameters: Mapping | None = None) -> np.ndarray:
        """G(q) as an array of shape (..., n, m), refusing singular configurations."""
        where = f"{self.name}.G_numeric"
        _, args = self._guard(q, parameters, where)
        return check_finite_result(self._G_compiled(args), where=where, arguments="q")

    @cached_property
    def _C_compiled(self) -> CompiledMatrix | None:
        return None if self.constraints is None else compile_matrix(self.constraints, self._arguments)

    def constraints_numeric(self, q, *, parameters: Mapping | None = None) -> np.ndarray:
        """C(q) as an array of shape (..., k, n) (one state or a batch).

        Examples
        --------
        >>> from nonholonomic.models import unicycle
        >>> unicycle().constraints_numeric([0.0, 0.0, 0.0]) + 0.0
        array([[ 0., -1.,  0.]])
        """
        where = f"{self.name}.constraints_numeric"
        if self._C_compiled is None:
            raise ValueError(f"{where}: {self.name} was built without constraints")
        q = self._states_array(q, where)
        out = self._C_compiled(self._with_parameters(q, parameters, where))
        return check_finite_result(out, where=where, arguments="q")

    def constraint_violation(self, q, v, *, parameters: Mapping | None = None) -> np.ndarray:
        """``|C(q) q'|`` (max over the constraints) for states and inputs: zero up to round-off."""
        qdot = self._rhs(q, v, parameters, f"{self.name}.constraint_violation")
        C = self.constraints_numeric(q, parameters=parameters)
        with np.errstate(over="ignore", invalid="ignore"):
            out = np.abs(np.einsum("...ij,...j->...i", C, qdot)).max(axis=-1)
        return check_finite_result(out, where=f"{self.name}.constraint_violation", arguments="q, v")

    def evaluate(self, expression, q, *, parameters: Mapping | None = None) -> np.ndarray:
        """Evaluate a symbolic field, bracket or matrix in the states at ``q`` (one or a batch).

        The configuration is checked like :meth:`rhs`; the result has shape ``(..., *shape)``.

        Examples
        --------
        >>> import sympy as sp
        >>> from nonholonomic.models import unicycle
        >>> uni = unicycle()
        >>> th = uni.states[2]
        >>> uni.evaluate(sp.Matrix([sp.sin(th), -sp.cos(th), 0]), [0.0, 0.0, 0.0]) + 0.0
        array([[ 0.],
               [-1.],
               [ 0.]])
        """
        where = f"{self.name}.evaluate"
        matrix = check_matrix(expression, "expression", where=where)
        stray = matrix.free_symbols - set(self._arguments)
        if stray:
            raise ArgumentError(
                where,
                "expression",
                f"an expression in the states and parameters of {self.name}",
                received_text=f"one that depends on {sorted(map(str, stray))}",
            )
        _, args = self._guard(q, parameters, where)
        key = sp.srepr(matrix)
        cache = self.__dict__.setdefault("_evaluate_cache", {})
        if key not in cache:
            cache[key] = compile_matrix(matrix, self._arguments)
        return check_finite_result(cache[key](args), where=where, arguments="q")

    def _rhs(self, q, v, parameters, where: str) -> np.ndarray:
        v = self._inputs_array(v, where)
        _, args = self._guard(q, parameters, where)
        G = self._G_compiled(args)
        try:
            np.broadcast_shapes(G.shape[:-2], v.shape[:-1])
        except ValueError:
            raise ArgumentError(
                where,
                "q, v",
                "batches of matching sizes",
                received_text=f"states of shape {np.shape(q)} and inputs of shape {v.shape}",
            ) from None
        with np.errstate(over="ignore", invalid="ignore"):
            out = np.einsum("...ij,...j->...i", G, v)
        return check_finite_result(out, where=where, arguments="q, v")

    def rhs(self, q, v, *, parameters: Mapping | None = None) -> np.ndarray:
        """The velocity ``q' = G(q) v`` for one state (n,) or a batch (N, n).

        ``v`` has shape (m,) or broadcasts against the batch, for example (N, m).  Parameter
        overrides are checked like the values given at construction.

        Examples
        --------
        >>> import numpy as np, sympy as sp
        >>> x, y, th = sp.symbols("x y theta")
        >>> uni = DriftlessSystem((x, y, th), [[sp.cos(th), sp.sin(th), 0], [0, 0, 1]])
        >>> uni.rhs([0.0, 0.0, 0.0], [1.0, 2.0])
        array([1., 0., 2.])
        >>> uni.rhs([0.0, 0.0, 0.0 + 1e-3j], [1.0, 2.0])
        Traceback (most recent call last):
        ...
        nonholonomic.errors.ArgumentError: system.rhs: q must be numeric (real numbers); got complex ...
        """
        return self._rhs(q, v, parameters, f"{self.name}.rhs")

    def linearize(self, q, v, *, parameters: Mapping | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Numeric A = d(G v)/dq and B = G at a state and input (one or a batch).

        At an equilibrium (v = 0) A vanishes and the linearization is ``dq' = G(q) dv``
        (seed eq. (2.13)); along a moving reference A is the matrix of seed eq. (3.18).

        Examples
        --------
        >>> import numpy as np, sympy as sp
        >>> x, y, th = sp.symbols("x y theta")
        >>> uni = DriftlessSystem((x, y, th), [[sp.cos(th), sp.sin(th), 0], [0, 0, 1]])
        >>> A, B = uni.linearize([0.0, 0.0, 0.0], [1.0, 0.0])
        >>> A + 0.0  # (+ 0.0 turns -0.0 into 0.0)
        array([[0., 0., 0.],
               [0., 0., 1.],
               [0., 0., 0.]])
        """
        where = f"{self.name}.linearize"
        v = self._inputs_array(v, where)
        q, qp = self._guard(q, parameters, where)
        try:
            batch = np.broadcast_shapes(q.shape[:-1], v.shape[:-1])
        except ValueError:
            raise ArgumentError(
                where, "q, v", "batches of matching sizes", received_text=f"shapes {q.shape} and {v.shape}"
            ) from None
        if q.shape[:-1] != batch:
            q = np.broadcast_to(q, (*batch, self.n))
            qp = np.broadcast_to(qp, (*batch, qp.shape[-1]))
        if v.shape[:-1] != batch:
            v = np.broadcast_to(v, (*batch, self.m))
        args = np.concatenate([q, v, qp[..., self.n :]], axis=-1)
        A = check_finite_result(self._A_compiled(args), where=where, arguments="q, v")
        B = check_finite_result(self._G_compiled(qp), where=where, arguments="q")
        return A, B

    def sample_states(self, rng: np.random.Generator, count: int, *, margin: float = 0.05) -> np.ndarray:
        """Draw ``count`` random states from ``state_ranges`` at least ``margin`` from singularities.

        Returns an array of shape ``(count, n)``.

        Raises
        ------
        ArgumentError
            For a negative or non-integer count, a negative or non-finite margin, or a margin so
            large that no state of ``state_ranges`` is that far from the singular set.

        Examples
        --------
        >>> import numpy as np, sympy as sp
        >>> x, th = sp.symbols("x theta")
        >>> s = DriftlessSystem((x, th), [[sp.cos(th), 0], [0, 1]])
        >>> s.sample_states(np.random.default_rng(0), 5).shape
        (5, 2)
        >>> s.sample_states(np.random.default_rng(0), -1)
        Traceback (most recent call last):
        ...
        nonholonomic.errors.ArgumentError: system.sample_states: count must be a non-negative integer; got -1
        """
        where = f"{self.name}.sample_states"
        rng = check_rng(rng, "rng", where=where)
        count = check_integer(count, "count", where=where, minimum=0)
        margin = check_scalar(margin, "margin", where=where, nonnegative=True)
        low = np.array([self.state_ranges[s][0] for s in self.state_names])
        high = np.array([self.state_ranges[s][1] for s in self.state_names])
        kept: list[np.ndarray] = []
        compiled = self._singular_compiled
        for _ in range(1000):
            if len(kept) >= count:
                break
            q = rng.uniform(low, high, size=(max(count, 8), self.n))
            if compiled is not None:
                d = compiled(self._with_parameters(q, None))[..., 0]
                q = q[np.all(np.abs(d) > margin, axis=-1)]
            kept.extend(q)
        else:
            raise ArgumentError(
                where,
                "margin",
                "small enough that states of state_ranges lie that far from the singular set",
                margin,
            )
        return np.array(kept[:count], dtype=float).reshape(count, self.n)

    # ------------------------------------------------------------------ python-control bridge
    def to_nlsys(self, name: str | None = None, *, parameters: Mapping | None = None):
        """The system as a python-control :class:`control.NonlinearIOSystem`.

        States and inputs carry the model's names; the output is the full state.

        Examples
        --------
        >>> import sympy as sp
        >>> x, y, th = sp.symbols("x y theta")
        >>> uni = DriftlessSystem((x, y, th), [[sp.cos(th), sp.sin(th), 0], [0, 0, 1]],
        ...                       inputs=("v", "omega"))
        >>> sys = uni.to_nlsys("unicycle")
        >>> sys.nstates, sys.ninputs, sys.noutputs
        (3, 2, 3)
        >>> sys.dynamics(0.0, [0.0, 0.0, 0.0], [1.0, 0.5])
        array([1. , 0. , 0.5])
        """
        import control

        self._parameter_values(parameters, f"{self.name}.to_nlsys")  # refuse bad values now, not mid-run
        fixed = dict(parameters or {})
        if name is not None and not isinstance(name, str):
            raise ArgumentTypeError(f"{self.name}.to_nlsys", "name", "a string", name)

        def update(t, x, u, params):
            return self.rhs(x, u, parameters=fixed)

        return control.nlsys(
            update,
            None,
            inputs=list(self.inputs),
            states=list(self.state_names),
            outputs=list(self.state_names),
            name=name or self.name,
        )

    def field_function(self, index: int) -> Callable[[np.ndarray], np.ndarray]:
        """A numeric function q -> g_index(q) (0-based index), guarded like :meth:`rhs`."""
        where = f"{self.name}.field_function"
        index = check_integer(index, "index", where=where)
        if not 0 <= index < self.m:
            raise ArgumentIndexError(where, "index", f"a field index in 0..{self.m - 1}", index)

        def g(q, parameters: Mapping | None = None) -> np.ndarray:
            return self.G_numeric(q, parameters=parameters)[..., index]

        return g
