"""Exact linearization of the chained form by dynamic extension (seed §4.4, eq. (4.22)-(4.32)).

With the flat outputs ``z = (x1, x3, x5, x6)``, ``z' = H(x) u`` has the singular decoupling matrix
(4.23) (u2, u3 do not appear): static feedback cannot linearize.  Adding integrators on u1 and u4,
``u1 = zeta1, u4 = zeta2, zeta1' = r1, zeta2' = r4`` (4.26), gives

    z'' = D(x, zeta) (r1, u2, u3, r4),
    D = [[1, 0, 0, 0], [x2, zeta1, 0, 0], [x4, 0, zeta1, 0], [0, 0, 0, 1]],

with ``det D = zeta1^2``: invertible while ``zeta1 != 0``.  The closed loop is four decoupled double
integrators ``z'' = r`` (4.28) (8 = 6 + 2 states: full-state linearization), and the PD law (4.30)
makes the output error obey ``e'' + k_v e' + k_p e = 0``.

Seed errata: (4.26) and (4.29) write ``zeta1 = u1'`` for ``zeta1' = u1'``; (4.27) has ``x4' u1``
for ``x4' zeta1``; §4.4.3 speaks of "six coincident closed-loop poles" although the linear closed loop
has eight (two per output); (4.32) writes ``y_d(t0)/x_d'(t0)`` for ``y_d'(t0)/x_d'(t0)``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import sympy as sp

from .base import (
    CHAINED_STATES,
    SIGNALS,
    Controller,
    ControllerEvent,
    chain_gains_from_poles,
    chained_field,
    check_poles,
)

__all__ = ["DynamicExtension"]

_KP = sp.symbols("kp1:5", real=True)
_KV = sp.symbols("kv1:5", real=True)


class DynamicExtension(Controller):
    """The dynamic compensator (4.26)-(4.29) with the PD tracking law (4.30).

    Parameters
    ----------
    poles : sequence of 8 complex, optional
        Two poles per output ``(z1 | z2 | z3 | z4)``; default all at -2 (the seed's choice, which
        gives ``k_v = k_p = 4``).

    Examples
    --------
    >>> ctrl = DynamicExtension()
    >>> ctrl.kp, ctrl.kv
    (array([4., 4., 4., 4.]), array([4., 4., 4., 4.]))
    >>> DynamicExtension.decoupling_determinant()
    zeta1**2
    """

    name = "dynamic extension"
    compensator_states = ("zeta1", "zeta2")

    def __init__(self, poles: Sequence[complex] | None = None) -> None:
        where = "DynamicExtension"
        layout = ", two per output (z1 | z2 | z3 | z4)"
        p = check_poles([-2.0] * 8 if poles is None else poles, 8, where=where, layout=layout)
        gains = [chain_gains_from_poles(p[2 * i : 2 * i + 2], integrators=2, where=where) for i in range(4)]
        self.poles = p
        self.kv = np.array([g[0] for g in gains])
        self.kp = np.array([g[1] for g in gains])

    def gain_values(self) -> dict[sp.Symbol, float]:
        """The PD gains ``kp1..kp4``, ``kv1..kv4`` of the law (4.30) and their values.

        Examples
        --------
        >>> DynamicExtension(poles=[-1, -2] * 4).gain_values()
        {kp1: 2.0, kp2: 2.0, kp3: 2.0, kp4: 2.0, kv1: 3.0, kv2: 3.0, kv3: 3.0, kv4: 3.0}
        """
        return {**dict(zip(_KP, self.kp.tolist())), **dict(zip(_KV, self.kv.tolist()))}

    @staticmethod
    def outputs() -> sp.Matrix:
        """The linearizing outputs ``z = (x1, x3, x5, x6)`` (seed eq. (4.22)).

        Examples
        --------
        >>> DynamicExtension.outputs().T
        Matrix([[x1, x3, x5, x6]])
        """
        x = CHAINED_STATES
        return sp.Matrix([x[0], x[2], x[4], x[5]])

    @staticmethod
    def static_decoupling_matrix() -> sp.Matrix:
        """H(x) of ``z' = H(x) u`` (seed eq. (4.23)); singular (rank 2).

        Examples
        --------
        >>> H = DynamicExtension.static_decoupling_matrix()
        >>> H
        Matrix([
        [ 1, 0, 0, 0],
        [x2, 0, 0, 0],
        [x4, 0, 0, 0],
        [ 0, 0, 0, 1]])
        >>> H.rank()
        2
        """
        return DynamicExtension.outputs().jacobian(CHAINED_STATES) * chained_field()

    @staticmethod
    def decoupling_matrix() -> sp.Matrix:
        """D(x, zeta) of ``z'' = D (r1, u2, u3, r4)`` (seed eq. (4.27)), derived by differentiation.

        Examples
        --------
        >>> DynamicExtension.decoupling_matrix()
        Matrix([
        [ 1,     0,     0, 0],
        [x2, zeta1,     0, 0],
        [x4,     0, zeta1, 0],
        [ 0,     0,     0, 1]])
        """
        from .extension import extended_system, output_derivatives

        _, inputs, _ = extended_system()  # (x, zeta), (r1, u2, u3, r4), u1 = zeta1, u4 = zeta2
        return output_derivatives()[2].jacobian(inputs)

    @classmethod
    def decoupling_determinant(cls) -> sp.Expr:
        """``det D = zeta1^2``: the compensator is singular where zeta1 = u1 = 0.

        Examples
        --------
        >>> DynamicExtension.decoupling_determinant()
        zeta1**2
        """
        return sp.factor(cls.decoupling_matrix().det())

    def law(self) -> tuple[sp.Matrix, sp.Matrix]:
        """``(u, xi_dot)``: the inputs (4.29) and the compensator ``zeta' = (r1, r4)`` with the PD law (4.30).

        Returns
        -------
        u : sympy.Matrix
            ``(zeta1, (r2 - x2 r1)/zeta1, (r3 - x4 r1)/zeta1, zeta2)``.
        xi_dot : sympy.Matrix
            ``(r1, r4)``, with ``r_i = z_di'' + k_vi (z_di' - z_i') + k_pi (z_di - z_i)``.

        Examples
        --------
        >>> u, xi_dot = DynamicExtension().law()
        >>> u[0], u[3]
        (zeta1, zeta2)
        >>> xi_dot[0]
        kp1*(-x1 + zd1) + kv1*(zd1_dot - zeta1) + zd1_ddot
        """
        x = CHAINED_STATES
        zeta1, zeta2 = self.compensator_symbols
        z = self.outputs()
        zdot = sp.Matrix([zeta1, x[1] * zeta1, x[3] * zeta1, zeta2])
        zd = sp.Matrix([SIGNALS[f"zd{i}"] for i in range(1, 5)])
        zd_dot = sp.Matrix([SIGNALS[f"zd{i}_dot"] for i in range(1, 5)])
        zd_ddot = sp.Matrix([SIGNALS[f"zd{i}_ddot"] for i in range(1, 5)])
        r = sp.Matrix(
            [zd_ddot[i] + _KV[i] * (zd_dot[i] - zdot[i]) + _KP[i] * (zd[i] - z[i]) for i in range(4)]
        )  # seed eq. (4.30)
        u = sp.Matrix([zeta1, (r[1] - x[1] * r[0]) / zeta1, (r[2] - x[3] * r[0]) / zeta1, zeta2])  # (4.29)
        return u, sp.Matrix([r[0], r[3]])

    def events(self) -> tuple[ControllerEvent, ...]:
        """Where the law is undefined: ``zeta1 = 0`` (the decoupling matrix is singular).

        Examples
        --------
        >>> [event.expression for event in DynamicExtension().events()]
        [zeta1]
        """
        return (
            ControllerEvent(self.compensator_symbols[0], "zeta1 = 0 (the decoupling matrix is singular)"),
        )

    def initial_compensator(self, signals0: np.ndarray) -> np.ndarray:
        """The seed's initialization (4.32): ``zeta(0) = (z_d1'(0), z_d4'(0))``.

        Overrides :meth:`Controller.initial_compensator`.

        Parameters
        ----------
        signals0 : numpy.ndarray
            As for :meth:`Controller.initial_compensator`.

        Returns
        -------
        numpy.ndarray
            ``(zeta1(0), zeta2(0))``: the reference's ``z_d1'`` and ``z_d4'`` at t = 0.

        Examples
        --------
        >>> import numpy as np
        >>> from nonholonomic.control.trajectories import SIGNAL_NAMES
        >>> signals0 = np.zeros(len(SIGNAL_NAMES))
        >>> signals0[SIGNAL_NAMES.index("zd1_dot")], signals0[SIGNAL_NAMES.index("zd4_dot")] = 1.5, -0.5
        >>> DynamicExtension().initial_compensator(signals0)
        array([ 1.5, -0.5])
        """
        from ..trajectories import SIGNAL_NAMES

        index = {n: i for i, n in enumerate(SIGNAL_NAMES)}
        return np.array([signals0[index["zd1_dot"]], signals0[index["zd4_dot"]]])

    def __repr__(self) -> str:
        return f"DynamicExtension(kp={self.kp.round(6).tolist()}, kv={self.kv.round(6).tolist()})"
