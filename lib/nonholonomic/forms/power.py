"""Power form of multi-chain single-generator systems (seed §4.5.2, eq. (4.35)-(4.38)).

The power form with the same chain lengths as a chained form is

    y_1' = u_1,   y_{j+1}' = u_{j+1},   (z_j^k)' = (y_1^k / k!) u_{j+1},   k = 1..L_j - 1,

with ``y`` the generator and the chain tops and ``z_j^k`` one coordinate per level below a top.
The states are ordered ``y1..ym`` then the z's chain by chain, level by level, and named
``z1, z2, ...``: for the AUV's pattern ``(2, 2, 1)`` they are ``(y1, y2, y3, y4, z1, z2)``.

The chained -> power transformation.  :func:`power_coefficients` *derives* it: with the ansatz
``z_j^k = sum_n c_n x_1^(k-n) x_j^n`` the requirement ``(z_j^k)' = (x_1^k / k!) u_j`` along the
chained form is a linear system for the c_n whose unique solution is ``c_n = (-1)^n / (k-n)!``:

    y_1 = x_1,  y_{j+1} = x_j^0,
    z_j^k = (-1)^k x_j^k + sum_{n=0}^{k-1} (-1)^n x_1^(k-n) / (k-n)! x_j^n.

This is the seed's eq. (4.35): its signs and factorials are right.  The inverse has the same
shape (a convolution with ``exp(-x_1 s)`` undoes one with ``exp(x_1 s)``):
``x_j^k = sum_{n=0}^{k} (-1)^n x_1^(k-n) / (k-n)! z_j^n`` with ``z_j^0 = y_{j+1}``.  Both maps
are polynomial and defined on all of R^n; the inputs are unchanged.

The seed's AUV instance (4.37)-(4.38) adds ``z3 = z_40^0 = x6`` to ``y4 = x6``: seven functions
of six states, with ``z3 = y4`` identically and ``z3' = y4' = u4``.  Chain 4 has length 1 (no
level below its top), so (4.35) gives it no z at all (k starts at 1).  The library keeps the six
coordinates ``(y1, y2, y3, y4, z1, z2)`` with chain lengths ``(2, 2, 1)``; in the seed's
controller (4.39), ``rho(z) = z1^2 + z2^2 + z3^2`` therefore reads ``z1^2 + z2^2 + y4^2``.

:func:`auv_power` composes the AUV -> chained map of :mod:`~nonholonomic.forms.auv_chained` with
this one: AUV -> chained (2, 2, 1) -> power, states and inputs both ways.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from math import factorial

import numpy as np
import sympy as sp

from ..core.errors import ArgumentError
from ..core.numeric import compile_matrix
from ..core.system import DEFAULT_SINGULAR_TOLERANCE, DriftlessSystem
from ..core.validation import check_finite_result, check_integer, check_tolerance
from .auv_chained import AUVChainedTransform, auv_chained
from .chained import ChainedSystem, ChainStructure, as_rows, chain_structure, chained_form, finish, pair_rows

__all__ = [
    "AUVPowerTransform",
    "ChainedToPower",
    "PowerSystem",
    "auv_power",
    "chained_to_power",
    "power_coefficients",
    "power_form",
]


class PowerSystem(DriftlessSystem):
    """A power-form :class:`~nonholonomic.core.system.DriftlessSystem` that knows its chains.

    Attributes
    ----------
    structure : ChainStructure
        The chain lengths (the same as those of the chained form it comes from).
    z_index : dict of (int, int) to int
        ``(chain, level) -> state index`` of ``z_chain^level`` (levels from 1).

    Examples
    --------
    >>> p = power_form((2, 2, 1))
    >>> isinstance(p, PowerSystem), p.chain_lengths, p.z_index
    (True, (2, 2, 1), {(0, 1): 4, (1, 1): 5})
    """

    structure: ChainStructure
    z_index: dict[tuple[int, int], int]

    @property
    def chain_lengths(self) -> tuple[int, ...]:
        """The chain lengths the system was built from."""
        return self.structure.chain_lengths


def _power_names(structure: ChainStructure) -> tuple[tuple[str, ...], dict[tuple[int, int], int]]:
    names = [f"y{i + 1}" for i in range(structure.m)]
    z_index: dict[tuple[int, int], int] = {}
    for j, length in enumerate(structure.chain_lengths):
        for k in range(1, length):
            z_index[(j, k)] = len(names)
            names.append(f"z{len(z_index)}")
    return tuple(names), z_index


def power_form(chain_lengths: Sequence[int], *, name: str | None = None) -> PowerSystem:
    """The power form with the given chain lengths (seed eq. (4.36), (4.38)).

    Parameters
    ----------
    chain_lengths : sequence of int
        Number of states of each chain, top included, as for :func:`~nonholonomic.forms.chained.chained_form`.
    name : str, optional
        Name used in messages (default ``"power(2,2,1)"`` and so on).

    Examples
    --------
    >>> p = power_form((2, 2, 1))
    >>> p.state_names
    ('y1', 'y2', 'y3', 'y4', 'z1', 'z2')
    >>> p.G.T
    Matrix([
    [1, 0, 0, 0,  0,  0],
    [0, 1, 0, 0, y1,  0],
    [0, 0, 1, 0,  0, y1],
    [0, 0, 0, 1,  0,  0]])
    >>> power_form((3,)).fields[1].T
    Matrix([[0, 1, y1, y1**2/2]])
    """
    structure = chain_structure(chain_lengths)
    names, z_index = _power_names(structure)
    s = sp.symbols(names, real=True)
    y1 = s[0]
    fields = []
    g1 = sp.zeros(structure.n, 1)
    g1[0] = 1
    fields.append(g1)
    for j, length in enumerate(structure.chain_lengths):
        g = sp.zeros(structure.n, 1)
        g[j + 1] = 1
        for k in range(1, length):
            g[z_index[(j, k)]] = y1**k / factorial(k)
        fields.append(g)
    label = "power(" + ",".join(map(str, structure.chain_lengths)) + ")"
    system = PowerSystem(
        s,
        fields,
        inputs=structure.input_names,
        name=name or label,
        state_ranges=dict.fromkeys(names, (-2.0, 2.0)),
    )
    system.structure = structure
    system.z_index = z_index
    return system


def power_coefficients(k: int) -> tuple[sp.Rational, ...]:
    """The coefficients c_0..c_k of ``z^k = sum_n c_n x_1^(k-n) x^n``, derived (not assumed).

    Imposes ``(z^k)' = (x_1^k / k!) u_j`` along one chain of the chained form
    (``x_1' = u_1``, ``(x^0)' = u_j``, ``(x^n)' = x^(n-1) u_1``) and solves the resulting
    linear equations for the c_n.

    Parameters
    ----------
    k : int
        The level, ``1 <= k <= MAX_LEVEL`` (a float, even an integral one, is refused).

    Examples
    --------
    >>> power_coefficients(1)
    (1, -1)
    >>> power_coefficients(3)
    (1/6, -1/2, 1, -1)
    """
    if isinstance(k, (float, np.floating)):  # a level is a count: 2.0 is refused like 2.5
        raise ArgumentError("power_coefficients", "k", "a positive integer (the level)", k)
    return _power_coefficients(
        check_integer(k, "k", where="power_coefficients", minimum=1, maximum=MAX_LEVEL)
    )


#: Highest level solved for by :func:`power_coefficients` (level 30 takes about a second).
MAX_LEVEL = 60


@cache
def _power_coefficients(k: int) -> tuple[sp.Rational, ...]:
    c = sp.symbols(f"c0:{k + 1}")
    x1, u1, uj = sp.symbols("x1 u1 uj")
    chain = sp.symbols(f"xc0:{k + 1}")
    rates = {x1: u1, chain[0]: uj, **{chain[n]: chain[n - 1] * u1 for n in range(1, k + 1)}}
    z = sum(c[n] * x1 ** (k - n) * chain[n] for n in range(k + 1))
    zdot = sum(sp.diff(z, v) * rate for v, rate in rates.items())
    residual = sp.Poly(sp.expand(zdot - x1**k * uj / factorial(k)), x1, u1, uj, *chain)
    solution = sp.solve(residual.coeffs(), c, dict=True)
    if len(solution) != 1 or len(solution[0]) != k + 1:  # pragma: no cover - the system is regular
        raise ArithmeticError(f"no unique power-form transformation at level {k}: {solution}")
    return tuple(sp.nsimplify(solution[0][ci]) for ci in c)


class ChainedToPower:
    """The global transformation from a chained form to the power form (seed eq. (4.35)).

    Attributes
    ----------
    chained : ChainedSystem
        The chained form, ``chained_form(chain_lengths)``.
    power : PowerSystem
        The power form, ``power_form(chain_lengths)``.
    map : sympy.Matrix
        Power coordinates as polynomials in the chained states.
    inverse_map : sympy.Matrix
        Chained coordinates as polynomials in the power states.
    jacobian : sympy.Matrix
        ``d(power)/d(chained)`` (lower triangular in each chain, determinant ``+-1``).

    Parameters
    ----------
    chain_lengths : sequence of int
        Number of states of each chain, top included (use :func:`chained_to_power`, which caches).

    Examples
    --------
    >>> T = chained_to_power((2, 2, 1))
    >>> T.map.T
    Matrix([[x1, x2, x4, x6, x1*x2 - x3, x1*x4 - x5]])
    >>> T.to_power([1.0, 2.0, 3.0, 0.0, 0.0, 5.0])
    array([ 1.,  2.,  0.,  5., -1.,  0.])
    >>> T.from_power(T.to_power([1.0, 2.0, 3.0, 0.0, 0.0, 5.0]))
    array([1., 2., 3., 0., 0., 5.])
    """

    def __init__(self, chain_lengths: Sequence[int]) -> None:
        self.chained: ChainedSystem = chained_form(chain_lengths)
        self.power: PowerSystem = power_form(chain_lengths)
        structure = self.chained.structure
        self.structure = structure
        x, p = self.chained.states, self.power.states
        forward: list = [None] * structure.n
        backward: list = [None] * structure.n
        forward[0], backward[0] = x[0], p[0]
        for j, chain in enumerate(structure.chains):
            forward[j + 1] = x[chain[0]]  # y_{j+1} = top of chain j
            backward[chain[0]] = p[j + 1]
            for k in range(1, len(chain)):
                c = power_coefficients(k)
                z = self.power.z_index[(j, k)]
                forward[z] = sp.expand(sum(c[n] * x[0] ** (k - n) * x[chain[n]] for n in range(k + 1)))
                # inverse: x_j^k = sum_n (-1)^n x1^(k-n)/(k-n)! z_j^n with z_j^0 = y_{j+1}
                levels = [p[j + 1]] + [p[self.power.z_index[(j, n)]] for n in range(1, k + 1)]
                backward[chain[k]] = sp.expand(
                    sum(
                        sp.Integer(-1) ** n * p[0] ** (k - n) / factorial(k - n) * levels[n]
                        for n in range(k + 1)
                    )
                )
        self.map = sp.Matrix(forward)
        self.inverse_map = sp.Matrix(backward)
        self.jacobian = self.map.jacobian(x)
        self._map = compile_matrix(self.map, x)
        self._inverse = compile_matrix(self.inverse_map, p)
        self._name = f"chained_to_power{structure.chain_lengths}"

    def to_power(self, x) -> np.ndarray:
        """Power coordinates of chained states (one (n,) or a batch (N, n)).

        Parameters
        ----------
        x : array_like, shape (n,) or (N, n)
            Chained states ``x1..xn``.

        Examples
        --------
        >>> T = chained_to_power((2, 2, 1))
        >>> T.to_power([1.0, 2.0, 3.0, 0.0, 0.0, 5.0])  # z1 = x1 x2 - x3 = -1
        array([ 1.,  2.,  0.,  5., -1.,  0.])
        """
        name = f"{self._name}.to_power"
        rows, single = as_rows(x, self.structure.n, name=name, what="x")
        with np.errstate(over="ignore", invalid="ignore"):
            out = self._map(rows)[..., 0]
        return finish(check_finite_result(out, where=name, arguments="x"), single)

    def from_power(self, p) -> np.ndarray:
        """Chained states of power coordinates (one (n,) or a batch (N, n)).

        Parameters
        ----------
        p : array_like, shape (n,) or (N, n)
            Power coordinates ``(y1..ym, z1, ...)``.

        Examples
        --------
        >>> T = chained_to_power((3,))
        >>> T.inverse_map.T
        Matrix([[y1, y2, y1*y2 - z1, y1**2*y2/2 - y1*z1 + z2]])
        >>> T.from_power([1.0, 2.0, 0.5, 0.25])
        array([1.  , 2.  , 1.5 , 0.75])
        """
        name = f"{self._name}.from_power"
        rows, single = as_rows(p, self.structure.n, name=name, what="p")
        with np.errstate(over="ignore", invalid="ignore"):
            out = self._inverse(rows)[..., 0]
        return finish(check_finite_result(out, where=name, arguments="p"), single)

    def inputs_to_power(self, x, u) -> np.ndarray:
        """The power form's inputs: the chained inputs themselves (``y' = u`` for the tops).

        Parameters
        ----------
        x : array_like, shape (n,) or (N, n)
            Chained state(s); only their shape is used (the inputs do not depend on the state).
        u : array_like, shape (m,) or (N, m)
            Chained inputs.

        Examples
        --------
        >>> T = chained_to_power((2, 2, 1))
        >>> T.inputs_to_power([[0.0] * 6, [1.0] * 6], [1.0, 2.0, 3.0, 4.0])  # one input for two states
        array([[1., 2., 3., 4.],
               [1., 2., 3., 4.]])
        """
        return self._inputs(x, u, "inputs_to_power")

    def inputs_from_power(self, p, u) -> np.ndarray:
        """The chained inputs: the power inputs themselves.

        Parameters
        ----------
        p : array_like, shape (n,) or (N, n)
            Power coordinates; only their shape is used.
        u : array_like, shape (m,) or (N, m)
            Power-form inputs.

        Examples
        --------
        >>> chained_to_power((2, 2, 1)).inputs_from_power([0.0] * 6, [1.0, 2.0, 3.0, 4.0])
        array([1., 2., 3., 4.])
        """
        return self._inputs(p, u, "inputs_from_power")

    def _inputs(self, state, u, method: str) -> np.ndarray:
        name = f"{self._name}.{method}"
        rows, single_x = as_rows(state, self.structure.n, name=name, what="the state")
        inputs, single_u = as_rows(u, self.structure.m, name=name, what="u")
        _, inputs = pair_rows(rows, inputs, name=name, what="u")
        return finish(inputs, single_x and single_u)

    def __repr__(self) -> str:
        return f"ChainedToPower(chain_lengths={self.structure.chain_lengths})"


def chained_to_power(chain_lengths: Sequence[int]) -> ChainedToPower:
    """The chained -> power transformation for the given chain lengths (built once per pattern).

    Parameters
    ----------
    chain_lengths : sequence of int
        Number of states of each chain, top included.

    Examples
    --------
    >>> chained_to_power([3]) is chained_to_power((3,))
    True
    """
    return _chained_to_power(chain_structure(chain_lengths).chain_lengths)


@cache
def _chained_to_power(chain_lengths: tuple[int, ...]) -> ChainedToPower:
    return ChainedToPower(chain_lengths)


class AUVPowerTransform:
    """AUV -> chained form (2, 2, 1) -> power form, states and inputs both ways.

    Attributes
    ----------
    system : DriftlessSystem
        The AUV model.
    chained_transform : AUVChainedTransform
        AUV -> chained (seed eq. (3.23)-(3.25)).
    power_transform : ChainedToPower
        Chained -> power (seed eq. (4.35), (4.37) without the redundant z3).
    power : PowerSystem
        ``power_form((2, 2, 1))``: states (y1, y2, y3, y4, z1, z2), inputs u1..u4.
    map : sympy.Matrix
        The power coordinates as functions of the AUV state q.

    Parameters
    ----------
    tolerance : float, optional
        Passed to :func:`~nonholonomic.forms.auv_chained.auv_chained` (use :func:`auv_power`, which
        caches).

    Examples
    --------
    >>> import numpy as np
    >>> T = auv_power()
    >>> T.map[4]
    x*tan(psi) - y
    >>> q = np.array([1.0, 0.5, -0.2, 0.1, 0.2, -0.3])
    >>> np.allclose(T.from_power(T.to_power(q)), q, atol=1e-12)
    True
    """

    def __init__(self, tolerance: float = DEFAULT_SINGULAR_TOLERANCE) -> None:
        self.chained_transform: AUVChainedTransform = auv_chained(tolerance)
        self.power_transform: ChainedToPower = chained_to_power((2, 2, 1))
        self.system = self.chained_transform.system
        self.power = self.power_transform.power
        self.states = self.chained_transform.states
        substitution = dict(zip(self.power_transform.chained.states, self.chained_transform.map))
        self.map = self.power_transform.map.xreplace(substitution)

    def to_power(self, q) -> np.ndarray:
        """Power coordinates (y1, y2, y3, y4, z1, z2) of AUV states (one or a batch).

        Parameters
        ----------
        q : array_like, shape (6,) or (N, 6)
            AUV state(s) ``(x, y, z, phi, theta, psi)`` in the domain of the chained coordinates.

        Examples
        --------
        >>> import numpy as np
        >>> auv_power().to_power([1.0, 2.0, 3.0, 0.0, 0.0, np.pi / 4]).round(12) + 0.0  # z1 = x tan(psi) - y
        array([ 1.,  1.,  0.,  0., -1., -3.])
        """
        return self.power_transform.to_power(self.chained_transform.to_chained(q))

    def from_power(self, p, *, wrap: bool = True) -> np.ndarray:
        """AUV states of power coordinates (one or a batch); see ``AUVChainedTransform.from_chained``.

        Parameters
        ----------
        p : array_like, shape (6,) or (N, 6)
            Power coordinates ``(y1, y2, y3, y4, z1, z2)``.
        wrap : bool, default True
            Return the roll angle wrapped to (-pi, pi].

        Examples
        --------
        >>> import numpy as np
        >>> T = auv_power()
        >>> T.from_power([1.0, 1.0, 0.0, 0.0, -1.0, -3.0]).round(6) + 0.0
        array([1.      , 2.      , 3.      , 0.      , 0.      , 0.785398])
        """
        return self.chained_transform.from_chained(self.power_transform.from_power(p), wrap=wrap)

    def inputs_to_power(self, q, v) -> np.ndarray:
        """Power-form inputs u of AUV inputs v at q (the chained inputs, seed eq. (3.25)).

        Parameters
        ----------
        q : array_like, shape (6,) or (N, 6)
            As for :meth:`to_power`.
        v : array_like, shape (4,) or (N, 4)
            AUV inputs ``(v, wx, wy, wz)``.

        Examples
        --------
        >>> import numpy as np
        >>> auv_power().inputs_to_power(np.zeros(6), [1.0, 0.1, -0.2, 0.3])
        array([1.  , 0.3 , 0.2 , 0.05])
        """
        return self.chained_transform.inputs_to_chained(q, v)

    def inputs_from_power(self, q, u) -> np.ndarray:
        """AUV inputs v of power-form inputs u at q.

        Parameters
        ----------
        q : array_like, shape (6,) or (N, 6)
            As for :meth:`to_power`.
        u : array_like, shape (4,) or (N, 4)
            Power-form inputs ``(u1, u2, u3, u4)`` (the chained inputs).

        Examples
        --------
        >>> import numpy as np
        >>> auv_power().inputs_from_power(np.zeros(6), [1.0, 0.3, 0.2, 0.05])
        array([ 1. ,  0.1, -0.2,  0.3])
        """
        return self.chained_transform.inputs_from_chained(q, u)

    def check_domain(self, q) -> np.ndarray:
        """The domain is that of the chained coordinates (the power map is global).

        Returns ``q`` as an array, or raises :class:`~nonholonomic.SingularConfigurationError` outside it.

        Parameters
        ----------
        q : array_like, shape (6,) or (N, 6)
            As for :meth:`to_power`.

        Examples
        --------
        >>> auv_power().check_domain([0.0, 0.0, 0.0, 0.1, 0.2, 0.3])
        array([0. , 0. , 0. , 0.1, 0.2, 0.3])
        """
        return self.chained_transform.check_domain(q)

    def __repr__(self) -> str:
        return "AUVPowerTransform(auv -> chained(2,2,1) -> power(2,2,1))"


def auv_power(tolerance: float = DEFAULT_SINGULAR_TOLERANCE) -> AUVPowerTransform:
    """The AUV's power form (seed §4.5.2) as the composition AUV -> chained -> power (cached).

    Parameters
    ----------
    tolerance : float, optional
        Distance to the boundary of the chained coordinates' domain below which the maps refuse a state.

    Examples
    --------
    >>> T = auv_power()
    >>> T is auv_power(), T.power.state_names
    (True, ('y1', 'y2', 'y3', 'y4', 'z1', 'z2'))
    """
    return _auv_power(check_tolerance(tolerance, "tolerance", where="auv_power"))


@cache
def _auv_power(tolerance: float) -> AUVPowerTransform:
    return AUVPowerTransform(tolerance)
