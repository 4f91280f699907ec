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

from .errors import SingularConfigurationError
from .numeric import CompiledMatrix, compile_matrix
from .symbolic import denominator_factors, is_zero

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
    try:
        column = sp.Matrix(field)
    except (TypeError, ValueError, sp.SympifyError) as exc:
        raise TypeError(f"field g{index + 1} cannot be converted to a sympy Matrix: {exc}") from exc
    if column.shape == (1, n) and n != 1:
        raise ValueError(
            f"field g{index + 1} is a row of shape {column.shape}; give a column of shape ({n}, 1)"
        )
    if column.shape != (n, 1):
        raise ValueError(
            f"field g{index + 1} has shape {column.shape}; every field must be a column of "
            f"shape ({n}, 1) matching the {n} states"
        )
    return column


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
        states = tuple(states)
        if not states:
            raise ValueError("a system needs at least one state")
        for s in states:
            if not isinstance(s, sp.Symbol):
                raise TypeError(f"states must be sympy Symbols; got {s!r} of type {type(s).__name__}")
        if len(set(states)) != len(states):
            raise ValueError(f"states must be distinct; got {states}")
        n = len(states)

        if isinstance(fields, sp.MatrixBase):
            raise TypeError("give the fields as a sequence of columns; use from_matrix for G")
        columns = tuple(_as_column(f, n, i) for i, f in enumerate(fields))
        if not columns:
            raise ValueError("a system needs at least one input vector field")
        m = len(columns)

        parameters = dict(parameters or {})
        for p, value in parameters.items():
            if not isinstance(p, sp.Symbol):
                raise TypeError(f"parameter keys must be sympy Symbols; got {p!r}")
            if not np.isfinite(float(value)):
                raise ValueError(f"parameter {p} has a non-finite default value {value!r}")
        if set(parameters) & set(states):
            raise ValueError("a symbol cannot be both a state and a parameter")

        allowed = set(states) | set(parameters)
        for i, column in enumerate(columns):
            stray = column.free_symbols - allowed
            if stray:
                names = ", ".join(sorted(map(str, stray)))
                raise ValueError(
                    f"field g{i + 1} depends on {names}, which are neither states "
                    f"({', '.join(map(str, states))}) nor parameters"
                )

        if inputs is None:
            inputs = tuple(f"v{i + 1}" for i in range(m))
        inputs = tuple(str(u) for u in inputs)
        if len(inputs) != m:
            raise ValueError(f"{len(inputs)} input names given for {m} vector fields")
        if len(set(inputs)) != m:
            raise ValueError(f"input names must be distinct; got {inputs}")

        if not (np.isfinite(singular_tolerance) and singular_tolerance > 0):
            raise ValueError("singular_tolerance must be a positive finite number")

        self.states: tuple[sp.Symbol, ...] = states
        self.inputs: tuple[str, ...] = inputs
        self.fields: tuple[sp.Matrix, ...] = columns
        self.parameters: dict[sp.Symbol, float] = {p: float(v) for p, v in parameters.items()}
        self.name = name
        self.singular_tolerance = float(singular_tolerance)
        ranges = dict(state_ranges or {})
        unknown = set(ranges) - {str(s) for s in states}
        if unknown:
            raise ValueError(f"state_ranges names unknown states {sorted(unknown)}")
        self.state_ranges = {str(s): tuple(ranges.get(str(s), (-np.pi, np.pi))) for s in states}

        units = dict(units or {})
        unknown = set(units) - set(self.state_names) - set(inputs)
        if unknown:
            raise ValueError(f"units name unknown states or inputs {sorted(unknown)}")
        self.units = {name: units.get(name, "") for name in (*self.state_names, *inputs)}

        self._check_parameters_valid()
        if m > n:
            raise ValueError(f"{m} vector fields in {n} states cannot be linearly independent")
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
        G = sp.Matrix(G)
        return cls(states, [G[:, j] for j in range(G.shape[1])], **kwargs)

    def label(self, name: str) -> str:
        """Axis label for a state or input, with its unit: ``"theta [rad]"``."""
        unit = self.units[name]
        return f"{name} [{unit}]" if unit else name

    def _check_parameters_valid(self) -> None:
        for column in self.fields:
            for factor in denominator_factors(column):
                if not (factor.free_symbols & set(self.states)):
                    value = float(factor.subs(self.parameters))
                    if abs(value) < self.singular_tolerance:
                        raise ValueError(
                            f"{self.name}: the parameters make the fields undefined ({factor} = {value:g})"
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
        C = sp.Matrix(constraints)
        if C.shape[1] != self.n:
            raise ValueError(
                f"the constraint matrix has {C.shape[1]} columns; it must have one per state ({self.n})"
            )
        stray = C.free_symbols - set(self.states) - set(self.parameters)
        if stray:
            raise ValueError(f"the constraint matrix depends on unknown symbols {sorted(map(str, stray))}")
        product = C * self.G
        for (i, j), entry in np.ndenumerate(np.array(product, dtype=object)):
            if not is_zero(entry):
                raise ValueError(
                    f"{self.name}: constraint row {i + 1} is violated by field g{j + 1}: "
                    f"C G = {sp.simplify(entry)} instead of 0"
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

    @property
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

    def _parameter_values(self, parameters: Mapping | None) -> np.ndarray:
        values = dict(self.parameters)
        for key, value in (parameters or {}).items():
            symbol = key if isinstance(key, sp.Symbol) else sp.Symbol(str(key))
            match = [p for p in self.parameters if p == symbol or str(p) == str(key)]
            if not match:
                raise ValueError(f"{self.name} has no parameter {key!r}")
            values[match[0]] = float(value)
        return np.array([values[p] for p in self.parameters], dtype=float)

    def _checked_array(self, values, size: int, what: str, names: Sequence[str]) -> np.ndarray:
        """A float array whose last axis has ``size`` finite entries, or a clear ValueError."""
        values = np.asarray(values, dtype=float)
        if values.ndim == 0 or values.shape[-1] != size:
            raise ValueError(
                f"{self.name}: {'an' if what[0] in 'aeiou' else 'a'} {what} has {size} entries "
                f"({', '.join(names)}); got an array of shape {values.shape}"
            )
        if not np.all(np.isfinite(values)):
            bad = np.argwhere(~np.isfinite(values))[0]
            raise ValueError(f"{self.name}: the {what} contains a non-finite value at index {tuple(bad)}")
        return values

    def _states_array(self, q) -> np.ndarray:
        return self._checked_array(q, self.n, "state", self.state_names)

    def _inputs_array(self, v) -> np.ndarray:
        return self._checked_array(v, self.m, "input", self.inputs)

    def _with_parameters(self, q: np.ndarray, parameters: Mapping | None) -> np.ndarray:
        p = self._parameter_values(parameters)
        if p.size == 0:
            return q
        return np.concatenate([q, np.broadcast_to(p, (*q.shape[:-1], p.size))], axis=-1)

    def check_configuration(self, q, *, parameters: Mapping | None = None) -> np.ndarray:
        """Validate states (one or a batch) and refuse any within tolerance of a singularity.

        Returns the states as a float array.

        Raises
        ------
        ValueError
            If the shape is wrong or a value is not finite.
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
        """
        q = self._states_array(q)
        compiled = self._singular_compiled
        if compiled is None:
            return q
        values = compiled(self._with_parameters(q, parameters))[..., 0]
        bad = np.abs(values) < self.singular_tolerance
        if np.any(bad):
            index = tuple(np.argwhere(bad)[0])
            *row, k = index
            sing = self.singularities[k]
            row_index = int(np.ravel_multi_index(row, q.shape[:-1])) if row else None
            where = f" in row {row_index}" if row_index is not None else ""
            shown = ", ".join(
                f"{name} = {q[tuple(row)][self.state_names.index(name)]:.10g}" for name in sing.states
            )
            raise SingularConfigurationError(
                f"{self.name}: the vector fields are undefined where {sing.description}; "
                f"here {sp.sstr(sing.expression)} = {values[index]:.3g}{where} ({shown}), within "
                f"the tolerance {self.singular_tolerance:g}",
                states=sing.states,
                reason=sing.description,
                row=row_index,
            )
        return q

    def G_numeric(self, q, *, parameters: Mapping | None = None) -> np.ndarray:
        """G(q) as an array of shape (..., n, m), refusing singular configurations."""
        q = self.check_configuration(q, parameters=parameters)
        return self._G_compiled(self._with_parameters(q, parameters))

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
        if self._C_compiled is None:
            raise ValueError(f"{self.name} was built without constraints")
        q = self._states_array(q)
        return self._C_compiled(self._with_parameters(q, parameters))

    def constraint_violation(self, q, v, *, parameters: Mapping | None = None) -> np.ndarray:
        """``|C(q) q'|`` (max over the constraints) for states and inputs: zero up to round-off."""
        qdot = self.rhs(q, v, parameters=parameters)
        C = self.constraints_numeric(q, parameters=parameters)
        return np.abs(np.einsum("...ij,...j->...i", C, qdot)).max(axis=-1)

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
        matrix = sp.Matrix(expression) if not isinstance(expression, sp.MatrixBase) else expression
        stray = matrix.free_symbols - set(self._arguments)
        if stray:
            raise ValueError(
                f"the expression depends on {sorted(map(str, stray))}, not states of {self.name}"
            )
        q = self.check_configuration(q, parameters=parameters)
        key = sp.srepr(matrix)
        cache = self.__dict__.setdefault("_evaluate_cache", {})
        if key not in cache:
            cache[key] = compile_matrix(matrix, self._arguments)
        return cache[key](self._with_parameters(q, parameters))

    def rhs(self, q, v, *, parameters: Mapping | None = None) -> np.ndarray:
        """The velocity ``q' = G(q) v`` for one state (n,) or a batch (N, n).

        ``v`` has shape (m,) or broadcasts against the batch, for example (N, m).

        Examples
        --------
        >>> import numpy as np, sympy as sp
        >>> x, y, th = sp.symbols("x y theta")
        >>> uni = DriftlessSystem((x, y, th), [[sp.cos(th), sp.sin(th), 0], [0, 0, 1]])
        >>> uni.rhs([0.0, 0.0, 0.0], [1.0, 2.0])
        array([1., 0., 2.])
        """
        v = self._inputs_array(v)
        G = self.G_numeric(q, parameters=parameters)
        return np.einsum("...ij,...j->...i", G, v)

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
        q = self.check_configuration(q, parameters=parameters)
        v = self._inputs_array(v)
        batch = np.broadcast_shapes(q.shape[:-1], v.shape[:-1])
        q = np.broadcast_to(q, (*batch, self.n))
        v = np.broadcast_to(v, (*batch, self.m))
        p = self._parameter_values(parameters)
        args = np.concatenate([q, v, np.broadcast_to(p, (*batch, p.size))], axis=-1)
        return self._A_compiled(args), self._G_compiled(self._with_parameters(q, parameters))

    def sample_states(self, rng: np.random.Generator, count: int, *, margin: float = 0.05) -> np.ndarray:
        """Draw ``count`` random states from ``state_ranges`` at least ``margin`` from singularities.

        Examples
        --------
        >>> import numpy as np, sympy as sp
        >>> x, th = sp.symbols("x theta")
        >>> s = DriftlessSystem((x, th), [[sp.cos(th), 0], [0, 1]])
        >>> s.sample_states(np.random.default_rng(0), 5).shape
        (5, 2)
        """
        low = np.array([self.state_ranges[s][0] for s in self.state_names])
        high = np.array([self.state_ranges[s][1] for s in self.state_names])
        kept: list[np.ndarray] = []
        for _ in range(1000):
            q = rng.uniform(low, high, size=(max(count, 8), self.n))
            compiled = self._singular_compiled
            if compiled is not None:
                d = compiled(self._with_parameters(q, None))[..., 0]
                q = q[np.all(np.abs(d) > margin, axis=-1)]
            kept.extend(q)
            if len(kept) >= count:
                return np.array(kept[:count])
        raise RuntimeError(f"{self.name}: could not sample states away from the singularities")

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

        fixed = dict(parameters or {})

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
        if not 0 <= index < self.m:
            raise IndexError(f"{self.name} has fields 0..{self.m - 1}; got {index}")

        def g(q, parameters: Mapping | None = None) -> np.ndarray:
            return self.G_numeric(q, parameters=parameters)[..., index]

        return g
