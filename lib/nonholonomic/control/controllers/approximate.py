"""Tracking by approximate linearization of the chained form (seed §4.3, eq. (4.11)-(4.19)).

Linearizing the chained form about the reference gives the LTV error system (4.14),

    e' = A(t) e + B(t) u_e,   A = u_d1 (E_32 + E_54),   B = [e1 + x_d2 e3 + x_d4 e5, e2, e4, e6],

and the law (4.17) divides k3 and k5 by u_d1 so that the closed-loop matrix (4.19) has the
*constant* characteristic polynomial ``(s + k1)(s^2 + k2 s + k3)(s^2 + k4 s + k5)(s + k6)`` for every
``u_d1 != 0``.  The gains are placed chain by chain with python-control (:func:`control.acker`,
which accepts the seed's six coincident poles at -2).

Seed erratum: (4.19) prints ``+k1``, ``+x_d2 k1``, ``+x_d4 k1`` and ``+k6``; ``A - B K`` has
``-k1``, ``-x_d2 k1``, ``-x_d4 k1`` and ``-k6`` (the printed matrix is unstable).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import sympy as sp

from ...core.errors import ArgumentError, ArgumentTypeError
from ...core.validation import check_array
from .base import CHAINED_STATES, SIGNALS, Controller, ControllerEvent, chain_gains_from_poles, check_poles

__all__ = ["ApproximateLinearization"]

_GAINS = sp.symbols("k1:7", real=True)


class ApproximateLinearization(Controller):
    """The LTV tracker of seed eq. (4.16)-(4.18) with gains from poles.

    Parameters
    ----------
    poles : sequence of 6 complex, optional
        Closed-loop poles, assigned in order to the chains: ``[x1 | x2, x3 | x4, x5 | x6]``.
        Default: the seed's six poles at -2.
    gains : sequence of 6 float, optional
        ``(k1, ..., k6)`` directly, instead of poles (each chain must be Hurwitz).

    Examples
    --------
    >>> ctrl = ApproximateLinearization()
    >>> ctrl.gains  # seed §4.3.1: k1 = k6 = 2, k2 = k3 = k4 = k5 = 4
    array([2., 4., 4., 4., 4., 2.])
    >>> ApproximateLinearization(poles=[-1, -2, -3, -1, -1, 0.5])
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: ApproximateLinearization: poles must be in the open left ...
    >>> ApproximateLinearization(poles=[-1e300] * 6)  # the gains would overflow to inf and nan
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: ApproximateLinearization: poles must give finite Hurwitz gains ...
    """

    name = "approximate linearization"

    def __init__(self, poles: Sequence[complex] | None = None, *, gains: Sequence[float] | None = None):
        where = "ApproximateLinearization"
        if poles is not None and gains is not None:
            raise ArgumentError(where, "poles, gains", "given one at a time (give poles or gains, not both)")
        if gains is not None:
            k = check_array(
                gains, "gains", where=where, shape=(6,), labels=("k1", "k2", "k3", "k4", "k5", "k6")
            )
            if not np.all(k > 0):
                raise ArgumentError(
                    where,
                    "gains",
                    "positive (the chains are Hurwitz only if k1, k6 > 0 and k2, k3, k4, k5 > 0)",
                    k.tolist(),
                )
            with np.errstate(all="ignore"):
                poles_k = self._poles_from_gains(k)
            if not np.all(np.isfinite(poles_k)):
                raise ArgumentError(
                    where, "gains", "small enough for finite poles (below about 1e150)", k.tolist()
                )
            self.poles = poles_k
            self.gains = k
        else:
            layout = " (x1 | x2, x3 | x4, x5 | x6)"
            p = check_poles([-2.0] * 6 if poles is None else poles, 6, where=where, layout=layout)
            self.poles = p
            self.gains = np.concatenate(
                [
                    chain_gains_from_poles(p[0:1], integrators=1, where=where),
                    chain_gains_from_poles(p[1:3], integrators=2, where=where),
                    chain_gains_from_poles(p[3:5], integrators=2, where=where),
                    chain_gains_from_poles(p[5:6], integrators=1, where=where),
                ]
            )

    @staticmethod
    def _poles_from_gains(k: np.ndarray) -> np.ndarray:
        return np.concatenate(
            [[-k[0]], np.roots([1, k[1], k[2]]), np.roots([1, k[3], k[4]]), [-k[5]]]
        ).astype(complex)

    def gain_values(self) -> dict[sp.Symbol, float]:
        """The gain symbols ``k1..k6`` of the law and their values.

        Examples
        --------
        >>> ApproximateLinearization().gain_values()
        {k1: 2.0, k2: 4.0, k3: 4.0, k4: 4.0, k5: 4.0, k6: 2.0}
        """
        return dict(zip(_GAINS, self.gains.tolist()))

    def law(self) -> tuple[sp.Matrix, sp.Matrix]:
        """``(u, xi_dot)``: the law (4.16)-(4.17) ``u = u_d - K(t) (x - x_d)``, and no compensator.

        Returns
        -------
        u : sympy.Matrix
            The four chained inputs, in the chained state, the reference signals and ``k1..k6``.
        xi_dot : sympy.Matrix
            An empty 0 x 1 column (the law is static).

        Examples
        --------
        >>> u, xi_dot = ApproximateLinearization().law()
        >>> u[0]
        -k1*(x1 - xd1) + ud1
        >>> u[1]
        -k2*(x2 - xd2) - k3*(x3 - xd3)/ud1 + ud2
        >>> xi_dot.shape
        (0, 1)
        """
        x = sp.Matrix(CHAINED_STATES)
        xd = sp.Matrix([SIGNALS[f"xd{i}"] for i in range(1, 7)])
        ud = sp.Matrix([SIGNALS[f"ud{i}"] for i in range(1, 5)])
        e = x - xd
        k1, k2, k3, k4, k5, k6 = _GAINS
        ud1 = SIGNALS["ud1"]
        ue = sp.Matrix(
            [-k1 * e[0], -k2 * e[1] - k3 / ud1 * e[2], -k4 * e[3] - k5 / ud1 * e[4], -k6 * e[5]]
        )  # seed eq. (4.17)
        return ud + ue, sp.zeros(0, 1)

    def events(self) -> tuple[ControllerEvent, ...]:
        """Where the law is undefined: ``u_d1 = 0`` (the scheduled gains divide by it).

        Examples
        --------
        >>> [event.expression for event in ApproximateLinearization().events()]
        [ud1]
        """
        return (ControllerEvent(SIGNALS["ud1"], "u_d1 = 0 (the scheduled gains k3/u_d1, k5/u_d1 blow up)"),)

    # ------------------------------------------------------------------ analysis
    @staticmethod
    def error_dynamics() -> tuple[sp.Matrix, sp.Matrix]:
        """A(t), B(t) of the linearized error system (seed eq. (4.14)), in the signals.

        Examples
        --------
        >>> A, B = ApproximateLinearization.error_dynamics()
        >>> A[2, 1], A[4, 3], A.shape
        (ud1, ud1, (6, 6))
        >>> B[:, 0].T
        Matrix([[1, 0, xd2, 0, xd4, 0]])
        """
        ud1, xd2, xd4 = SIGNALS["ud1"], SIGNALS["xd2"], SIGNALS["xd4"]
        A = sp.zeros(6, 6)
        A[2, 1] = ud1
        A[4, 3] = ud1
        B = sp.Matrix(
            [[1, 0, 0, 0], [0, 1, 0, 0], [xd2, 0, 0, 0], [0, 0, 1, 0], [xd4, 0, 0, 0], [0, 0, 0, 1]]
        )
        return A, B

    @staticmethod
    def gain_matrix() -> sp.Matrix:
        """K(t) with ``u_e = -K e`` (seed eq. (4.18)), in the gain symbols and u_d1.

        Examples
        --------
        >>> ApproximateLinearization.gain_matrix()[1, :]
        Matrix([[0, k2, k3/ud1, 0, 0, 0]])
        """
        k1, k2, k3, k4, k5, k6 = _GAINS
        ud1 = SIGNALS["ud1"]
        return sp.Matrix(
            [
                [k1, 0, 0, 0, 0, 0],
                [0, k2, k3 / ud1, 0, 0, 0],
                [0, 0, 0, k4, k5 / ud1, 0],
                [0, 0, 0, 0, 0, k6],
            ]
        )

    @classmethod
    def closed_loop_matrix(cls) -> sp.Matrix:
        """``A - B K`` (the corrected seed eq. (4.19)).

        Examples
        --------
        >>> M = ApproximateLinearization.closed_loop_matrix()
        >>> M[0, 0], M[2, 0], M[5, 5]  # -k1, -x_d2 k1, -k6: the seed prints +k1, +x_d2 k1, +k6
        (-k1, -k1*xd2, -k6)
        """
        A, B = cls.error_dynamics()
        return A - B * cls.gain_matrix()

    @classmethod
    def characteristic_polynomial(cls, s: sp.Symbol | None = None) -> sp.Expr:
        """``det(s I - (A - B K))``, factored: free of u_d1 and of the reference.

        Parameters
        ----------
        s : sympy.Symbol, optional
            The Laplace variable (default ``Symbol("s")``).

        Raises
        ------
        ArgumentTypeError
            If ``s`` is neither a sympy Symbol nor None.

        Examples
        --------
        >>> ApproximateLinearization.characteristic_polynomial()
        (k1 + s)*(k6 + s)*(k2*s + k3 + s**2)*(k4*s + k5 + s**2)
        >>> import sympy as sp
        >>> ApproximateLinearization.characteristic_polynomial(sp.Symbol("lam"))
        (k1 + lam)*(k6 + lam)*(k2*lam + k3 + lam**2)*(k4*lam + k5 + lam**2)
        """
        if s is not None and not isinstance(s, sp.Symbol):
            raise ArgumentTypeError("characteristic_polynomial", "s", "a sympy Symbol (or None)", s)
        s = sp.Symbol("s") if s is None else s
        M = s * sp.eye(6) - cls.closed_loop_matrix()
        return sp.factor(sp.cancel(M.det()))

    def __repr__(self) -> str:
        return f"ApproximateLinearization(gains={self.gains.round(6).tolist()})"
