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

from .numeric import compile_matrix

__all__ = [
    "SIGNAL_NAMES",
    "TIME",
    "FlatReference",
    "ReferenceError",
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

#: ``|x1'|`` below this value counts as a stop of the reference (u_d1 = 0 is singular).
STOP_TOLERANCE = 1e-6


_EXPRESSIONS: dict[tuple, sp.Matrix] = {}
_COMPILED: dict[tuple, object] = {}


class ReferenceError(ValueError):
    """A reference that is not admissible (for example x_d1' = 0 somewhere in the horizon)."""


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


class FlatReference:
    """A reference for the chained form (2, 2, 1) from its flat outputs (seed §4.2).

    Parameters
    ----------
    x1, x3, x5, x6 : sympy expressions of :data:`TIME`
        The flat outputs; they may contain parameter symbols.
    parameters : mapping of sympy.Symbol to float, optional
        Parameters and their default values (for example the amplitude and frequency).
    name : str, optional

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
        outputs = tuple(sp.sympify(e) for e in (x1, x3, x5, x6))
        self.parameters = {p: float(v) for p, v in (parameters or {}).items()}
        allowed = {TIME, *self.parameters}
        for label, e in zip(("x1", "x3", "x5", "x6"), outputs):
            stray = e.free_symbols - allowed
            if stray:
                raise ValueError(
                    f"flat output {label} depends on {sorted(map(str, stray))}, "
                    "which are neither t nor parameters"
                )
        self.outputs = outputs
        self.name = name
        self._callables: Sequence[Callable] | None = None

    @classmethod
    def from_callables(
        cls, outputs: Sequence[Callable[[np.ndarray], tuple]], *, name: str = "reference"
    ) -> FlatReference:
        """A reference from four callables ``f(t) -> (value, first derivative, second derivative)``.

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
        if len(outputs) != 4 or not all(callable(f) for f in outputs):
            raise TypeError("give four callables for the flat outputs (x1, x3, x5, x6)")
        ref = cls(sp.Integer(0), sp.Integer(0), sp.Integer(0), sp.Integer(0), name=name)
        ref._callables = tuple(outputs)
        return ref

    # ------------------------------------------------------------------ symbolic views
    @property
    def is_symbolic(self) -> bool:
        """True for a reference given by sympy expressions."""
        return self._callables is None

    @property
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
        if not self.is_symbolic:
            raise TypeError("a reference given by callables has no symbolic form to compile")
        return self._key

    @property
    def signal_expressions(self) -> sp.Matrix:
        """The 22 signals (see :data:`SIGNAL_NAMES`) as sympy expressions of ``t``."""
        if not self.is_symbolic:
            raise TypeError("a reference given by callables has no symbolic form")
        key = self._key
        if key not in _EXPRESSIONS:
            _EXPRESSIONS[key] = _signal_expressions(self.outputs)
        return _EXPRESSIONS[key]

    @cached_property
    def _compiled(self):
        # references with the same outputs share one compiled function (widgets rebuild them often)
        key = self._key
        if key not in _COMPILED:
            _COMPILED[key] = compile_matrix(self.signal_expressions, (TIME, *self.parameters))
        return _COMPILED[key]

    def _parameter_vector(self, parameters: Mapping | None) -> np.ndarray:
        values = dict(self.parameters)
        for key, value in (parameters or {}).items():
            match = [p for p in self.parameters if p == key or str(p) == str(key)]
            if not match:
                raise ValueError(f"{self.name} has no parameter {key!r}")
            values[match[0]] = float(value)
        return np.array([values[p] for p in self.parameters], dtype=float)

    # ------------------------------------------------------------------ numeric evaluation
    def signal_function(self, parameters: Mapping | None = None) -> Callable[[float], np.ndarray]:
        """A fast function ``t -> signals`` with the parameters resolved once (for integrators)."""
        if not self.is_symbolic:
            if parameters:
                raise ValueError("a reference given by callables takes no parameters")
            return self.signals
        p = self._parameter_vector(parameters)
        compiled = self._compiled

        def evaluate(t):
            t = np.asarray(t, dtype=float)
            if t.ndim == 0:
                return compiled(np.concatenate(([float(t)], p)))[:, 0]
            args = np.concatenate([t[..., None], np.broadcast_to(p, (*t.shape, p.size))], axis=-1)
            return compiled(args)[..., 0]

        return evaluate

    def signals(self, t, *, parameters: Mapping | None = None) -> np.ndarray:
        """The signal vector at times ``t`` (scalar -> (22,), array (T,) -> (T, 22))."""
        t = np.asarray(t, dtype=float)
        if self.is_symbolic:
            return self.signal_function(parameters)(t)
        if parameters:
            raise ValueError("a reference given by callables takes no parameters")
        values = [
            np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in f(t)), t)[:3] for f in self._callables
        ]
        z = np.stack([v[0] for v in values], axis=-1)
        dz = np.stack([v[1] for v in values], axis=-1)
        ddz = np.stack([v[2] for v in values], axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            x2 = dz[..., 1] / dz[..., 0]
            x4 = dz[..., 2] / dz[..., 0]
            u2 = (dz[..., 0] * ddz[..., 1] - dz[..., 1] * ddz[..., 0]) / dz[..., 0] ** 2
            u3 = (dz[..., 0] * ddz[..., 2] - dz[..., 2] * ddz[..., 0]) / dz[..., 0] ** 2
        states = np.stack([z[..., 0], x2, z[..., 1], x4, z[..., 2], z[..., 3]], axis=-1)
        inputs = np.stack([dz[..., 0], u2, u3, dz[..., 3]], axis=-1)
        return np.concatenate([states, inputs, z, dz, ddz], axis=-1)

    def chained_states(self, t, *, parameters: Mapping | None = None) -> np.ndarray:
        """x_d(t) of seed eq. (4.2), shape (T, 6)."""
        return np.atleast_2d(self.signals(t, parameters=parameters))[..., 0:6]

    def chained_inputs(self, t, *, parameters: Mapping | None = None) -> np.ndarray:
        """u_d(t) of seed eq. (4.3), shape (T, 4)."""
        return np.atleast_2d(self.signals(t, parameters=parameters))[..., 6:10]

    def original_states(self, t, *, parameters: Mapping | None = None) -> np.ndarray:
        """q_d(t) = (x, y, z, phi, theta, psi) through the inverse chained map (seed eq. (4.4))."""
        from .forms import auv_chained

        return auv_chained().from_chained(self.chained_states(t, parameters=parameters))

    def original_inputs(self, t, *, parameters: Mapping | None = None) -> np.ndarray:
        """v_d(t) = (v, wx, wy, wz) through the inverse input map (seed eq. (4.5))."""
        from .forms import auv_chained

        q = self.original_states(t, parameters=parameters)
        return auv_chained().inputs_from_chained(q, self.chained_inputs(t, parameters=parameters))

    def check_horizon(
        self, t_final: float, *, parameters: Mapping | None = None, samples: int = 4001
    ) -> None:
        """Refuse a reference with ``x_d1' = 0`` somewhere in ``[0, t_final]`` (u_d1 = 0 is singular).

        Raises
        ------
        ReferenceError
            Naming the first time at which ``|x_d1'| < 1e-6`` (exact root from sympy when available).

        Examples
        --------
        >>> ref = FlatReference(sp.sin(TIME), TIME, sp.Integer(0), sp.Integer(0))
        >>> ref.check_horizon(1.0)
        >>> ref.check_horizon(3.0)
        Traceback (most recent call last):
        ...
        nonholonomic.trajectories.ReferenceError: reference: x_d1' = 0 at t = 1.5708 s ...
        """
        if not (np.isfinite(t_final) and t_final > 0):
            raise ValueError(f"the horizon must be positive; got {t_final!r}")
        times = np.linspace(0.0, t_final, samples)
        speed = self.signals(times, parameters=parameters)[:, 6]
        bad = ~np.isfinite(speed) | (np.abs(speed) < STOP_TOLERANCE)
        sign_change = np.nonzero(np.sign(speed[:-1]) * np.sign(speed[1:]) < 0)[0]
        candidates = []
        if np.any(bad):
            candidates.append(times[np.argmax(bad)])
        if sign_change.size:
            k = sign_change[0]
            t0, t1, s0, s1 = times[k], times[k + 1], speed[k], speed[k + 1]
            candidates.append(t0 - s0 * (t1 - t0) / (s1 - s0))
        if candidates:
            when = min(candidates)
            raise ReferenceError(
                f"{self.name}: x_d1' = 0 at t = {when:.5g} s (u_d1 = 0 is singular); the chained "
                "reference (4.2)-(4.3) is undefined there - choose a reference whose x_d1 keeps moving"
            )

    def __repr__(self) -> str:
        kind = "symbolic" if self.is_symbolic else "callables"
        return f"FlatReference(name={self.name!r}, {kind}, parameters={self.parameters})"


def sinusoid(a: float = 1.0, omega: float = np.pi) -> FlatReference:
    """The seed's sinusoidal reference (4.7): ``x1 = t, x3 = a sin(omega t), x5 = 1, x6 = 0``.

    ``a`` and ``omega`` are parameters of the compiled reference, so changing them costs nothing.

    Examples
    --------
    >>> import numpy as np
    >>> ref = sinusoid(a=1.0, omega=np.pi)
    >>> ref.chained_states([0.0]).round(6)  # seed eq. (4.10): (0, a omega, 0, 0, 1, 0)
    array([[0.      , 3.141593, 0.      , 0.      , 1.      , 0.      ]])
    >>> ref.chained_inputs([0.5], parameters={"a": 2.0}).round(6)  # u_d2 = -a omega^2 sin(omega t)
    array([[  1.      , -19.739209,   0.      ,   0.      ]])
    """
    if not (np.isfinite(a) and np.isfinite(omega)):
        raise ValueError("a and omega must be finite")
    A, W = sp.symbols("a omega", real=True)
    t = TIME
    return FlatReference(
        t, A * sp.sin(W * t), sp.Integer(1), sp.Integer(0), parameters={A: a, W: omega}, name="sinusoid (4.7)"
    )
