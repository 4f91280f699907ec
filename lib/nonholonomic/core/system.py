"""The driftless control system q' = g_1(q) v_1 + ... + g_m(q) v_m (seed eq. (1.1), (2.7)).

:class:`DriftlessSystem` puts together three small pieces, each with one job:

* :class:`~nonholonomic.core.model.SymbolicModel` - the immutable symbolic model (states, fields,
  constraints, parameters, units, ranges) and its symbolic views (G, A, the singularities);
* :class:`~nonholonomic.core.numerics.CompiledNumerics` - its compiled, checked numerics and their caches;
* :mod:`~nonholonomic.core.singularity` - the one guard that refuses configurations where the fields are
  undefined;

and forwards to :func:`~nonholonomic.core.sampling.sample_states` (random test states) and
:func:`~nonholonomic.core.bridge.to_nlsys` (python-control).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np
import sympy as sp

from .errors import ArgumentError, ArgumentIndexError
from .model import SymbolicModel
from .numerics import CompiledNumerics
from .singularity import DEFAULT_SINGULAR_TOLERANCE, Singularity
from .validation import check_integer, check_keywords, check_matrix

__all__ = ["DEFAULT_SINGULAR_TOLERANCE", "DriftlessSystem", "Singularity"]


def _forward(name: str) -> property:
    """A read-only property forwarding to the model's attribute ``name`` (with its docstring)."""
    doc = getattr(getattr(SymbolicModel, name, None), "__doc__", None) or f"The model's ``{name}``."
    return property(lambda self: getattr(self.model, name), doc=doc)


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

    Attributes
    ----------
    model : SymbolicModel
        The immutable symbolic model.
    numerics : CompiledNumerics
        Its compiled numerics (and their caches).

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
        model = SymbolicModel(
            states, fields, inputs=inputs, constraints=constraints, parameters=parameters, name=name,
            singular_tolerance=singular_tolerance, state_ranges=state_ranges, units=units,
        )  # fmt: skip
        self.model, self.numerics = model, CompiledNumerics(model)
        self.numerics.check_parameter_values(model.parameters, where="DriftlessSystem")
        self._check_independent()

    def _check_independent(self) -> None:
        points = self.sample_states(np.random.default_rng(12345), 4)
        rank = max(np.linalg.matrix_rank(self.G_numeric(q)) for q in points)
        if rank < self.m:
            raise ValueError(
                f"{self.name}: the {self.m} vector fields are linearly dependent "
                f"(generic rank of G is {rank}); remove the redundant ones"
            )

    @classmethod
    def from_matrix(cls, states: Sequence[sp.Symbol], G: sp.Matrix, **kwargs) -> DriftlessSystem:
        """Build a system from its input matrix G (columns are the fields).

        Parameters
        ----------
        states : sequence of sympy.Symbol
            The configuration variables.
        G : sympy.Matrix
            The input matrix, one row per state.
        **kwargs
            The keywords of :class:`DriftlessSystem`.

        Returns
        -------
        DriftlessSystem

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
        n = len(states) if isinstance(states, Sequence) and not isinstance(states, str) else None
        G = check_matrix(G, "G", where=where, shape=(n, None), shape_meaning=f"one row per state ({n})")
        kwargs = check_keywords(kwargs, cls, where=where, exclude=("states", "fields"))
        return cls(states, [G[:, j] for j in range(G.shape[1])], **kwargs)

    # ------------------------------------------------------------------ the symbolic model
    states = _forward("states")
    inputs = _forward("inputs")
    fields = _forward("fields")
    parameters = _forward("parameters")
    constraints = _forward("constraints")
    name = _forward("name")
    singular_tolerance = _forward("singular_tolerance")
    state_ranges = _forward("state_ranges")
    units = _forward("units")
    n = _forward("n")
    m = _forward("m")
    state_names = _forward("state_names")
    field_names = _forward("field_names")
    arguments = _forward("arguments")
    G = _forward("G")
    input_symbols = _forward("input_symbols")
    vector_field = _forward("vector_field")
    singularities = _forward("singularities")

    def linearization_matrices(self) -> tuple[sp.Matrix, sp.Matrix]:
        """Symbolic A(q, v) = d(G(q) v)/dq and B(q) = G(q) (seed eq. (3.18)).

        Returns
        -------
        tuple of sympy.Matrix
            A in the states, the input symbols and the parameters; B = G.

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
        return self.model.state_jacobian, self.model.G

    def label(self, name: str) -> str:
        """Axis label for a state or input, with its unit: ``"theta [rad]"``.

        Parameters
        ----------
        name : str
            A state or input name.

        Returns
        -------
        str

        Examples
        --------
        >>> from nonholonomic.models import unicycle
        >>> unicycle().label("theta")
        'theta [rad]'
        """
        if not isinstance(name, str) or name not in self.units:
            raise ArgumentError(
                f"{self.name}.label", "name", f"a state or input name ({', '.join(self.units)})", name
            )
        unit = self.units[name]
        return f"{name} [{unit}]" if unit else name

    def _repr_latex_(self) -> str:
        qdot = sp.Matrix([sp.Symbol(rf"\dot{{{sp.latex(s)}}}") for s in self.states])
        terms = " + ".join(f"{sp.latex(g)} {sp.latex(v)}" for g, v in zip(self.fields, self.input_symbols))
        return rf"$$ {sp.latex(qdot)} = {terms} $$"

    def __repr__(self) -> str:
        return f"DriftlessSystem(name={self.name!r}, states={self.state_names}, inputs={self.inputs})"

    # ------------------------------------------------------------------ numerics
    def parameter_vector(self, parameters: Mapping | None = None, *, where: str | None = None) -> np.ndarray:
        """The values of :attr:`parameters` in order: the defaults updated by ``parameters`` (by symbol or
        name), each checked like at construction.

        Parameters
        ----------
        parameters : mapping, optional
            Overrides by symbol or name.
        where : str, optional
            The caller, for messages (default the system's name).

        Returns
        -------
        numpy.ndarray

        Examples
        --------
        >>> from nonholonomic.models import kinematic_car
        >>> kinematic_car(wheelbase=2.0).parameter_vector({"l": 3.0})
        array([3.])
        """
        return self.numerics.parameter_vector(parameters, where=where or self.name)

    def check_configuration(self, q, *, parameters: Mapping | None = None) -> np.ndarray:
        """Validate states (one or a batch) and refuse any within tolerance of a singularity.

        Parameters
        ----------
        q : array_like
            One state ``(n,)`` or a batch ``(..., n)``.
        parameters : mapping, optional
            Parameter overrides, checked like the values given at construction.

        Returns
        -------
        numpy.ndarray
            The states as a float array.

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
        nonholonomic.core.errors.SingularConfigurationError: car: ... undefined where cos(phi) = 0; ...
        >>> car.check_configuration([0, 0, 0, 0.1], parameters={"l": 0.0})
        Traceback (most recent call last):
        ...
        nonholonomic.core.errors.ArgumentError: car.check_configuration: parameters['l'] must be positive ...
        """
        return self.numerics.guard(q, parameters, where=f"{self.name}.check_configuration")[0]

    def G_numeric(self, q, *, parameters: Mapping | None = None) -> np.ndarray:
        """G(q) as an array, refusing singular configurations (see :meth:`CompiledNumerics.G`).

        Parameters
        ----------
        q, parameters
            As for :meth:`check_configuration`.

        Returns
        -------
        numpy.ndarray
            Shape ``(..., n, m)``: the fields g_1(q)..g_m(q) as columns.

        Examples
        --------
        >>> from nonholonomic.models import unicycle
        >>> unicycle().G_numeric([0.0, 0.0, 0.0]).shape
        (3, 2)
        """
        return self.numerics.G(q, parameters, where=f"{self.name}.G_numeric")

    def rhs(self, q, v, *, parameters: Mapping | None = None) -> np.ndarray:
        """The velocity ``q' = G(q) v`` for one state (n,) or a batch (N, n).

        See :meth:`CompiledNumerics.rhs`.

        Parameters
        ----------
        q, parameters
            As for :meth:`check_configuration`.
        v : array_like
            Inputs of shape (m,) or broadcasting against the batch, for example (N, m).

        Returns
        -------
        numpy.ndarray
            Shape ``(..., n)``.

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
        nonholonomic.core.errors.ArgumentError: system.rhs: q must be numeric (real numbers); got complex ...
        """
        return self.numerics.rhs(q, v, parameters, where=f"{self.name}.rhs")

    def linearize(self, q, v, *, parameters: Mapping | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Numeric A = d(G v)/dq and B = G at a state and input (one or a batch).

        At an equilibrium (v = 0) A vanishes and the linearization is ``dq' = G(q) dv``
        (seed eq. (2.13)); along a moving reference A is the matrix of seed eq. (3.18).
        See :meth:`CompiledNumerics.linearize`.

        Parameters
        ----------
        q, v
            A state and an input, or batches of them that broadcast against each other.
        parameters : mapping, optional
            As for :meth:`check_configuration`.

        Returns
        -------
        tuple of numpy.ndarray
            A ``(..., n, n)`` and B ``(..., n, m)``.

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
        return self.numerics.linearize(q, v, parameters, where=f"{self.name}.linearize")

    def constraints_numeric(self, q, *, parameters: Mapping | None = None) -> np.ndarray:
        """C(q) as an array (see :meth:`CompiledNumerics.constraints`).

        Parameters
        ----------
        q : array_like
            One state or a batch; unlike :meth:`rhs`, singular configurations are accepted.
        parameters : mapping, optional
            As for :meth:`check_configuration`.

        Returns
        -------
        numpy.ndarray
            Shape ``(..., k, n)``: one row per constraint.

        Examples
        --------
        >>> from nonholonomic.models import unicycle
        >>> unicycle().constraints_numeric([0.0, 0.0, 0.0]) + 0.0
        array([[ 0., -1.,  0.]])
        """
        return self.numerics.constraints(q, parameters, where=f"{self.name}.constraints_numeric")

    def constraint_violation(self, q, v, *, parameters: Mapping | None = None) -> np.ndarray:
        """``|C(q) q'|`` (max over the constraints) for states and inputs: zero up to round-off.

        Parameters
        ----------
        q, v, parameters
            As for :meth:`rhs`.

        Returns
        -------
        numpy.ndarray
            Shape ``(...)``: one value per state of the batch.

        Examples
        --------
        >>> from nonholonomic.models import unicycle
        >>> float(unicycle().constraint_violation([0.0, 0.0, 0.3], [1.0, 2.0])) < 1e-15
        True
        """
        where = f"{self.name}.constraint_violation"
        qdot = self.numerics.rhs(q, v, parameters, where=where)
        C = self.numerics.constraints(q, parameters, where=where)
        with np.errstate(over="ignore", invalid="ignore"):
            out = np.abs(np.einsum("...ij,...j->...i", C, qdot)).max(axis=-1)
        from .validation import check_finite_result

        return check_finite_result(out, where=where, arguments="q, v")

    def evaluate(self, expression, q, *, parameters: Mapping | None = None) -> np.ndarray:
        """Evaluate a symbolic field, bracket or matrix in the states at ``q`` (one or a batch).

        See :meth:`CompiledNumerics.evaluate`.

        Parameters
        ----------
        expression : sympy.Matrix or convertible
            An expression in the states and parameters.
        q, parameters
            As for :meth:`check_configuration`.

        Returns
        -------
        numpy.ndarray
            One ``expression`` per state of the batch.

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
        return self.numerics.evaluate(expression, q, parameters, where=f"{self.name}.evaluate")

    def field_function(self, index: int) -> Callable[[np.ndarray], np.ndarray]:
        """A numeric function q -> g_index(q) (0-based index), guarded like :meth:`rhs`.

        Parameters
        ----------
        index : int
            The field, from 0.

        Returns
        -------
        callable
            ``g(q, parameters=None)``.

        Examples
        --------
        >>> from nonholonomic.models import unicycle
        >>> unicycle().field_function(1)([0.0, 0.0, 0.0])
        array([0., 0., 1.])
        """
        where = f"{self.name}.field_function"
        index = check_integer(index, "index", where=where)
        if not 0 <= index < self.m:
            raise ArgumentIndexError(where, "index", f"a field index in 0..{self.m - 1}", index)

        def g(q, parameters: Mapping | None = None) -> np.ndarray:
            return self.G_numeric(q, parameters=parameters)[..., index]

        return g

    def sample_states(self, rng: np.random.Generator, count: int, *, margin: float = 0.05) -> np.ndarray:
        """Draw ``count`` random states from ``state_ranges`` at least ``margin`` from singularities.

        See :func:`~nonholonomic.core.sampling.sample_states` (the ``where`` of its messages is
        ``"<name>.sample_states"``).

        Parameters
        ----------
        rng, count, margin
            As for :func:`~nonholonomic.core.sampling.sample_states`.

        Returns
        -------
        numpy.ndarray
            Shape ``(count, n)``.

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
        nonholonomic.core.errors.ArgumentError: system.sample_states: count must be a non-negative ...
        """
        from .sampling import sample_states

        return sample_states(self.numerics, rng, count, margin=margin, where=f"{self.name}.sample_states")

    def to_nlsys(self, name: str | None = None, *, parameters: Mapping | None = None):
        """The system as a python-control :class:`control.NonlinearIOSystem` (:func:`~.bridge.to_nlsys`).

        Parameters
        ----------
        name : str, optional
            The I/O system's name (default the system's).
        parameters : mapping, optional
            Parameter overrides, checked now.

        Returns
        -------
        control.NonlinearIOSystem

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
        from .bridge import to_nlsys

        return to_nlsys(self, name, parameters=parameters)
