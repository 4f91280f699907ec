"""The compiled numerics of a :class:`~nonholonomic.core.model.SymbolicModel`, with the caches they own.

:class:`CompiledNumerics` compiles, once and on first use, the input matrix G(q), the Jacobian
A(q, v), the constraint matrix C(q) and the singular quantities of a model, and checks every call:
states and inputs through :mod:`nonholonomic.core.validation`, parameter overrides like construction-time
values, configurations through the one singularity guard
(:func:`~nonholonomic.core.singularity.refuse_singular`).
Its caches (compiled expressions, results derived from the model such as the accessibility filtration)
are its own attributes: they die with it and never leak into another system.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from functools import cached_property

import numpy as np
import sympy as sp

from .errors import ArgumentError
from .model import SymbolicModel
from .numeric import BoundedCache, CompiledMatrix, compile_matrix
from .singularity import refuse_singular
from .validation import check_array, check_finite_result, check_matrix, check_parameter_vector

__all__ = ["CompiledNumerics"]


class CompiledNumerics:
    """Compiled, checked numeric functions of one symbolic model.

    Parameters
    ----------
    model : SymbolicModel
        The model compiled.

    Attributes
    ----------
    derived : BoundedCache
        Results derived from the model by other modules (for example the accessibility filtration),
        keyed by the deriving module; they live as long as these numerics.

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> x, th = sp.symbols("x theta")
    >>> numerics = CompiledNumerics(SymbolicModel((x, th), [[sp.cos(th), 0], [0, 1]]))
    >>> numerics.rhs([0.0, 0.0], [2.0, 1.0], where="demo")
    array([2., 1.])
    """

    def __init__(self, model: SymbolicModel) -> None:
        self.model = model
        self.derived = BoundedCache(32)
        self._compiled = BoundedCache(256)

    # ------------------------------------------------------------------ compiled matrices
    def compile(self, matrix: sp.Matrix, extra: tuple[sp.Symbol, ...] = ()) -> CompiledMatrix:
        """``matrix`` compiled over the model's arguments (states, ``extra``, parameters), once per matrix.

        Parameters
        ----------
        matrix : sympy.Matrix
            An expression in the states and parameters (and ``extra``).
        extra : tuple of sympy.Symbol, optional
            Symbols placed between the states and the parameters (for example the input symbols).

        Returns
        -------
        CompiledMatrix
            Taking ``(..., n + len(extra) + p)`` values.

        Examples
        --------
        >>> import sympy as sp
        >>> x, th = sp.symbols("x theta")
        >>> numerics = CompiledNumerics(SymbolicModel((x, th), [[sp.cos(th), 0], [0, 1]]))
        >>> numerics.compile(sp.Matrix([x * th]))([2.0, 3.0])
        array([[6.]])
        """
        model = self.model
        symbols = (*model.states, *extra, *model.parameters)
        key = (sp.srepr(matrix), extra)
        return self._compiled.get(key, lambda: compile_matrix(matrix, symbols))

    @cached_property
    def _G(self) -> CompiledMatrix:
        return self.compile(self.model.G)

    @cached_property
    def _A(self) -> CompiledMatrix:
        return self.compile(self.model.state_jacobian, self.model.input_symbols)

    @cached_property
    def _C(self) -> CompiledMatrix:
        return self.compile(self.model.constraints)

    @cached_property
    def _singular(self) -> CompiledMatrix | None:
        singularities = self.model.singularities
        return self.compile(sp.Matrix([s.expression for s in singularities])) if singularities else None

    @cached_property
    def _parameter_factors(self) -> tuple[tuple[sp.Expr, Callable], ...]:
        model = self.model
        return tuple(
            (f, sp.lambdify(tuple(model.parameters), f, modules="math")) for f in model.parameter_factors
        )

    # ------------------------------------------------------------------ arguments
    def check_parameter_values(self, values: Mapping, *, where: str, name: str = "parameters") -> None:
        """Refuse parameter values that make a denominator of the fields vanish.

        Parameters
        ----------
        values : mapping of sympy.Symbol to float
            A value for every parameter of the model.
        where : str
            The caller, for messages.
        name : str, optional
            The argument's name in messages (default ``"parameters"``).

        Raises
        ------
        ArgumentError
            If a parameter-only denominator factor is within the singular tolerance of zero.

        Examples
        --------
        >>> import sympy as sp
        >>> x, a = sp.symbols("x a")
        >>> numerics = CompiledNumerics(SymbolicModel((x,), [[1 / a]], parameters={a: 1.0}))
        >>> numerics.check_parameter_values({a: 0.0}, where="demo")
        Traceback (most recent call last):
        ...
        nonholonomic.core.errors.ArgumentError: demo: parameters must be values that keep the fields ...
        """
        model = self.model
        args = [values[p] for p in model.parameters]
        for factor, function in self._parameter_factors:
            try:
                value = float(function(*args))
            except (ZeroDivisionError, OverflowError, ValueError):
                value = float("nan")
            if not (np.isfinite(value) and abs(value) >= model.singular_tolerance):
                shown = ", ".join(f"{p} = {values[p]:g}" for p in model.parameters)
                raise ArgumentError(
                    where,
                    name,
                    "values that keep the fields defined",
                    received_text=shown,
                    detail=f"the parameters make the fields undefined ({factor} = {value:g})",
                )

    def parameter_vector(self, parameters: Mapping | None, *, where: str) -> np.ndarray:
        """The parameter values in order: the defaults updated by ``parameters``, each checked.

        Parameters
        ----------
        parameters : mapping or None
            Overrides by symbol or name.
        where : str
            The caller, for messages.

        Returns
        -------
        numpy.ndarray
            One float per parameter of the model.

        Examples
        --------
        >>> import sympy as sp
        >>> x, a = sp.symbols("x a")
        >>> CompiledNumerics(SymbolicModel((x,), [[a]], parameters={a: 1.0})).parameter_vector(
        ...     {"a": 2}, where="demo")
        array([2.])
        """
        model = self.model
        if not parameters and (parameters is None or isinstance(parameters, Mapping)):
            return np.array(list(model.parameters.values()), dtype=float)
        vector = check_parameter_vector(parameters, model.parameters, where=where, owner=model.name)
        self.check_parameter_values(dict(zip(model.parameters, vector)), where=where)
        return vector

    def states(self, q, *, where: str, name: str = "q") -> np.ndarray:
        """States (one ``(n,)`` or a batch ``(..., n)``) as a checked float array.

        Parameters
        ----------
        q : array_like
            The states.
        where : str
            The caller, for messages.
        name : str, optional
            The argument's name in messages (default ``"q"``).

        Returns
        -------
        numpy.ndarray
            Shape ``(..., n)``, finite.

        Examples
        --------
        >>> import sympy as sp
        >>> x, th = sp.symbols("x theta")
        >>> CompiledNumerics(SymbolicModel((x, th), [[1, 0]])).states([1, 2], where="demo")
        array([1., 2.])
        """
        model = self.model
        return check_array(q, name, where=where, shape=(..., model.n), labels=model.state_names)

    def inputs(self, v, *, where: str, name: str = "v") -> np.ndarray:
        """Inputs (one ``(m,)`` or a batch ``(..., m)``) as a checked float array.

        Parameters
        ----------
        v : array_like
            The inputs.
        where, name
            As for :meth:`states` (``name`` defaults to ``"v"``).

        Returns
        -------
        numpy.ndarray
            Shape ``(..., m)``, finite.

        Examples
        --------
        >>> from nonholonomic.models import unicycle
        >>> unicycle().numerics.inputs([[3, 0], [1, 2]], where="demo").shape
        (2, 2)
        """
        model = self.model
        return check_array(v, name, where=where, shape=(..., model.m), labels=model.inputs)

    def arguments(self, q: np.ndarray, parameters: Mapping | None = None, *, where: str = "") -> np.ndarray:
        """The values of every compiled function: states ``(..., n)`` stacked with the parameters.

        Parameters
        ----------
        q : numpy.ndarray
            States, already checked (see :meth:`states`).
        parameters : mapping, optional
            Overrides of the parameters.
        where : str, optional
            The caller, for messages.

        Returns
        -------
        numpy.ndarray
            Shape ``(..., n + p)``.

        Examples
        --------
        >>> import numpy as np, sympy as sp
        >>> x, a = sp.symbols("x a")
        >>> CompiledNumerics(SymbolicModel((x,), [[a]], parameters={a: 5.0})).arguments(np.zeros((2, 1)))
        array([[0., 5.],
               [0., 5.]])
        """
        p = self.parameter_vector(parameters, where=where or self.model.name)
        if p.size == 0:
            return q
        return np.concatenate([q, np.broadcast_to(p, (*q.shape[:-1], p.size))], axis=-1)

    # ------------------------------------------------------------------ the guard
    def singular_values(self, args: np.ndarray) -> np.ndarray | None:
        """The singular quantities d(q) at compiled arguments, shape ``(..., k)``; ``None`` if none.

        Parameters
        ----------
        args : numpy.ndarray
            Values from :meth:`arguments`.

        Returns
        -------
        numpy.ndarray or None
            One value per singular factor of the model, ``None`` if it has none.

        Examples
        --------
        >>> import numpy as np, sympy as sp
        >>> x, th = sp.symbols("x theta")
        >>> numerics = CompiledNumerics(SymbolicModel((x, th), [[1 / sp.cos(th), 0], [0, 1]]))
        >>> numerics.singular_values(np.array([0.0, 0.0]))
        array([1.])
        """
        return None if self._singular is None else self._singular(args)[..., 0]

    def guard(
        self, q, parameters: Mapping | None, *, where: str, name: str = "q"
    ) -> tuple[np.ndarray, np.ndarray]:
        """Checked states and their compiled arguments; refuse states within tolerance of a singularity.

        Parameters
        ----------
        q, where, name
            As for :meth:`states`.
        parameters : mapping or None
            Overrides of the parameters, checked like :meth:`parameter_vector`.

        Returns
        -------
        tuple of numpy.ndarray
            The states and the arguments (states stacked with the parameter values).

        Raises
        ------
        SingularConfigurationError
            Naming the condition, the states involved and (for batches) the row.

        Examples
        --------
        >>> import sympy as sp
        >>> x, th = sp.symbols("x theta")
        >>> numerics = CompiledNumerics(SymbolicModel((x, th), [[1 / sp.cos(th), 0], [0, 1]], name="s"))
        >>> numerics.guard([0.0, 1.5707963267948966], None, where="demo")
        Traceback (most recent call last):
        ...
        nonholonomic.core.errors.SingularConfigurationError: s: ... undefined where cos(theta) = 0; ...
        """
        model = self.model
        q = self.states(q, where=where, name=name)
        args = self.arguments(q, parameters, where=where)
        values = self.singular_values(args)
        if values is not None:
            names = model.state_names

            def shown(row, condition):
                return [(s, q[row][names.index(s)]) for s in condition.states]

            refuse_singular(
                values, model.singularities, model.singular_tolerance, owner=model.name, shown=shown
            )
        return q, args

    # ------------------------------------------------------------------ evaluation
    def G(self, q, parameters: Mapping | None = None, *, where: str) -> np.ndarray:
        """G(q), refusing singular configurations.

        Parameters
        ----------
        q, parameters, where
            As for :meth:`guard`.

        Returns
        -------
        numpy.ndarray
            Shape ``(..., n, m)``: the fields g_1(q), ..., g_m(q) as columns.

        Examples
        --------
        >>> import sympy as sp
        >>> x, th = sp.symbols("x theta")
        >>> CompiledNumerics(SymbolicModel((x, th), [[1, 0], [0, 1]])).G([0.0, 0.0], where="demo")
        array([[1., 0.],
               [0., 1.]])
        """
        _, args = self.guard(q, parameters, where=where)
        return check_finite_result(self._G(args), where=where, arguments="q")

    def rhs(self, q, v, parameters: Mapping | None = None, *, where: str) -> np.ndarray:
        """``G(q) v`` for one state or a batch, inputs broadcast against the states.

        Parameters
        ----------
        q : array_like
            One state or a batch.
        v : array_like
            Inputs, ``(m,)`` or broadcasting against the batch.
        parameters, where
            As for :meth:`guard`.

        Returns
        -------
        numpy.ndarray
            Shape ``(..., n)``, the batch shape of the states and the inputs broadcast.

        Examples
        --------
        >>> import sympy as sp
        >>> x, th = sp.symbols("x theta")
        >>> CompiledNumerics(SymbolicModel((x, th), [[1, 0]])).rhs([0.0, 0.0], [2.0], where="demo")
        array([2., 0.])
        """
        v = self.inputs(v, where=where)
        _, args = self.guard(q, parameters, where=where)
        G = self._G(args)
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

    def linearize(
        self, q, v, parameters: Mapping | None = None, *, where: str
    ) -> tuple[np.ndarray, np.ndarray]:
        """Numeric ``A = d(G v)/dq`` and ``B = G`` at states and inputs (one or a batch).

        Parameters
        ----------
        q : array_like
            One state or a batch.
        v : array_like
            Inputs, broadcasting against the batch.
        parameters, where
            As for :meth:`guard`.

        Returns
        -------
        tuple of numpy.ndarray
            A of shape ``(..., n, n)`` and B of shape ``(..., n, m)``.

        Examples
        --------
        >>> import sympy as sp
        >>> x, th = sp.symbols("x theta")
        >>> A, B = CompiledNumerics(SymbolicModel((x, th), [[sp.cos(th), 0], [0, 1]])).linearize(
        ...     [0.0, 0.0], [1.0, 0.0], where="demo")
        >>> A + 0.0
        array([[0., 0.],
               [0., 0.]])
        """
        model = self.model
        v = self.inputs(v, where=where)
        q, qp = self.guard(q, parameters, where=where)
        try:
            batch = np.broadcast_shapes(q.shape[:-1], v.shape[:-1])
        except ValueError:
            raise ArgumentError(
                where, "q, v", "batches of matching sizes", received_text=f"shapes {q.shape} and {v.shape}"
            ) from None
        if q.shape[:-1] != batch:
            q = np.broadcast_to(q, (*batch, model.n))
            qp = np.broadcast_to(qp, (*batch, qp.shape[-1]))
        if v.shape[:-1] != batch:
            v = np.broadcast_to(v, (*batch, model.m))
        args = np.concatenate([q, v, qp[..., model.n :]], axis=-1)
        A = check_finite_result(self._A(args), where=where, arguments="q, v")
        B = check_finite_result(self._G(qp), where=where, arguments="q")
        return A, B

    def constraints(self, q, parameters: Mapping | None = None, *, where: str) -> np.ndarray:
        """C(q), the constraint matrix at one state or a batch.

        Parameters
        ----------
        q : array_like
            One state or a batch, checked but not guarded: C(q) is defined at singular configurations.
        parameters, where
            As for :meth:`guard`.

        Returns
        -------
        numpy.ndarray
            Shape ``(..., k, n)``.

        Raises
        ------
        ValueError
            If the model has no constraints.

        Examples
        --------
        >>> import sympy as sp
        >>> x, y = sp.symbols("x y")
        >>> model = SymbolicModel((x, y), [[1, 0]], constraints=sp.Matrix([[0, 1]]))
        >>> CompiledNumerics(model).constraints([0.0, 0.0], where="demo")
        array([[0., 1.]])
        """
        model = self.model
        if model.constraints is None:
            raise ValueError(f"{where}: {model.name} was built without constraints")
        q = self.states(q, where=where)
        out = self._C(self.arguments(q, parameters, where=where))
        return check_finite_result(out, where=where, arguments="q")

    def evaluate(self, expression, q, parameters: Mapping | None = None, *, where: str) -> np.ndarray:
        """A symbolic field, bracket or matrix in the states and parameters, at guarded ``q``.

        Parameters
        ----------
        expression : sympy.Matrix or convertible
            What to evaluate.
        q, parameters, where
            As for :meth:`guard`.

        Returns
        -------
        numpy.ndarray
            Shape ``(..., *expression.shape)``.

        Examples
        --------
        >>> import sympy as sp
        >>> x, th = sp.symbols("x theta")
        >>> CompiledNumerics(SymbolicModel((x, th), [[1, 0]])).evaluate(sp.Matrix([x + th]), [1.0, 2.0],
        ...                                                            where="demo")
        array([[3.]])
        """
        model = self.model
        matrix = check_matrix(expression, "expression", where=where)
        stray = matrix.free_symbols - set(model.arguments)
        if stray:
            raise ArgumentError(
                where,
                "expression",
                f"an expression in the states and parameters of {model.name}",
                received_text=f"one that depends on {sorted(map(str, stray))}",
            )
        _, args = self.guard(q, parameters, where=where)
        return check_finite_result(self.compile(matrix)(args), where=where, arguments="q")
