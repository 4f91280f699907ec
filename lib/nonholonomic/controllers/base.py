"""What every controller of Chapter 4 provides."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..trajectories import SIGNAL_NAMES, TIME

__all__ = ["CHAINED_STATES", "SIGNALS", "Controller", "ControllerEvent", "chain_gains_from_poles"]

#: Symbols of the chained state x1..x6 used in the laws.
CHAINED_STATES: tuple[sp.Symbol, ...] = sp.symbols("x1:7", real=True)
#: Symbols of the reference signals, by name (see :data:`nonholonomic.trajectories.SIGNAL_NAMES`).
SIGNALS: dict[str, sp.Symbol] = {name: sp.Symbol(name, real=True) for name in SIGNAL_NAMES}


@dataclass(frozen=True)
class ControllerEvent:
    """A configuration where the law is undefined: ``expression = 0``."""

    expression: sp.Expr
    description: str


class Controller:
    """Base class: a feedback law on the chained form, as sympy expressions.

    Subclasses set ``name``, ``compensator_states`` (names), ``needs_reference`` and implement
    :meth:`law`, :meth:`events` and :meth:`gain_values`.
    """

    name = "controller"
    compensator_states: tuple[str, ...] = ()
    needs_reference = True

    @property
    def structure_key(self) -> tuple:
        """What determines the law's *expressions* (gains aside): the key of its compiled closed loops.

        Controllers with equal keys share compiled code; a subclass whose law changes with an option
        (a variant, a saturation) includes that option.
        """
        return (type(self).__module__, type(self).__qualname__)

    @property
    def compensator_symbols(self) -> tuple[sp.Symbol, ...]:
        return tuple(sp.Symbol(n, real=True) for n in self.compensator_states)

    @property
    def time(self) -> sp.Symbol:
        return TIME

    def gain_values(self) -> dict[sp.Symbol, float]:
        """Symbols of the law's parameters and their current values."""
        raise NotImplementedError

    def law(self) -> tuple[sp.Matrix, sp.Matrix]:
        """``(u, xi_dot)`` as sympy columns in t, x, xi, the signals and the gain symbols."""
        raise NotImplementedError

    def events(self) -> tuple[ControllerEvent, ...]:
        """Where the law is undefined."""
        return ()

    def initial_compensator(self, signals0: np.ndarray) -> np.ndarray:
        """Default compensator state at t = 0 given the reference signals at t = 0."""
        return np.zeros(len(self.compensator_states))


def chain_gains_from_poles(poles, *, integrators: int) -> np.ndarray:
    """Gains placing the poles of a chain of ``integrators`` integrators (python-control).

    The chain ``w_1' = v, w_k' = w_{k-1}`` in companion form, with ``v = -K w``; the closed-loop
    characteristic polynomial is ``prod (s - p_i)``.  Uses :func:`control.acker`, which accepts
    repeated poles (:func:`control.place` refuses a pole repeated more than rank(B) = 1 times).

    Raises
    ------
    ValueError
        For a pole with non-negative real part, complex poles without their conjugate, or the
        wrong number of poles.

    Examples
    --------
    >>> chain_gains_from_poles([-2, -2], integrators=2)  # s^2 + 4 s + 4
    array([4., 4.])
    >>> chain_gains_from_poles([-1 + 1j, -1 - 1j], integrators=2)
    array([2., 2.])
    """
    import control

    poles = np.atleast_1d(np.asarray(poles, dtype=complex))
    if poles.size != integrators:
        raise ValueError(f"a chain of {integrators} integrators needs {integrators} poles; got {poles.size}")
    if not np.all(np.isfinite(poles)):
        raise ValueError("poles must be finite")
    if np.any(poles.real >= 0):
        raise ValueError(f"every pole must have a negative real part for stability; got {poles.tolist()}")
    if not np.allclose(np.sort_complex(poles), np.sort_complex(poles.conj())):
        raise ValueError(
            f"complex poles must come with their conjugates within a chain; got {poles.tolist()}"
        )
    A = np.eye(integrators, k=-1)
    B = np.zeros((integrators, 1))
    B[0, 0] = 1.0
    K = np.real_if_close(control.acker(A, B, poles)).astype(float).ravel()
    return K
