"""The multi-chain, single-generator chained form (seed §3.3, eq. (3.19) and (3.24)).

A chained form with generator ``x_1`` and chains ``j = 1..c`` of lengths ``L_j`` is

    x_1'     = u_1                        (the generator)
    x_j^0'   = u_{j+1}                    (top of chain j)
    x_j^k'   = x_j^(k-1) u_1,  k = 1..L_j - 1   (each level driven by the one above it)

so it has ``n = 1 + sum(L_j)`` states and ``m = 1 + c`` inputs.  The states are numbered
``x1..xn`` in the order generator | chain 1 (top first) | chain 2 | ...; the inputs are
``u1..um``.  The unicycle's chained form has chain lengths ``(2,)``, the kinematic car's
``(3,)`` and the AUV's form (seed eq. (3.24)) ``(2, 2, 1)``:
``x1 | x2, x3 | x4, x5 | x6``.

The seed writes the same structure with a level index counted from the top,
``x_j^0 = `` top and ``n_j = L_j - 1`` levels below it (so ``sum n_j = n - m``).

This module also holds the small array helpers shared by the transformations of
:mod:`nonholonomic.forms` (one state or a batch, row-named errors).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import sympy as sp

from ..core.errors import ArgumentError, ArgumentIndexError, ArgumentTypeError
from ..core.singularity import Condition, refuse_singular
from ..core.system import DriftlessSystem
from ..core.validation import check_array, check_integer

__all__ = ["MAX_STATES", "ChainStructure", "ChainedSystem", "chain_structure", "chained_form"]

#: Largest chained (or power) form built: beyond this the symbolic construction takes minutes.
MAX_STATES = 1000


@dataclass(frozen=True)
class ChainStructure:
    """Where the generator and the chains sit in the state vector.

    Attributes
    ----------
    chain_lengths : tuple of int
        Number of states in each chain (top included), in order.

    Examples
    --------
    >>> s = chain_structure((2, 2, 1))
    >>> s.n, s.m, s.chains
    (6, 4, ((1, 2), (3, 4), (5,)))
    >>> s.state_names
    ('x1', 'x2', 'x3', 'x4', 'x5', 'x6')
    >>> s.position(2), s.position(0)
    ((0, 1), None)
    """

    chain_lengths: tuple[int, ...]

    @property
    def n(self) -> int:
        """Number of states, ``1 + sum(chain_lengths)``."""
        return 1 + sum(self.chain_lengths)

    @property
    def m(self) -> int:
        """Number of inputs, one per chain plus the generator's."""
        return 1 + len(self.chain_lengths)

    @cached_property
    def chains(self) -> tuple[tuple[int, ...], ...]:
        """0-based state indices of each chain, top first (the generator is index 0)."""
        chains, start = [], 1
        for length in self.chain_lengths:
            chains.append(tuple(range(start, start + length)))
            start += length
        return tuple(chains)

    @property
    def state_names(self) -> tuple[str, ...]:
        """``("x1", ..., "xn")``."""
        return tuple(f"x{i + 1}" for i in range(self.n))

    @property
    def input_names(self) -> tuple[str, ...]:
        """``("u1", ..., "um")``; ``u1`` drives the generator, ``u_{j+1}`` the top of chain j."""
        return tuple(f"u{i + 1}" for i in range(self.m))

    def position(self, index: int) -> tuple[int, int] | None:
        """``(chain, level)`` of state ``index`` (0-based, level 0 = top); None for the generator.

        Parameters
        ----------
        index : int
            A 0-based state index in ``0..n-1``; anything else is an
            :class:`~nonholonomic.core.errors.ArgumentIndexError`.

        Examples
        --------
        >>> s = chain_structure((2, 2, 1))
        >>> [s.position(i) for i in range(s.n)]
        [None, (0, 0), (0, 1), (1, 0), (1, 1), (2, 0)]
        """
        index = check_integer(index, "index", where="ChainStructure.position")
        for j, chain in enumerate(self.chains):
            if index in chain:
                return j, chain.index(index)
        if index == 0:
            return None
        raise ArgumentIndexError(
            "ChainStructure.position", "index", f"a state index in 0..{self.n - 1}", index
        )


def chain_structure(chain_lengths: Sequence[int]) -> ChainStructure:
    """Validate ``chain_lengths`` and return the :class:`ChainStructure`.

    Parameters
    ----------
    chain_lengths : sequence of int
        Number of states in each chain, top included; each at least 1, at most ``MAX_STATES - 1``
        states in all.

    Raises
    ------
    TypeError
        If ``chain_lengths`` is not a sequence of integers.
    ValueError
        If it is empty or a length is smaller than 1.

    Examples
    --------
    >>> chain_structure((3,)).chains
    ((1, 2, 3),)
    >>> chain_structure([2, 0])
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: chain_structure: chain_lengths[1] must be at least 1 ...
    """
    where = "chain_structure"
    if isinstance(chain_lengths, (str, bytes)) or not isinstance(chain_lengths, Sequence):
        raise ArgumentTypeError(where, "chain_lengths", "a sequence of positive integers", chain_lengths)
    lengths = []
    for i, length in enumerate(chain_lengths):
        if isinstance(length, (bool, np.bool_)) or not isinstance(length, (int, np.integer)):
            raise ArgumentTypeError(where, f"chain_lengths[{i}]", "an integer (a chain length)", length)
        if length < 1:
            raise ArgumentError(
                where,
                f"chain_lengths[{i}]",
                "at least 1 (every chain has at least one state, its top)",
                length,
            )
        lengths.append(int(length))
    if not lengths:
        raise ArgumentError(
            where,
            "chain_lengths",
            "a non-empty sequence (a chained form needs at least one chain besides the generator)",
            chain_lengths,
        )
    if sum(lengths) + 1 > MAX_STATES:
        raise ArgumentError(
            where,
            "chain_lengths",
            f"at most {MAX_STATES - 1} states in all (the symbolic construction grows with the size)",
            chain_lengths,
        )
    return ChainStructure(tuple(lengths))


class ChainedSystem(DriftlessSystem):
    """A chained-form :class:`~nonholonomic.core.system.DriftlessSystem` that knows its chains.

    Built by :func:`chained_form`; ``structure`` tells which state is in which chain.

    Examples
    --------
    >>> auv = chained_form((2, 2, 1))
    >>> isinstance(auv, ChainedSystem), auv.chain_lengths, auv.structure.chains
    (True, (2, 2, 1), ((1, 2), (3, 4), (5,)))
    """

    structure: ChainStructure

    @property
    def chain_lengths(self) -> tuple[int, ...]:
        """The chain lengths the system was built from."""
        return self.structure.chain_lengths


def chained_form(chain_lengths: Sequence[int], *, name: str | None = None) -> ChainedSystem:
    """The single-generator chained form with the given chain lengths (seed eq. (3.19), (3.24)).

    Parameters
    ----------
    chain_lengths : sequence of int
        Number of states of each chain, top included: ``(2,)`` is the unicycle's form,
        ``(3,)`` the car's, ``(2, 2, 1)`` the AUV's (seed eq. (3.24)).
    name : str, optional
        Name used in messages (default ``"chained(2,2,1)"`` and so on).

    Returns
    -------
    ChainedSystem
        States ``x1..xn``, inputs ``u1..um``; field ``g1 = d/dx1 + sum_j sum_k x_j^(k-1) d/dx_j^k``
        and ``g_{j+1} = d/dx_j^0``.

    Examples
    --------
    >>> car = chained_form((3,))
    >>> car.G
    Matrix([
    [ 1, 0],
    [ 0, 1],
    [x2, 0],
    [x3, 0]])
    >>> auv = chained_form((2, 2, 1))
    >>> auv.rhs([0, 1.0, 0, 2.0, 0, 0], [1.0, 0, 0, 3.0])
    array([1., 0., 1., 0., 2., 3.])
    """
    structure = chain_structure(chain_lengths)
    if name is not None and not isinstance(name, str):
        raise ArgumentTypeError("chained_form", "name", "a string", name)
    x = sp.symbols(structure.state_names, real=True)
    g1 = sp.zeros(structure.n, 1)
    g1[0] = 1
    tops = []
    for chain in structure.chains:
        for k in range(1, len(chain)):
            g1[chain[k]] = x[chain[k - 1]]
        top = sp.zeros(structure.n, 1)
        top[chain[0]] = 1
        tops.append(top)
    label = "chained(" + ",".join(map(str, structure.chain_lengths)) + ")"
    system = ChainedSystem(
        x,
        [g1, *tops],
        inputs=structure.input_names,
        name=name or label,
        state_ranges=dict.fromkeys(structure.state_names, (-2.0, 2.0)),
    )
    system.structure = structure
    return system


# ---------------------------------------------------------------------- shared array helpers
def as_rows(values, size: int, *, name: str, what: str) -> tuple[np.ndarray, bool]:
    """``values`` as a float array of shape (N, size) and whether it was a single row.

    Accepts shape ``(size,)`` (one) or ``(N, size)`` (a batch); anything else, or a
    non-finite entry, is an :class:`~nonholonomic.core.errors.ArgumentError` naming ``name`` (the map)
    and ``what`` (the argument).
    """
    array = check_array(values, what, where=name, shape=(..., size), ndim=(1, 2), allow_empty=True)
    if array.ndim == 1 and array.size == 0:
        raise ArgumentError(
            name, what, f"an array of shape ({size},) or (N, {size})", received_text="shape (0,)"
        )
    single = array.ndim == 1
    return array.reshape(-1, size), single


def pair_rows(
    a: np.ndarray, b: np.ndarray, *, name: str, what: str = "the inputs"
) -> tuple[np.ndarray, np.ndarray]:
    """Broadcast two (N, .) row batches against each other (N equal, or one of them 1)."""
    na, nb = a.shape[0], b.shape[0]
    if na != nb and 1 not in (na, nb):
        raise ArgumentError(
            name,
            what,
            f"one row, or one row per state ({na})",
            received_text=f"a batch of {nb}",
            detail=f"a batch of {na} states cannot be paired with a batch of {nb} inputs",
        )
    count = max(na, nb)
    return np.broadcast_to(a, (count, a.shape[1])), np.broadcast_to(b, (count, b.shape[1]))


def finish(rows: np.ndarray, single: bool) -> np.ndarray:
    """Undo :func:`as_rows`: a single row comes back with shape (size,)."""
    rows = np.array(rows, dtype=float)
    return rows[0] if single else rows


def refuse(
    name: str,
    values: np.ndarray,
    conditions: Sequence[tuple[str, tuple[str, ...]]],
    single: bool,
    *,
    domain: str,
    tolerance: float,
) -> None:
    """Raise :class:`SingularConfigurationError` for the first row of ``values`` (N, k) outside the domain.

    Guard k holds where ``values[:, k] > tolerance``; ``conditions[k]`` is its text (for example
    ``"cos(psi) > 0"``) and the states it involves.  The refusal is the library's one singularity
    guard, :func:`nonholonomic.core.singularity.refuse_singular`, on domain conditions.

    Parameters
    ----------
    name : str
        The map that refuses.
    values : numpy.ndarray
        Guard values, shape (N, k).
    conditions : sequence of (str, tuple of str)
        The inequality that must hold and the states it involves, one per guard.
    single : bool
        Whether the caller was given one state (no row is named).
    domain : str
        A sentence describing the domain, appended to the message.
    tolerance : float
        Guard values at or below it are refused.

    Examples
    --------
    >>> import numpy as np
    >>> refuse("f", np.array([[0.5], [-0.5]]), [("cos(psi) > 0", ("psi",))], False, domain="", tolerance=1e-6)
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.SingularConfigurationError: f: outside the domain: cos(psi) > 0 fails; here ...
    """
    values = np.asarray(values, dtype=float)
    refuse_singular(
        values[0] if single else values,
        [Condition.from_inequality(text, states) for text, states in conditions],
        tolerance,
        owner=name,
        what="outside the domain:",
        hint=domain,
        signed=True,
    )
