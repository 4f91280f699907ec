"""What every controller of Chapter 4 provides."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
import sympy as sp

from ...core.errors import ArgumentError
from ...core.validation import check_hurwitz, check_integer
from ..trajectories import SIGNAL_NAMES, TIME

__all__ = [
    "CHAINED_INPUTS",
    "CHAINED_STATES",
    "SIGNALS",
    "Controller",
    "ControllerEvent",
    "chain_gains_from_poles",
    "chained_field",
    "check_poles",
]

#: Symbols of the chained state x1..x6 used in the laws.
CHAINED_STATES: tuple[sp.Symbol, ...] = sp.symbols("x1:7", real=True)
#: Symbols of the reference signals, by name (see :data:`nonholonomic.control.trajectories.SIGNAL_NAMES`).
SIGNALS: dict[str, sp.Symbol] = {name: sp.Symbol(name, real=True) for name in SIGNAL_NAMES}
#: Symbols of the four chained inputs u1..u4.
CHAINED_INPUTS: tuple[sp.Symbol, ...] = sp.symbols("u1:5", real=True)


@cache
def chained_field() -> sp.Matrix:
    """``G(x)`` of the (2, 2, 1) chained form (3.24) that the laws act on, in :data:`CHAINED_STATES`.

    Derived by :func:`nonholonomic.forms.chained_form`; ``G(x) u`` with :data:`CHAINED_INPUTS` is the plant.

    Returns
    -------
    sympy.Matrix
        Shape (6, 4).

    Examples
    --------
    >>> (chained_field() * sp.Matrix(CHAINED_INPUTS)).T
    Matrix([[u1, u2, u1*x2, u3, u1*x4, u4]])
    """
    from ...forms import chained_form

    chained = chained_form((2, 2, 1))
    return chained.G.xreplace(dict(zip(chained.states, CHAINED_STATES)))


@dataclass(frozen=True)
class ControllerEvent:
    """A configuration where the law is undefined: ``expression = 0``.

    The closed-loop simulation stops when ``expression`` crosses zero, and reports ``description``.

    Parameters
    ----------
    expression : sympy.Expr
        A scalar in the time, the chained state, the compensator state and the reference signals.
    description : str
        What happens there, for the user (for example ``"u_d1 = 0 (the gains blow up)"``).

    Examples
    --------
    >>> from nonholonomic.control.controllers import ApproximateLinearization
    >>> event = ApproximateLinearization().events()[0]
    >>> event.expression, event.description
    (ud1, 'u_d1 = 0 (the scheduled gains k3/u_d1, k5/u_d1 blow up)')
    """

    expression: sp.Expr
    description: str


class Controller:
    """Base class: a feedback law on the chained form, as sympy expressions.

    Subclasses set ``name``, ``compensator_states`` (names), ``needs_reference`` and implement
    :meth:`law`, :meth:`events` and :meth:`gain_values`.

    Examples
    --------
    A law that applies the reference inputs unchanged (open loop), written as a controller:

    >>> import sympy as sp
    >>> class Feedforward(Controller):
    ...     name = "feedforward"
    ...     def gain_values(self):
    ...         return {}
    ...     def law(self):
    ...         return sp.Matrix([SIGNALS[f"ud{i}"] for i in range(1, 5)]), sp.zeros(0, 1)
    >>> ctrl = Feedforward()
    >>> ctrl.law()[0].T
    Matrix([[ud1, ud2, ud3, ud4]])
    >>> ctrl.events(), ctrl.compensator_symbols, ctrl.time
    ((), (), t)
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
        """The compensator states ``xi`` as real sympy symbols, named by :attr:`compensator_states`."""
        return tuple(sp.Symbol(n, real=True) for n in self.compensator_states)

    @property
    def time(self) -> sp.Symbol:
        """The time symbol of the laws (:data:`nonholonomic.control.trajectories.TIME`)."""
        return TIME

    def gain_values(self) -> dict[sp.Symbol, float]:
        """Symbols of the law's parameters and their current values.

        The closed-loop code takes the gains as run-time arguments, so changing them does not recompile.

        Examples
        --------
        >>> from nonholonomic.control.controllers import DynamicExtension
        >>> DynamicExtension().gain_values()
        {kp1: 4.0, kp2: 4.0, kp3: 4.0, kp4: 4.0, kv1: 4.0, kv2: 4.0, kv3: 4.0, kv4: 4.0}
        >>> Controller().gain_values()
        Traceback (most recent call last):
        ...
        NotImplementedError
        """
        raise NotImplementedError

    def law(self) -> tuple[sp.Matrix, sp.Matrix]:
        """``(u, xi_dot)`` as sympy columns in t, x, xi, the signals and the gain symbols.

        ``u`` holds the four chained inputs; ``xi_dot`` the derivative of the compensator state
        (``len(compensator_states)`` rows, 0 for a static law).

        Examples
        --------
        >>> from nonholonomic.control.controllers import DynamicExtension
        >>> u, xi_dot = DynamicExtension().law()
        >>> u[0], u[3], xi_dot.shape
        (zeta1, zeta2, (2, 1))
        """
        raise NotImplementedError

    def events(self) -> tuple[ControllerEvent, ...]:
        """Where the law is undefined (none by default).

        Examples
        --------
        >>> Controller().events()
        ()
        >>> from nonholonomic.control.controllers import DynamicExtension
        >>> [event.expression for event in DynamicExtension().events()]
        [zeta1]
        """
        return ()

    def initial_compensator(self, signals0: np.ndarray) -> np.ndarray:
        """Default compensator state at t = 0 given the reference signals at t = 0.

        Parameters
        ----------
        signals0 : numpy.ndarray
            The reference signals at t = 0, in the order of
            :data:`nonholonomic.control.trajectories.SIGNAL_NAMES` (22 values).

        Returns
        -------
        numpy.ndarray
            One value per compensator state; zeros unless a subclass knows better.

        Examples
        --------
        >>> import numpy as np
        >>> Controller().initial_compensator(np.zeros(22))
        array([], dtype=float64)
        """
        return np.zeros(len(self.compensator_states))


def check_poles(poles, count: int, name: str = "poles", *, where: str, layout: str = "") -> np.ndarray:
    """``count`` finite complex poles as an array (strings, None and NaN refused).

    Parameters
    ----------
    poles : array_like
        The poles to check (real or complex numbers).
    count : int
        How many there must be.
    name : str, optional
        The argument's name in error messages.
    where : str
        The function named in error messages.
    layout : str, optional
        Appended to the expected text of the error message, to say how the poles are grouped
        (for example ``" (x1 | x2, x3 | x4, x5 | x6)"``).

    Returns
    -------
    numpy.ndarray
        The poles as a 1-D complex array of length ``count``.

    Raises
    ------
    ArgumentError
        For anything but ``count`` finite numbers.

    Examples
    --------
    >>> check_poles([-2, -2], 2, where="f")
    array([-2.+0.j, -2.+0.j])
    >>> check_poles(["a", "b"], 2, where="f")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: f: poles must be 2 finite complex numbers; got ['a', 'b']
    """
    expected = f"{count} finite complex numbers{layout}"
    if poles is None or isinstance(poles, (str, bytes, dict, set)):
        raise ArgumentError(where, name, expected, poles)
    try:
        p = np.atleast_1d(np.asarray(poles))
        if p.dtype.kind not in "iufc" or p.ndim != 1:
            raise TypeError
        p = p.astype(complex)
    except (TypeError, ValueError):
        raise ArgumentError(where, name, expected, poles) from None
    if p.size != count:
        raise ArgumentError(where, name, expected, received_text=f"{p.size} (give {count} poles{layout})")
    if not np.all(np.isfinite(p)):
        raise ArgumentError(where, name, expected, poles)
    return p


def chain_gains_from_poles(poles, *, integrators: int, where: str = "chain_gains_from_poles") -> np.ndarray:
    """Gains placing the poles of a chain of ``integrators`` integrators (python-control).

    The chain ``w_1' = v, w_k' = w_{k-1}`` in companion form, with ``v = -K w``; the closed-loop
    characteristic polynomial is ``prod (s - p_i)``.  Uses :func:`control.acker`, which accepts
    repeated poles (:func:`control.place` refuses a pole repeated more than rank(B) = 1 times).
    The gains are checked finite and Hurwitz: poles so large that the coefficients overflow (about
    ``|p| > 1e150``) are refused, never turned into ``nan`` gains.

    Parameters
    ----------
    poles : array_like
        ``integrators`` poles in the open left half-plane, complex ones with their conjugates.
    integrators : int
        The length of the chain (at least 1).
    where : str, optional
        The function named in error messages.

    Returns
    -------
    numpy.ndarray
        The gains ``K`` (``integrators`` floats), the coefficients of ``prod (s - p_i)`` after the
        leading one.

    Raises
    ------
    ArgumentError
        For a pole with non-negative real part, complex poles without their conjugate, the
        wrong number of poles, or gains that are not finite and Hurwitz.

    Examples
    --------
    >>> chain_gains_from_poles([-2, -2], integrators=2)  # s^2 + 4 s + 4
    array([4., 4.])
    >>> chain_gains_from_poles([-1 + 1j, -1 - 1j], integrators=2)
    array([2., 2.])
    >>> chain_gains_from_poles([-1e300, -1e300], integrators=2)
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: chain_gains_from_poles: poles must give finite Hurwitz gains ...
    """
    import control

    integrators = check_integer(integrators, "integrators", where=where, minimum=1)
    poles = check_poles(poles, integrators, where=where)
    if np.any(poles.real >= 0):
        bad = [complex(p) for p in poles if p.real >= 0]
        raise ArgumentError(
            where,
            "poles",
            "in the open left half-plane (every pole must have a negative real part for stability)",
            bad,
        )
    if not np.allclose(np.sort_complex(poles), np.sort_complex(poles.conj())):
        raise ArgumentError(
            where,
            "poles",
            "real or in conjugate pairs (complex poles must come with their conjugates within a chain)",
            [complex(p) for p in poles],
        )
    A = np.eye(integrators, k=-1)
    B = np.zeros((integrators, 1))
    B[0, 0] = 1.0
    with np.errstate(all="ignore"):
        K = np.real_if_close(control.acker(A, B, poles)).astype(float).ravel()
    return check_hurwitz(K, "poles", where=where, received=[complex(p) for p in poles])
