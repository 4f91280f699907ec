"""Reference trajectories of the AUV's chained form from flat outputs (seed §4.2).

The chained form (3.24) is differentially flat with outputs ``(x1, x3, x5, x6)``: given them as smooth
functions of time, the rest of the reference follows by differentiation (seed eq. (4.2)-(4.3)):

    x2 = x3' / x1',   x4 = x5' / x1',
    u1 = x1',  u2 = x2',  u3 = x4',  u4 = x6',

defined wherever ``x1' != 0``.  A :class:`FlatReference` holds these as sympy expressions of ``t``
(differentiated automatically) or as numeric callables with their derivatives, and evaluates, in one
compiled call, the *signal vector* every controller of Chapter 4 consumes:

    [x_d (6), u_d (4), z_d (4), z_d' (4), z_d'' (4)]   with  z = (x1, x3, x5, x6).

The reference in the original coordinates (seed eq. (4.4)-(4.6)) is obtained through the verified
inverse maps of :mod:`nonholonomic.forms` (:meth:`FlatReference.original_states`,
:meth:`FlatReference.original_inputs`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from functools import cached_property

import numpy as np
import sympy as sp

from ..core.errors import ArgumentError, ArgumentTypeError, InadmissibleReferenceError
from ..core.numeric import BoundedCache, compile_matrix
from ..core.validation import (
    check_array,
    check_callable,
    check_expression,
    check_final_time,
    check_integer,
    check_parameter_value,
    check_parameter_vector,
    check_scalar,
)

__all__ = [
    "SIGNAL_BLOCKS",
    "SIGNAL_NAMES",
    "TIME",
    "CallableReference",
    "FlatReference",
    "signal_block",
    "sinusoid",
]

#: The time symbol used by symbolic references.
TIME = sp.Symbol("t", real=True)

#: Names of the entries of the signal vector returned by :meth:`FlatReference.signals`.
SIGNAL_NAMES: tuple[str, ...] = (
    *(f"xd{i}" for i in range(1, 7)),
    *(f"ud{i}" for i in range(1, 5)),
    *(f"zd{i}" for i in range(1, 5)),
    *(f"zd{i}_dot" for i in range(1, 5)),
    *(f"zd{i}_ddot" for i in range(1, 5)),
)

#: The named blocks of the signal vector: ``signals[..., SIGNAL_BLOCKS["ud"]]`` is u_d, and so on.
SIGNAL_BLOCKS: dict[str, slice] = {
    "xd": slice(0, 6),  # the chained reference state x_d (seed eq. (4.2))
    "ud": slice(6, 10),  # the chained reference input u_d (seed eq. (4.3))
    "zd": slice(10, 14),  # the flat outputs z_d = (x_d1, x_d3, x_d5, x_d6)
    "zd_dot": slice(14, 18),  # their first derivatives
    "zd_ddot": slice(18, 22),  # their second derivatives
}


def signal_block(signals, name: str):
    """The block ``name`` (a key of :data:`SIGNAL_BLOCKS`) of a signal vector or array of them.

    Parameters
    ----------
    signals : numpy.ndarray
        A signal vector (shape ``(22,)``) or an array of them (shape ``(..., 22)``).
    name : str
        ``"xd"``, ``"ud"``, ``"zd"``, ``"zd_dot"`` or ``"zd_ddot"``.

    Returns
    -------
    numpy.ndarray
        A view of the block along the last axis.

    Raises
    ------
    ValueError
        For an unknown block name.

    Examples
    --------
    >>> import numpy as np
    >>> signal_block(np.arange(22.0), "ud")
    array([6., 7., 8., 9.])
    >>> signal_block(np.zeros((5, 22)), "zd_ddot").shape
    (5, 4)
    """
    if name not in SIGNAL_BLOCKS:
        from ..core.errors import ArgumentError

        raise ArgumentError("signal_block", "name", f"one of {sorted(SIGNAL_BLOCKS)}", name)
    return signals[..., SIGNAL_BLOCKS[name]]


#: ``|x1'|`` below this value counts as a stop of the reference (u_d1 = 0 is singular).
STOP_TOLERANCE = 1e-6

#: Most samples :meth:`FlatReference.check_horizon` accepts (roots between samples are bracketed, so
#: more are never needed; a bound keeps a typo from allocating gigabytes).
MAX_SAMPLES = 1_000_000


#: Signal expressions and their compiled functions, shared by references with the same outputs (widgets
#: rebuild references often); bounded, least recently used first out.
_EXPRESSIONS = BoundedCache(64)
_COMPILED = BoundedCache(64)


def _signal_expressions(outputs: Sequence[sp.Expr]) -> sp.Matrix:
    t = TIME
    x1, x3, x5, x6 = (sp.sympify(e) for e in outputs)
    d = [sp.diff(e, t) for e in (x1, x3, x5, x6)]
    dd = [sp.diff(e, t, 2) for e in (x1, x3, x5, x6)]
    x2 = sp.simplify(d[1] / d[0])
    x4 = sp.simplify(d[2] / d[0])
    states = [x1, x2, x3, x4, x5, x6]
    inputs = [d[0], sp.simplify(sp.diff(x2, t)), sp.simplify(sp.diff(x4, t)), d[3]]
    return sp.Matrix([*states, *inputs, x1, x3, x5, x6, *d, *dd])


def _admissible(out: np.ndarray, t: np.ndarray, where: str) -> np.ndarray:
    """``out`` if every signal is finite, else :class:`InadmissibleReferenceError` naming the first time."""
    if not np.all(np.isfinite(out)):
        index = np.argwhere(~np.all(np.isfinite(out), axis=-1).reshape(np.shape(t)))
        when = float(t[tuple(index[0])]) if t.ndim else float(t)
        raise InadmissibleReferenceError(
            f"{where}: the reference is undefined at t = {when:.6g} s (a signal is not finite; "
            "x_d2 and x_d4 divide by x_d1', which must not vanish)"
        )
    return out


def _reference_parameters(outputs: Sequence[sp.Expr], parameters, where: str) -> dict[sp.Symbol, float]:
    """The ``parameters`` of a reference as symbols -> checked values (a name is the outputs' symbol)."""
    symbols = {s.name: s for e in outputs for s in e.free_symbols if isinstance(s, sp.Symbol)}
    if parameters is not None and not isinstance(parameters, Mapping):
        raise ArgumentTypeError(where, "parameters", "a mapping of parameter symbols to numbers", parameters)
    resolved = {}
    for key, value in (parameters or {}).items():
        if isinstance(key, str):
            key = symbols.get(key, sp.Symbol(key))
        if not isinstance(key, sp.Symbol) or key == TIME:
            raise ArgumentTypeError(where, "parameters", "keyed by parameter symbols (not t)", key)
        resolved[key] = check_parameter_value(value, key, f"parameters[{key.name!r}]", where=where)
    return resolved


def _check_output_symbols(e: sp.Expr, label: str, allowed: set, where: str) -> None:
    """Refuse a flat output in symbols other than TIME and the parameters (a lookalike t by name)."""
    stray = e.free_symbols - allowed
    impostor = [s for s in stray if getattr(s, "name", None) == TIME.name]
    if impostor:
        raise ArgumentError(
            where,
            label,
            "an expression of nonholonomic.control.trajectories.TIME (t with real=True)",
            e,
            detail="it uses a different symbol named t; derivatives by TIME would be zero",
        )
    if stray:
        raise ArgumentError(
            where,
            label,
            "an expression of t and the parameters",
            received_text=f"flat output {label} depends on {sorted(map(str, stray))}, "
            "which are neither t nor parameters",
        )


class FlatReference:
    """A reference for the chained form (2, 2, 1) from its flat outputs (seed §4.2).

    Parameters
    ----------
    x1, x3, x5, x6 : sympy expressions of :data:`TIME`
        The flat outputs; they may contain parameter symbols.  Time must be :data:`TIME` (the
        symbol ``t`` with ``real=True``): a different symbol named ``t`` is refused.
    parameters : mapping of sympy.Symbol (or its name) to float, optional
        Parameters and their default values (for example the amplitude and frequency); values are
        checked against the symbols' assumptions (a ``positive=True`` symbol refuses 0).
    name : str, optional
        Used in messages (default ``"reference"``).

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> t = TIME
    >>> ref = FlatReference(t, sp.sin(t), sp.Integer(1), sp.Integer(0))
    >>> ref.chained_states([0.0]).round(6)
    array([[0., 1., 0., 0., 1., 0.]])
    >>> ref.chained_inputs([np.pi / 2]).round(6)
    array([[ 1., -1.,  0.,  0.]])
    """

    def __init__(
        self,
        x1: sp.Expr,
        x3: sp.Expr,
        x5: sp.Expr,
        x6: sp.Expr,
        *,
        parameters: Mapping[sp.Symbol, float] | None = None,
        name: str = "reference",
    ) -> None:
        where = "FlatReference"
        labels = ("x1", "x3", "x5", "x6")
        outputs = tuple(check_expression(e, label, where=where) for label, e in zip(labels, (x1, x3, x5, x6)))
        self.parameters = _reference_parameters(outputs, parameters, where)
        for label, e in zip(labels, outputs):
            _check_output_symbols(e, label, {TIME, *self.parameters}, where)
        if not isinstance(name, str):
            raise ArgumentTypeError(where, "name", "a string", name)
        self.outputs = outputs
        self.name = name

    @classmethod
    def from_callables(
        cls, outputs: Sequence[Callable[[np.ndarray], tuple]], *, name: str = "reference"
    ) -> FlatReference:
        """A reference from four callables ``f(t) -> (value, first derivative, second derivative)``.

        Each callable must return exactly three arrays (or numbers) broadcastable to the shape
        of ``t``, all finite; anything else is refused when the reference is evaluated, with an
        error naming the callable (``outputs[1]`` for x3).

        Parameters
        ----------
        outputs : sequence of 4 callables
            The flat outputs x1, x3, x5, x6, each ``t -> (value, d/dt, d2/dt2)``.
        name : str, optional
            Used in messages (default ``"reference"``).

        Returns
        -------
        CallableReference
            A reference without parameters, evaluated in numpy.

        Raises
        ------
        ArgumentTypeError
            If ``outputs`` is not a sequence of four items.
        ArgumentError
            If one of them is not callable.

        Examples
        --------
        >>> import numpy as np
        >>> ref = FlatReference.from_callables([
        ...     lambda t: (t, np.ones_like(t), np.zeros_like(t)),
        ...     lambda t: (np.sin(t), np.cos(t), -np.sin(t)),
        ...     lambda t: (np.ones_like(t), np.zeros_like(t), np.zeros_like(t)),
        ...     lambda t: (np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)),
        ... ])
        >>> ref.chained_inputs([np.pi / 2]).round(6)
        array([[ 1., -1.,  0.,  0.]])
        """
        where = "FlatReference.from_callables"
        if isinstance(outputs, (str, bytes)) or not isinstance(outputs, Sequence) or len(outputs) != 4:
            raise ArgumentTypeError(
                where, "outputs", "four callables for the flat outputs (x1, x3, x5, x6)", outputs
            )
        for i, f in enumerate(outputs):
            check_callable(f, f"outputs[{i}]", where=where, expected="a callable t -> (value, d/dt, d2/dt2)")
        return CallableReference(tuple(outputs), name=name)

    # ------------------------------------------------------------------ symbolic views
    #: True for a reference given by sympy expressions (:class:`CallableReference` is not).
    is_symbolic = True

    @cached_property
    def _key(self) -> tuple:
        return (tuple(sp.srepr(e) for e in self.outputs), tuple(sp.srepr(p) for p in self.parameters))

    @property
    def structure_key(self) -> tuple:
        """What determines the reference's expressions (parameter values aside): its compiled code's key.

        Raises
        ------
        TypeError
            For a reference given by callables (it has no expressions to compile).
        """
        return self._key

    @property
    def signal_expressions(self) -> sp.Matrix:
        """The 22 signals (see :data:`SIGNAL_NAMES`) as sympy expressions of ``t``."""
        return _EXPRESSIONS.get(self._key, lambda: _signal_expressions(self.outputs))

    @cached_property
    def _compiled(self):
        # references with the same outputs share one compiled function (widgets rebuild them often)
        symbols = (TIME, *self.parameters)
        return _COMPILED.get(self._key, lambda: compile_matrix(self.signal_expressions, symbols))

    def _parameter_vector(self, parameters: Mapping | None, where: str | None = None) -> np.ndarray:
        return check_parameter_vector(parameters, self.parameters, where=where or self.name, owner=self.name)

    # ------------------------------------------------------------------ numeric evaluation
    def _check_parameters(self, parameters, where: str) -> None:
        """Refuse bad parameter values now (checked like the values given at construction)."""
        self._parameter_vector(parameters, where)

    def signal_function(self, parameters: Mapping | None = None) -> Callable[[float], np.ndarray]:
        """A fast function ``t -> signals`` with the parameters resolved once (for integrators).

        The parameters are checked here, once; the returned function does no checking (it runs in
        integration loops).

        Parameters
        ----------
        parameters : mapping, optional
            Values of some of the reference's parameters (symbols or names); the others keep their defaults.

        Returns
        -------
        callable
            ``t -> signals``: a scalar time gives shape (22,), an array of times (T,) gives (T, 22).

        Examples
        --------
        >>> ref = sinusoid(a=1.0, omega=np.pi)
        >>> f = ref.signal_function({"a": 2.0})
        >>> f(0.0).shape, f(np.array([0.0, 0.5])).shape
        ((22,), (2, 22))
        >>> float(f(0.0)[SIGNAL_NAMES.index("xd2")])  # a omega
        6.283185307179586
        """
        where = f"{self.name}.signal_function"
        p = self._parameter_vector(parameters, where)
        compiled = self._compiled

        def evaluate(t):
            t = np.asarray(t, dtype=float)
            if t.ndim == 0:
                return compiled(np.concatenate(([float(t)], p)))[:, 0]
            args = np.concatenate([t[..., None], np.broadcast_to(p, (*t.shape, p.size))], axis=-1)
            return compiled(args)[..., 0]

        return evaluate

    def signals(self, t, *, parameters: Mapping | None = None) -> np.ndarray:
        """The signal vector at times ``t`` (scalar -> (22,), array (T,) -> (T, 22)).

        Parameters
        ----------
        t : float or array_like
            Times [s], finite.
        parameters : mapping, optional
            Values of some of the reference's parameters; the others keep their defaults.

        Raises
        ------
        ArgumentError
            For times that are not finite real numbers, bad parameter values or (for a reference
            given by callables) callables that return something other than three finite arrays.
        InadmissibleReferenceError
            At a time where the reference is undefined (``x_d1' = 0``, where x_d2 and x_d4 divide
            by it).

        Examples
        --------
        >>> ref = sinusoid()
        >>> ref.signals(0.5).shape, ref.signals([0.0, 0.5]).shape
        ((22,), (2, 22))
        >>> signal_block(ref.signals(0.0), "zd_dot").round(6)  # (x1', x3', x5', x6') = (1, a omega, 0, 0)
        array([1.      , 3.141593, 0.      , 0.      ])
        >>> FlatReference(TIME**2, TIME, sp.Integer(0), sp.Integer(0)).signals(0.0)  # x_d1' = 2 t
        Traceback (most recent call last):
        ...
        nonholonomic.core.errors.InadmissibleReferenceError: reference.signals: ... undefined at t = 0 s ...
        """
        where = f"{self.name}.signals"
        t = check_array(t, "t", where=where, allow_empty=True)
        return _admissible(self._signal_values(t, parameters, where), t, where)

    def _signal_values(self, t: np.ndarray, parameters, where: str) -> np.ndarray:
        return self.signal_function(parameters)(t)

    def chained_states(self, t, *, parameters: Mapping | None = None) -> np.ndarray:
        """x_d(t) of seed eq. (4.2), shape (T, 6).

        Parameters
        ----------
        t : float or array_like
            Times [s]; a scalar gives one row.
        parameters : mapping, optional
            Values of some of the reference's parameters; the others keep their defaults.

        Examples
        --------
        >>> sinusoid().chained_states([0.0, 0.25], parameters={"omega": 2.0}).round(6)
        array([[0.      , 2.      , 0.      , 0.      , 1.      , 0.      ],
               [0.25    , 1.755165, 0.479426, 0.      , 1.      , 0.      ]])
        """
        return signal_block(np.atleast_2d(self.signals(t, parameters=parameters)), "xd")

    def chained_inputs(self, t, *, parameters: Mapping | None = None) -> np.ndarray:
        """u_d(t) of seed eq. (4.3), shape (T, 4).

        Parameters
        ----------
        t, parameters
            As for :meth:`chained_states`.

        Examples
        --------
        >>> sinusoid().chained_inputs(0.5).round(6)  # u_d2 = -a omega^2 sin(omega t)
        array([[ 1.      , -9.869604,  0.      ,  0.      ]])
        """
        return signal_block(np.atleast_2d(self.signals(t, parameters=parameters)), "ud")

    def original_states(self, t, *, parameters: Mapping | None = None) -> np.ndarray:
        """q_d(t) = (x, y, z, phi, theta, psi) through the inverse chained map (seed eq. (4.4)).

        Parameters
        ----------
        t, parameters
            As for :meth:`chained_states`.

        Examples
        --------
        >>> sinusoid().original_states([0.0, 0.5]).round(6)
        array([[ 0.      ,  0.      ,  1.      ,  0.      , -0.      ,  1.262627],
               [ 0.5     ,  1.      ,  1.      ,  0.      , -0.      ,  0.      ]])
        """
        from ..forms import auv_chained

        return auv_chained().from_chained(self.chained_states(t, parameters=parameters))

    def original_inputs(self, t, *, parameters: Mapping | None = None) -> np.ndarray:
        """v_d(t) = (v, wx, wy, wz) through the inverse input map (seed eq. (4.5)).

        Parameters
        ----------
        t, parameters
            As for :meth:`chained_states`.

        Examples
        --------
        >>> sinusoid().original_inputs([0.0, 0.5]).round(6)
        array([[ 3.296908,  0.      ,  0.      ,  0.      ],
               [ 1.      ,  0.      ,  0.      , -9.869604]])
        """
        from ..forms import auv_chained

        q = self.original_states(t, parameters=parameters)
        return auv_chained().inputs_from_chained(q, self.chained_inputs(t, parameters=parameters))

    def check_horizon(
        self,
        t_final: float,
        *,
        parameters: Mapping | None = None,
        samples: int = 4001,
        signals: Callable[[np.ndarray], np.ndarray] | None = None,
    ) -> None:
        """Refuse a reference with ``x_d1' = 0`` somewhere in ``[0, t_final]`` (u_d1 = 0 is singular).

        The speed ``s = x_d1'`` is sampled at ``samples`` times; between samples, every sign
        change of s is bracketed and its root located (Brent's method), and so is every sign
        change of its derivative ``x_d1''``, where s has a local extremum: a speed that *touches*
        zero between two samples without changing sign is found there.

        Parameters
        ----------
        t_final : float
            The horizon [s], positive and finite.
        parameters : mapping, optional
            Values of some of the reference's parameters; the others keep their defaults.
        samples : int, optional
            Number of sample times in ``[0, t_final]`` (2 to :data:`MAX_SAMPLES`, default 4001).
        signals : callable, optional
            A function ``t -> (len(t), 22)`` signal array that evaluates this reference with
            ``parameters`` (the compiled closed loops pass their own kernel; default: this reference's
            compiled signal function).

        Raises
        ------
        InadmissibleReferenceError
            (:class:`~nonholonomic.core.errors.InadmissibleReferenceError`) naming the first time at
            which ``|x_d1'| < 1e-6``.
        ArgumentError
            For a horizon that is not a positive finite number, a bad ``samples`` or bad parameters.

        Examples
        --------
        >>> ref = FlatReference(sp.sin(TIME), TIME, sp.Integer(0), sp.Integer(0))
        >>> ref.check_horizon(1.0)
        >>> ref.check_horizon(3.0)
        Traceback (most recent call last):
        ...
        nonholonomic.core.errors.InadmissibleReferenceError: reference: x_d1' = 0 at t = 1.5708 s ...

        A speed that touches zero between two samples without changing sign is found too:

        >>> touch = FlatReference(TIME**3 / 3 - TIME**2 / 2 + TIME / 4, TIME, sp.Integer(0), sp.Integer(0))
        >>> touch.check_horizon(1.0, samples=4)  # x_d1' = (t - 1/2)^2: zero at t = 0.5, between samples
        Traceback (most recent call last):
        ...
        nonholonomic.core.errors.InadmissibleReferenceError: reference: x_d1' = 0 at t = 0.5 s ...
        """
        where = f"{self.name}.check_horizon"
        t_final = check_final_time(t_final, "t_final", where=where)
        samples = check_integer(samples, "samples", where=where, minimum=2, maximum=MAX_SAMPLES)
        self._check_parameters(parameters, where)  # even when a caller's own kernel evaluates the signals
        if signals is not None:
            check_callable(signals, "signals", where=where, expected="a callable t -> (len(t), 22) signals")
        when = self._first_stop(t_final, parameters, samples, where, signals)
        if when is not None:
            raise InadmissibleReferenceError(
                f"{self.name}: x_d1' = 0 at t = {when:.5g} s (u_d1 = 0 is singular); the chained "
                "reference (4.2)-(4.3) is undefined there - choose a reference whose x_d1 keeps moving"
            )

    def _speed(
        self, parameters, where: str, signals=None
    ) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
        """``t -> (x_d1'(t), x_d1''(t))`` without the finiteness check of :meth:`signals`."""
        function = signals if signals is not None else self._speed_signals(parameters, where)
        index_speed = SIGNAL_NAMES.index("zd1_dot")
        index_rate = SIGNAL_NAMES.index("zd1_ddot")

        def speed(t):
            with np.errstate(all="ignore"):
                values = function(t)
            return values[..., index_speed], values[..., index_rate]

        return speed

    def _speed_signals(self, parameters, where: str) -> Callable[[np.ndarray], np.ndarray]:
        """``t -> signals`` (at least the blocks zd_dot and zd_ddot) without the finiteness check."""
        return self.signal_function(parameters)

    def _first_stop(self, t_final: float, parameters, samples: int, where: str, signals=None) -> float | None:
        """The first time in [0, t_final] where |x_d1'| < STOP_TOLERANCE (or is not finite), or None."""
        from scipy.optimize import brentq

        speed = self._speed(parameters, where, signals)
        times = np.linspace(0.0, t_final, samples)
        s, ds = speed(times)
        candidates = []
        bad = ~np.isfinite(s) | (np.abs(s) < STOP_TOLERANCE)
        if np.any(bad):
            candidates.append(float(times[np.argmax(bad)]))
        limit = candidates[0] if candidates else np.inf

        def scalar(k):
            return lambda t: float(speed(np.array([t]))[k][0])

        # a sign change of the speed: a root between two samples
        for k in np.nonzero(np.sign(s[:-1]) * np.sign(s[1:]) < 0)[0]:
            if times[k] >= limit:
                break
            candidates.append(brentq(scalar(0), times[k], times[k + 1], xtol=1e-12))
            break  # the first sign change is the first root of this kind
        # a sign change of the acceleration: an extremum of the speed, which may touch zero
        finite = np.isfinite(ds)
        for k in np.nonzero(finite[:-1] & finite[1:] & (np.sign(ds[:-1]) * np.sign(ds[1:]) < 0))[0]:
            if times[k] >= min(candidates, default=np.inf):
                break
            t_ext = brentq(scalar(1), times[k], times[k + 1], xtol=1e-12)
            value = scalar(0)(t_ext)
            if not (np.isfinite(value) and abs(value) >= STOP_TOLERANCE):
                candidates.append(t_ext)
                break
        return min(candidates) if candidates else None

    def __repr__(self) -> str:
        return f"FlatReference(name={self.name!r}, symbolic, parameters={self.parameters})"


class CallableReference(FlatReference):
    """A :class:`FlatReference` given by four callables ``f(t) -> (value, d/dt, d2/dt2)`` (no parameters).

    Built by :meth:`FlatReference.from_callables`; evaluated in numpy (it has no symbolic form, so it runs on
    the scipy path of :func:`~nonholonomic.sim.closed_loop.simulate_closed_loop`).

    Parameters
    ----------
    callables : tuple of callable
        The flat outputs x1, x3, x5, x6 with their first two derivatives.
    name : str, optional
        Used in messages.

    Examples
    --------
    >>> import numpy as np
    >>> ref = FlatReference.from_callables([lambda t: (t, np.ones_like(t), np.zeros_like(t))] +
    ...                                    [lambda t: (np.zeros_like(t),) * 3] * 3)
    >>> ref.is_symbolic, ref.chained_states([1.0]).round(6)
    (False, array([[1., 0., 0., 0., 0., 0.]]))
    """

    is_symbolic = False

    def __init__(self, callables: tuple[Callable, ...], *, name: str = "reference") -> None:
        if not isinstance(name, str):
            raise ArgumentTypeError("FlatReference.from_callables", "name", "a string", name)
        self.callables = tuple(callables)
        self.outputs = None
        self.parameters: dict[sp.Symbol, float] = {}
        self.name = name

    @property
    def structure_key(self) -> tuple:
        """A reference given by callables has no expressions to compile: always a :class:`TypeError`."""
        raise TypeError("a reference given by callables has no symbolic form to compile")

    @property
    def signal_expressions(self) -> sp.Matrix:
        """A reference given by callables has no symbolic form: always a :class:`TypeError`."""
        raise TypeError("a reference given by callables has no symbolic form")

    def _check_parameters(self, parameters, where: str) -> None:
        if parameters is not None and not isinstance(parameters, Mapping):
            raise ArgumentTypeError(where, "parameters", "a mapping (or None)", parameters)
        if parameters:
            raise ArgumentError(
                where, "parameters", "empty (a reference given by callables takes no parameters)", parameters
            )

    def signal_function(self, parameters: Mapping | None = None) -> Callable[[float], np.ndarray]:
        """``t -> signals`` (:meth:`signals`; a reference given by callables takes no parameters).

        Parameters
        ----------
        parameters : mapping, optional
            Must be empty.

        Returns
        -------
        callable

        Examples
        --------
        >>> import numpy as np
        >>> ref = FlatReference.from_callables([lambda t: (t, np.ones_like(t), np.zeros_like(t))] +
        ...                                    [lambda t: (np.zeros_like(t),) * 3] * 3)
        >>> ref.signal_function()(0.5).shape
        (22,)
        """
        self._check_parameters(parameters, f"{self.name}.signal_function")
        return self.signals

    def _signal_values(self, t: np.ndarray, parameters, where: str) -> np.ndarray:
        self._check_parameters(parameters, where)
        z, dz, ddz = self._values(t, where)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            x2 = dz[..., 1] / dz[..., 0]
            x4 = dz[..., 2] / dz[..., 0]
            u2 = (dz[..., 0] * ddz[..., 1] - dz[..., 1] * ddz[..., 0]) / dz[..., 0] ** 2
            u3 = (dz[..., 0] * ddz[..., 2] - dz[..., 2] * ddz[..., 0]) / dz[..., 0] ** 2
        states = np.stack([z[..., 0], x2, z[..., 1], x4, z[..., 2], z[..., 3]], axis=-1)
        inputs = np.stack([dz[..., 0], u2, u3, dz[..., 3]], axis=-1)
        return np.concatenate([states, inputs, z, dz, ddz], axis=-1)

    def _speed_signals(self, parameters, where: str) -> Callable[[np.ndarray], np.ndarray]:
        self._check_parameters(parameters, where)

        def function(t):
            _, dz, ddz = self._values(np.asarray(t, dtype=float), where)
            return np.concatenate([np.zeros((*dz.shape[:-1], 14)), dz, ddz], axis=-1)

        return function

    def _values(self, t: np.ndarray, where: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        columns = []
        for i, f in enumerate(self.callables):
            name = f"outputs[{i}]"
            value = f(t)
            if not isinstance(value, (tuple, list)) or len(value) != 3:
                count = len(value) if isinstance(value, (tuple, list)) else "not a tuple"
                raise ArgumentError(
                    where,
                    name,
                    "a callable returning (value, first derivative, second derivative)",
                    received_text=f"a callable returning {count}"
                    + (" values" if isinstance(count, int) else ""),
                )
            parts = [
                check_array(v, f"{name}(t)[{k}]", where=where, allow_empty=True) for k, v in enumerate(value)
            ]
            try:
                parts = np.broadcast_arrays(*parts, t)[:3]
            except ValueError:
                raise ArgumentError(
                    where,
                    name,
                    f"a callable returning arrays broadcastable to the shape of t {t.shape}",
                    received_text=f"shapes {[p.shape for p in parts]}",
                ) from None
            columns.append(parts)
        z = np.stack([c[0] for c in columns], axis=-1)
        dz = np.stack([c[1] for c in columns], axis=-1)
        ddz = np.stack([c[2] for c in columns], axis=-1)
        return z, dz, ddz

    def __repr__(self) -> str:
        return f"FlatReference(name={self.name!r}, callables, parameters={{}})"


def sinusoid(a: float = 1.0, omega: float = np.pi) -> FlatReference:
    """The seed's sinusoidal reference (4.7): ``x1 = t, x3 = a sin(omega t), x5 = 1, x6 = 0``.

    ``a`` and ``omega`` are parameters of the compiled reference, so changing them costs nothing.

    Parameters
    ----------
    a : float, optional
        Default amplitude of ``x3`` (parameter ``"a"``).
    omega : float, optional
        Default angular frequency [rad/s] (parameter ``"omega"``).

    Examples
    --------
    >>> import numpy as np
    >>> ref = sinusoid(a=1.0, omega=np.pi)
    >>> ref.chained_states([0.0]).round(6)  # seed eq. (4.10): (0, a omega, 0, 0, 1, 0)
    array([[0.      , 3.141593, 0.      , 0.      , 1.      , 0.      ]])
    >>> ref.chained_inputs([0.5], parameters={"a": 2.0}).round(6)  # u_d2 = -a omega^2 sin(omega t)
    array([[  1.      , -19.739209,   0.      ,   0.      ]])
    """
    a = check_scalar(a, "a", where="sinusoid")
    omega = check_scalar(omega, "omega", where="sinusoid")
    A, W = sp.symbols("a omega", real=True)
    t = TIME
    return FlatReference(
        t, A * sp.sin(W * t), sp.Integer(1), sp.Integer(0), parameters={A: a, W: omega}, name="sinusoid (4.7)"
    )
