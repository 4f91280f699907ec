"""rho-exponential point stabilization by homogeneous time-periodic feedback (M'Closkey & Murray, 1997).

**The dilation.**  The AUV's power form ``y' = u, z1' = y1 u2, z2' = y1 u3`` (coordinates
``(y1, y2, y3, y4, z1, z2)``, see :func:`~nonholonomic.control.controllers.time_varying.power_coordinates`) is
invariant under the dilation

    delta_lambda(y, z) = (lambda y, lambda^2 z),   weights r = (1, 1, 1, 1, 2, 2),

in this sense: if every input is homogeneous of degree 1 (``u_i(delta_lambda s) = lambda u_i(s)``), then
``y' = u`` has degree 1 = r_y and ``z' = y1 u`` degree 2 = r_z, so the closed-loop vector field ``f``
satisfies ``f_i(t, delta_lambda s) = lambda^{r_i} f_i(t, s)``: it is *homogeneous of degree zero*.  In the
chained coordinates the same dilation has weights (1, 1, 2, 1, 2, 1) (``x3 = y1 y2 - z1`` and
``x5 = y1 y3 - z2`` have degree 2), :data:`CHAINED_DILATION`.

**The homogeneous norm.**  ``rho(s) = (sum_i |s_i|^(p / r_i))^(1/p)`` with ``p = 4``:
``rho = (y1^4 + y2^4 + y3^4 + y4^4 + z1^2 + z2^2)^(1/4)``.  It is positive definite, continuous,
smooth away from the origin and homogeneous of degree one: ``rho(delta_lambda s) = lambda rho(s)``.

**Why degree zero gives exponential decay.**  A trajectory from ``delta_lambda s0`` is ``delta_lambda`` of
the trajectory from ``s0`` (same times).  If the origin is attracting, the time to halve rho is then the
same at every scale, which is exponential decay of rho (M'Closkey & Murray, 1997, Prop. 2):
``rho(s(t)) <= C rho(s0) exp(-gamma t)``.  A smooth law cannot do this: its linearization at the origin
is not stabilizing (Brockett), so the smooth law of seed §4.5 converges algebraically.

**The law** (:class:`HomogeneousStabilizer`), the seed's structure made homogeneous:

    u1 = -k y1 + a rho sin(omega t)
    u2 = -k y2 + c1 (z1 / rho) cos(omega t)
    u3 = -k y3 + c2 (z2 / rho) cos(omega t)
    u4 = -k y4

Every term has degree one (``z_j / rho`` has degree 2 - 1).  Averaging: each ``y_i`` follows its forcing
through the same filter ``1/(s + k)``, so ``y1`` and ``y2`` keep the forcings' phase difference of a
quarter period and ``<y1 u2> = -a c1 omega z1 / (2 (k^2 + omega^2))`` over a period: the ``z_j`` decay
like ``exp(-a c_j omega t / (2 (k^2 + omega^2)))``, a rate that does *not* fade as the state shrinks,
where the smooth law's ``rho^2`` forcing gives ``z' ~ -|z|^2 z``.

The law is continuous at the origin (``|z_j| / rho <= rho``) and smooth elsewhere.  Its one guard is
numerical: rho is floored at :data:`RHO_FLOOR` in the divisions (so that a state whose fourth powers
underflow never divides by zero); homogeneity holds exactly for ``rho >= RHO_FLOOR``.

Examples
--------
>>> import numpy as np
>>> POWER_DILATION.weights
(1, 1, 1, 1, 2, 2)
>>> s = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 4.0])  # rho = 4^(2/4)
>>> float(POWER_NORM(s)), float(POWER_NORM(POWER_DILATION(s, 3.0)))
(2.0, 6.0)
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import sympy as sp

from ...core.errors import ArgumentError
from ...core.validation import check_array, check_integer, check_positive, check_scalar
from .base import Controller, ControllerEvent

__all__ = [
    "CHAINED_DILATION",
    "CHAINED_NORM",
    "POWER_DILATION",
    "POWER_NORM",
    "RHO_FLOOR",
    "Dilation",
    "HomogeneousNorm",
    "HomogeneousStabilizer",
    "homogeneous_degree",
]

#: The floor of rho in the law's divisions (below it the law is the linear damping ``u = -k y``).
RHO_FLOOR = 1e-100


class Dilation:
    """The dilation ``delta_lambda(s)_i = lambda^{r_i} s_i`` with positive integer weights ``r_i``.

    Parameters
    ----------
    weights : sequence of int
        The weights ``r_i``, one per coordinate (at least one, each a positive integer).

    Raises
    ------
    ArgumentError
        For an empty sequence or a weight that is not a positive integer.

    Examples
    --------
    >>> d = Dilation((1, 2))
    >>> d([1.0, 1.0], 3.0).tolist()
    [3.0, 9.0]
    >>> d([[1.0, 1.0], [2.0, 0.5]], 2.0).tolist()  # rows are states
    [[2.0, 4.0], [4.0, 2.0]]
    >>> Dilation((1, 0))
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: Dilation: weights must be positive integers; got (1, 0)
    """

    def __init__(self, weights: Sequence[int]) -> None:
        where = "Dilation"
        try:
            values = tuple(check_integer(w, "weights", where=where, minimum=1) for w in weights)
        except (ArgumentError, TypeError):
            raise ArgumentError(where, "weights", "positive integers", weights) from None
        if not values:
            raise ArgumentError(where, "weights", "positive integers", weights)
        self.weights: tuple[int, ...] = values

    @property
    def dimension(self) -> int:
        """The number of coordinates (of weights)."""
        return len(self.weights)

    def __call__(self, states, scale: float) -> np.ndarray:
        """``delta_scale`` applied to a state or to rows of states.

        Parameters
        ----------
        states : array_like
            One state (shape ``(n,)``) or rows of states (shape ``(T, n)``), ``n`` the number of weights.
        scale : float
            The positive factor ``lambda``.

        Returns
        -------
        numpy.ndarray
            ``lambda^{r_i} s_i``, of the shape of ``states``.

        Examples
        --------
        >>> Dilation((1, 1, 2))([1.0, -2.0, 0.5], 2.0).tolist()
        [2.0, -4.0, 2.0]
        >>> Dilation((1, 2))([1.0, 1.0], -1.0)
        Traceback (most recent call last):
        ...
        nonholonomic.core.errors.ArgumentError: Dilation: scale must be a positive finite number; got -1.0
        """
        where = "Dilation"
        s = check_array(states, "states", where=where, ndim=(1, 2))
        if s.shape[-1] != self.dimension:
            raise ArgumentError(where, "states", f"{self.dimension} entries per state", states)
        lam = check_positive(scale, "scale", where=where)
        return s * lam ** np.asarray(self.weights, dtype=float)

    def symbolic(self, symbols: Sequence[sp.Symbol], scale: sp.Expr) -> dict[sp.Symbol, sp.Expr]:
        """The substitution ``s_i -> scale^{r_i} s_i`` (for symbolic homogeneity checks).

        Parameters
        ----------
        symbols : sequence of sympy.Symbol
            One symbol per weight.
        scale : sympy.Expr
            The factor ``lambda`` (usually a positive symbol).

        Returns
        -------
        dict
            ``{s_i: scale**r_i * s_i}``, for :meth:`sympy.Basic.xreplace`.

        Examples
        --------
        >>> import sympy as sp
        >>> a, b = sp.symbols("a b", real=True)
        >>> lam = sp.Symbol("lam", positive=True)
        >>> Dilation((1, 2)).symbolic([a, b], lam)
        {a: a*lam, b: b*lam**2}
        """
        if len(symbols) != self.dimension:
            raise ArgumentError("Dilation.symbolic", "symbols", f"{self.dimension} symbols", symbols)
        return {s: scale**r * s for s, r in zip(symbols, self.weights)}

    def __repr__(self) -> str:
        return f"Dilation({self.weights})"


class HomogeneousNorm:
    """``rho(s) = (sum_i |s_i|^(p / r_i))^(1/p)``: positive definite, homogeneous of degree one.

    ``p`` must be a multiple of every weight's double (so that each term ``s_i^(p / r_i)`` is an even
    power, a polynomial: rho is then smooth away from the origin).

    Parameters
    ----------
    dilation : Dilation
        The dilation rho is homogeneous for.
    p : int, optional
        The exponent; default the least common multiple of twice the weights.

    Raises
    ------
    ArgumentError
        For a ``p`` that is not a positive multiple of every weight's double.

    Examples
    --------
    >>> rho = HomogeneousNorm(Dilation((1, 2)))
    >>> rho.p, float(rho([0.0, 4.0]))
    (4, 2.0)
    >>> HomogeneousNorm(Dilation((1, 2)), p=2)
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: HomogeneousNorm: p must be a positive multiple of 4 ...; got 2
    """

    def __init__(self, dilation: Dilation, p: int | None = None) -> None:
        where = "HomogeneousNorm"
        self.dilation = dilation
        base = int(np.lcm.reduce([2 * r for r in dilation.weights]))
        p = base if p is None else check_integer(p, "p", where=where, minimum=1)
        if p % base:
            raise ArgumentError(
                where, "p", f"a positive multiple of {base} (twice every weight, for even powers)", p
            )
        self.p = p
        self.exponents = tuple(p // r for r in dilation.weights)

    def expression(self, symbols: Sequence[sp.Symbol]) -> sp.Expr:
        """rho as a sympy expression of ``symbols`` (a sum of even powers under a p-th root).

        Parameters
        ----------
        symbols : sequence of sympy.Symbol
            One symbol per weight of the dilation.

        Examples
        --------
        >>> import sympy as sp
        >>> a, b = sp.symbols("a b", real=True)
        >>> HomogeneousNorm(Dilation((1, 2))).expression([a, b])
        (a**4 + b**2)**(1/4)
        """
        if len(symbols) != self.dilation.dimension:
            expected = f"{self.dilation.dimension} symbols (one per weight)"
            raise ArgumentError("HomogeneousNorm.expression", "symbols", expected, symbols)
        return sp.Add(*(s**e for s, e in zip(symbols, self.exponents))) ** sp.Rational(1, self.p)

    def __call__(self, states) -> np.ndarray:
        """rho of a state (a float array of shape ()) or of rows of states (shape (T,)).

        Parameters
        ----------
        states : array_like
            One state (shape ``(n,)``) or rows of states (shape ``(T, n)``), ``n`` the number of weights.

        Examples
        --------
        >>> rho = HomogeneousNorm(Dilation((1, 2)))
        >>> rho([[0.0, 4.0], [1.0, 0.0], [0.0, 0.0]]).tolist()
        [2.0, 1.0, 0.0]
        >>> float(rho([1e-200, 0.0]))  # no underflow: the fourth power would be 0
        1e-200
        """
        s = check_array(states, "states", where="HomogeneousNorm", ndim=(1, 2))
        if s.shape[-1] != self.dilation.dimension:
            raise ArgumentError("HomogeneousNorm", "states", f"{self.dilation.dimension} entries", states)
        # |s_i|^(p / r_i) = (|s_i|^(1 / r_i))^p: scaled by the largest root m, nothing underflows or overflows
        roots = np.abs(s) ** (1.0 / np.asarray(self.dilation.weights, dtype=float))
        m = np.max(roots, axis=-1)
        safe = np.where(m > 0, m, 1.0)
        total = np.sum((roots / safe[..., None]) ** self.p, axis=-1)
        return np.where(m > 0, m * total ** (1.0 / self.p), 0.0)

    def __repr__(self) -> str:
        return f"HomogeneousNorm({self.dilation!r}, p={self.p})"


#: The dilation of the power form (y1..y4, z1, z2).
POWER_DILATION = Dilation((1, 1, 1, 1, 2, 2))
#: The same dilation in the chained coordinates x1..x6.
CHAINED_DILATION = Dilation((1, 1, 2, 1, 2, 1))
#: rho on the power coordinates, p = 4.
POWER_NORM = HomogeneousNorm(POWER_DILATION)
#: rho on the chained coordinates, p = 4 (an equivalent homogeneous norm).
CHAINED_NORM = HomogeneousNorm(CHAINED_DILATION)


def homogeneous_degree(expression: sp.Expr, symbols: Sequence[sp.Symbol], dilation: Dilation) -> int | None:
    """The degree ``m`` with ``expression(delta_lambda s) = lambda^m expression(s)``, or None.

    Decided symbolically for ``lambda > 0`` (``Max`` guards, such as the law's rho floor, are not
    homogeneous: remove them first).

    Parameters
    ----------
    expression : sympy.Expr
        A nonzero expression of ``symbols`` (other symbols, such as the time, are left alone).
    symbols : sequence of sympy.Symbol
        The coordinates the dilation acts on, one per weight.
    dilation : Dilation
        The dilation.

    Returns
    -------
    int or None
        The degree, or None if the expression is not homogeneous for this dilation.

    Raises
    ------
    ArgumentError
        For the expression 0 (homogeneous of every degree).

    Examples
    --------
    >>> import sympy as sp
    >>> a, b = sp.symbols("a b", real=True)
    >>> homogeneous_degree(a * b - a**3, [a, b], Dilation((1, 2)))
    3
    >>> homogeneous_degree(a + b, [a, b], Dilation((1, 2))) is None
    True
    """
    from ...core.validation import check_expression

    expression = check_expression(expression, "expression", where="homogeneous_degree")
    if expression == 0:
        raise ArgumentError(
            "homogeneous_degree", "expression", "a nonzero expression (0 has every degree)", 0
        )
    lam = sp.Symbol("lambda_", positive=True)
    scaled = expression.xreplace(dilation.symbolic(symbols, lam))
    ratio = sp.powsimp(sp.simplify(scaled / expression), force=True)
    if ratio == 1:
        return 0
    base, exponent = ratio.as_base_exp()
    if base == lam and exponent.is_Integer:
        return int(exponent)
    return None


_K, _A, _C1, _C2, _OMEGA = sp.symbols("hk ha hc1 hc2 homega", positive=True)


class HomogeneousStabilizer(Controller):
    """The rho-exponential time-periodic law on the AUV's power form (see the module).

    Parameters
    ----------
    k : float
        Damping of the ``y`` channels (each ``y_i`` follows its forcing through ``1/(s + k)``).
    a : float
        Amplitude of the ``y1`` oscillation relative to rho.
    c1, c2 : float
        Gains of the ``z1``, ``z2`` channels.
    omega : float
        Frequency [rad/s] of the oscillation (period ``2 pi / omega``).

    Every gain is an entry of the compiled loop's parameter vector: changing one never recompiles.

    Examples
    --------
    >>> ctrl = HomogeneousStabilizer()
    >>> ctrl.averaged_rate()  # z decays like exp(-rate t) by averaging
    0.5
    >>> HomogeneousStabilizer(omega=0.0)
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: HomogeneousStabilizer: omega must be a positive finite ...
    """

    name = "homogeneous rho-exponential stabilizer"
    needs_reference = False

    def __init__(
        self, k: float = 1.0, a: float = 1.0, c1: float = 2.0, c2: float = 2.0, omega: float = 1.0
    ) -> None:
        where = "HomogeneousStabilizer"
        self.k = check_positive(k, "k", where=where)
        self.a = check_positive(a, "a", where=where)
        self.c1 = check_positive(c1, "c1", where=where)
        self.c2 = check_positive(c2, "c2", where=where)
        self.omega = check_positive(omega, "omega", where=where)
        check_scalar(self.omega, "omega", where=where, high=1e3)

    @property
    def structure_key(self) -> tuple:
        """The expressions depend on the dilation, the norm's p and the floor (gains are parameters)."""
        return (*super().structure_key, POWER_DILATION.weights, POWER_NORM.p, RHO_FLOOR)

    def gain_values(self) -> dict[sp.Symbol, float]:
        """The symbols ``hk, ha, hc1, hc2, homega`` (k, a, c1, c2, omega) and their values.

        Examples
        --------
        >>> HomogeneousStabilizer(omega=2.0).gain_values()
        {hk: 1.0, ha: 1.0, hc1: 2.0, hc2: 2.0, homega: 2.0}
        """
        return {_K: self.k, _A: self.a, _C1: self.c1, _C2: self.c2, _OMEGA: self.omega}

    def power_law(self, *, floor: bool = True) -> tuple[sp.Matrix, tuple[sp.Symbol, ...]]:
        """The law as a column in power symbols ``(y1..y4, z1, z2)`` and those symbols.

        Parameters
        ----------
        floor : bool, optional
            True (default) divides by ``max(rho, RHO_FLOOR)`` as the compiled law does; False leaves
            rho unguarded (for symbolic homogeneity checks).

        Returns
        -------
        u : sympy.Matrix
            The four inputs.
        symbols : tuple of sympy.Symbol
            ``(y1, y2, y3, y4, z1, z2)``.

        Examples
        --------
        >>> u, s = HomogeneousStabilizer().power_law(floor=False)
        >>> u[1]
        hc1*z1*cos(homega*t)/(y1**4 + y2**4 + y3**4 + y4**4 + z1**2 + z2**2)**(1/4) - hk*y2
        >>> [homogeneous_degree(ui, s, POWER_DILATION) for ui in u]  # every input has degree one
        [1, 1, 1, 1]
        """
        s = sp.symbols("y1:5 z1:3", real=True)
        u = self._law_in(s, floor)
        return u, s

    def _law_in(self, s, floor: bool) -> sp.Matrix:
        t = self.time
        y1, y2, y3, y4, z1, z2 = s
        rho = POWER_NORM.expression(s)
        divisor = sp.Max(rho, RHO_FLOOR) if floor else rho
        return sp.Matrix(
            [
                -_K * y1 + _A * rho * sp.sin(_OMEGA * t),
                -_K * y2 + _C1 * z1 / divisor * sp.cos(_OMEGA * t),
                -_K * y3 + _C2 * z2 / divisor * sp.cos(_OMEGA * t),
                -_K * y4,
            ]
        )

    def law(self) -> tuple[sp.Matrix, sp.Matrix]:
        """``(u, xi_dot)``: :meth:`power_law` (with the rho floor) in the chained state; no compensator.

        Examples
        --------
        >>> u, xi_dot = HomogeneousStabilizer().law()
        >>> u[3], xi_dot.shape
        (-hk*x6, (0, 1))
        """
        from .time_varying import power_coordinates

        return self._law_in(tuple(power_coordinates()), True), sp.zeros(0, 1)

    def events(self) -> tuple[ControllerEvent, ...]:
        """None: the law is continuous everywhere (rho is floored in its divisions).

        Examples
        --------
        >>> HomogeneousStabilizer().events()
        ()
        """
        return ()

    def averaged_rate(self) -> float:
        """The averaged decay rate of z: ``a min(c1, c2) omega / (2 (k^2 + omega^2))`` (rho's is half).

        Examples
        --------
        >>> HomogeneousStabilizer(k=1.0, a=1.0, c1=2.0, c2=1.0, omega=2.0).averaged_rate()  # 2 / 10
        0.2
        """
        return self.a * min(self.c1, self.c2) * self.omega / (2 * (self.k**2 + self.omega**2))

    def __repr__(self) -> str:
        return (
            f"HomogeneousStabilizer(k={self.k}, a={self.a}, c1={self.c1}, c2={self.c2}, omega={self.omega})"
        )
