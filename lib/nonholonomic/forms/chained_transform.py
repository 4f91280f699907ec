"""Any two-input driftless system to the chained form, with the conditions checked (Murray 1994).

A two-input system ``q' = g1(q) v1 + g2(q) v2`` on n states is converted to the single-chain chained form
(``chained_form((n - 1,))``)

    x1' = u1,   x2' = u2,   x3' = x2 u1,   ...,   xn' = x_{n-1} u1

by coordinates ``x = Phi(q)`` and inputs ``u = beta(q) v`` built from two functions h1, h2 (Murray and
Sastry 1993, *Nonholonomic motion planning: steering using sinusoids*, §IV; Murray 1994, *Nilpotent bases
for distributions and control systems*).  With a generator field f1 (``L_f1 h1 = 1``) and a second field f2
of the same distribution (``L_f2 h1 = 0``), the **conditions** are, on an open region:

* ``Delta0 = span{f1, f2, ad_f1 f2, ..., ad_f1^(n-2) f2}`` has rank n;
* ``Delta1 = span{f2, ad_f1 f2, ..., ad_f1^(n-2) f2}`` has constant rank n - 1 and is involutive (dh1
  annihilates it);
* ``Delta2 = span{f2, ad_f1 f2, ..., ad_f1^(n-3) f2}`` has constant rank n - 2 and is involutive, and h2 is
  a function, independent of h1, whose differential annihilates Delta2.

Then (brackets with the seed's convention (2.10), ``[f, g] = (dg/dq) f - (df/dq) g``)

    x1 = h1,   x_n = h2,   x_k = L_f1 x_(k+1)  (k = n-1, ..., 2),

    u = beta(q) v,   beta = [[L_g1 x1, L_g2 x1], [L_g1 x2, L_g2 x2]]   (the rates of x1 and x2),

and the push-forward identity ``(dPhi/dq) G(q) = G_chained(Phi(q)) beta(q)`` holds (it is proved
symbolically for every conversion, entry by entry).

**Choosing the inputs.**  The conditions depend on which combination of the inputs drives the generator.
:func:`chained_transform` tries, in order: the Murray-Sastry test on the fields as given (``f1 = g1``, h1
from ``dh1 . Delta1 = 0``), the same with the inputs swapped, and then each state as h1, with f2 the field
of ``span{g1, g2}`` that h1 does not feel (``f2 = (L_g2 h1) g1 - (L_g1 h1) g2``, a feedback transformation
when both derivatives are non-zero) and ``f1 = g_i / L_gi h1``.  h2 is searched among the states and by
integrating the covector that annihilates Delta2 (sympy's ``integrate``).  Of the conversions that pass,
the one whose domain contains the reference configuration (default: the origin) with the fewest
singular conditions is kept.  User-supplied h1, h2 are verified the same way.

**Domain.**  The transform is valid on the cell of ``{d_k(q) != 0}`` that contains the reference
configuration, where the d_k are the singular factors of the model, the denominators of Phi and beta and
the factors of ``det beta`` (where the chain loses its input, which is also where ``dPhi/dq`` is
singular).  Outside it (within ``tolerance``) every map raises
:class:`~nonholonomic.SingularConfigurationError` naming the condition.

A system that fails a condition for every choice gets :class:`NotConvertibleError`, whose ``condition``
names what failed (for an involutive system: ``"Delta0 spans R^n"``).

Examples
--------
>>> import numpy as np
>>> import nonholonomic as nh
>>> T = chained_transform(nh.models.unicycle())
>>> T.map.T
Matrix([[theta, x*cos(theta) + y*sin(theta), x*sin(theta) - y*cos(theta)]])
>>> q = np.array([1.0, 2.0, 0.3])
>>> np.allclose(T.from_chained(T.to_chained(q)), q)
True
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import sympy as sp

from ..core.errors import ArgumentError, NonholonomicError, SingularConfigurationError
from ..core.numeric import compile_matrix
from ..core.symbolic import is_zero
from ..core.system import DEFAULT_SINGULAR_TOLERANCE, DriftlessSystem
from ..core.validation import check_array, check_expression, check_instance, check_integer, check_tolerance
from ._chained_inverse import symbolic_inverse
from ._chained_search import (
    Candidate,
    Context,
    NoConversion,
    factor_values,
    search,
    simplify,
    simplify_matrix,
)
from .chained import ChainedSystem, as_rows, chained_form, finish, pair_rows, refuse

__all__ = ["CONDITIONS", "ChainedTransform", "NotConvertibleError", "chained_transform"]

#: The conditions :func:`chained_transform` checks, in order; :attr:`NotConvertibleError.condition` is one.
CONDITIONS = (
    "two inputs",
    "Delta0 spans R^n",
    "Delta1 has rank n-1",
    "Delta1 is involutive",
    "Delta2 has rank n-2",
    "Delta2 is involutive",
    "h1",
    "h2",
    "domain",
)

_SAMPLES = 24


class NotConvertibleError(NonholonomicError, ValueError):
    """A system that :func:`chained_transform` cannot convert, naming the condition that failed.

    Attributes
    ----------
    condition : str
        One of :data:`CONDITIONS`.
    system : str
        The system's name.
    attempts : tuple of str
        What was tried (one line per choice of h1) and why it failed.

    Parameters
    ----------
    message : str
        The sentence shown (it names the function, the system and the failed condition).
    condition, system, attempts
        Stored as the attributes above.

    Examples
    --------
    >>> import nonholonomic as nh
    >>> try:
    ...     chained_transform(nh.models.auv())
    ... except NotConvertibleError as error:
    ...     print(error.condition, isinstance(error, ValueError))
    two inputs True
    """

    def __init__(self, message: str, *, condition: str, system: str, attempts: Sequence[str] = ()) -> None:
        self.condition = condition
        self.system = system
        self.attempts = tuple(attempts)
        super().__init__(message)


# --------------------------------------------------------------------------------------- the result
class ChainedTransform:
    """A two-input system's transformation to the chained form and back (built by :func:`chained_transform`).

    Numeric maps accept one state ``(n,)`` or a batch ``(N, n)``; inputs ``(2,)`` or ``(N, 2)``.  They use the
    system's parameter values (for example the wheelbase).

    Attributes
    ----------
    system : DriftlessSystem
        The system converted, ``q' = g1 v1 + g2 v2``.
    chained : ChainedSystem
        The target, ``chained_form((n - 1,))``: states x1..xn, inputs u1, u2.
    h : tuple of sympy.Expr
        ``(h1, h2)``: ``x1 = h1``, ``xn = h2``.
    f1, f2 : sympy.Matrix
        The generator (``L_f1 h1 = 1``) and the chain field (``L_f2 h1 = 0``) of ``span{g1, g2}``.
    choice : str
        How the inputs were combined (ordering as given, swapped or a feedback).
    conditions : dict of str to str
        Each of Murray's conditions with what was measured (generic ranks, involutivity).
    attempts : tuple of str
        The choices of h1, h2 tried, and their outcome.
    map : sympy.Matrix
        ``x = Phi(q)``, a column of n entries.
    jacobian : sympy.Matrix
        ``dPhi/dq``.
    beta, beta_inverse : sympy.Matrix
        ``u = beta(q) v`` and ``v = beta(q)^{-1} u`` (2 x 2).
    inverse_map : sympy.Matrix or None
        ``q = Phi^{-1}(x)`` in the chained symbols when sympy could solve for it (else the inverse is
        computed by Newton's method).
    singular_factors : tuple of sympy.Expr
        The factors d_k(q) that must not vanish; the domain is the cell of ``{d_k != 0}`` holding the
        reference.
    reference : ndarray
        The configuration whose cell is the domain.
    identity_proved : bool
        Whether ``(dPhi/dq) G = G_chained(Phi) beta`` was proved entry by entry (for large expressions it
        follows from the conditions checked symbolically and is confirmed numerically).
    numeric_gap : float
        The push-forward gap at 200 random states of the domain (see :meth:`push_forward_gap`).
    tolerance : float
        Distance to the domain's boundary below which the maps refuse a state.

    Parameters
    ----------
    ctx, candidate
        The search's internal state and the conversion it chose (built by :func:`chained_transform`;
        not for direct use).
    attempts, tolerance
        Stored as the attributes above.

    Examples
    --------
    >>> import numpy as np
    >>> import nonholonomic as nh
    >>> T = chained_transform(nh.models.unicycle())
    >>> T.h, T.identity_proved, T.singular_conditions
    ((theta, x*sin(theta) - y*cos(theta)), True, ())
    >>> T.beta
    Matrix([
    [0,                         1],
    [1, -x*sin(theta) + y*cos(theta)]])
    """

    def __init__(self, ctx: Context, candidate: Candidate, attempts: Sequence[str], tolerance: float) -> None:
        system = ctx.system
        self.system = system
        self.states = ctx.states
        self.tolerance = tolerance
        self.reference = ctx.reference.copy()
        self.chained: ChainedSystem = chained_form((system.n - 1,), name=f"{system.name} chained form")
        self.chained_states = self.chained.states
        self.attempts = tuple(attempts)
        self._values = ctx.values
        self._store(candidate)
        self._compile_domain(ctx)
        self._compile_maps(ctx)
        self.identity_proved = self._prove_identity()
        self._find_inverse(ctx)

    def _store(self, candidate: Candidate) -> None:
        """The conversion's symbolic pieces: h, f1, f2, the map, its jacobian, beta and its inverse."""
        self.h = (candidate.h1, candidate.h2)
        self.f1, self.f2 = candidate.f1, candidate.f2
        self.choice = candidate.choice
        self.conditions = dict(candidate.conditions)
        self.map = candidate.map
        self.beta = candidate.beta
        self.jacobian = self.map.jacobian(self.states)
        det = simplify(self.beta.det())
        self.beta_determinant = det
        inverse = self.beta.adjugate() / det
        self.beta_inverse = simplify_matrix(inverse) if sp.count_ops(inverse) < 400 else inverse
        self.singular_factors = tuple(candidate.factors)

    def _compile_domain(self, ctx: Context) -> None:
        """The signs of the singular factors at the reference, the conditions they state and their guard."""
        factor_at_reference = factor_values(ctx, self.singular_factors, self.reference[None, :])[0]
        self._signs = np.sign(factor_at_reference)
        self._conditions = tuple(
            (
                f"{sp.sstr(f)} {'>' if s > 0 else '<'} 0",
                tuple(str(v) for v in self.states if v in f.free_symbols),
            )
            for f, s in zip(self.singular_factors, self._signs)
        )
        self._guards = ctx.numeric(sp.Matrix(self.singular_factors)) if self.singular_factors else None

    def _compile_maps(self, ctx: Context) -> None:
        """The numeric map, jacobian, beta and beta inverse."""
        self._map = ctx.numeric(self.map)
        self._jacobian = ctx.numeric(self.jacobian)
        self._beta = ctx.numeric(self.beta)
        self._beta_inverse = ctx.numeric(self.beta_inverse)

    def _find_inverse(self, ctx: Context) -> None:
        """The closed-form inverse map when sympy finds one on sample states of the domain (else Newton)."""
        cell = self.sample_states(np.random.default_rng(7), 12, margin=0.05)
        self.inverse_map = symbolic_inverse(ctx, self.map, self.chained_states, cell)
        self._inverse = None
        if self.inverse_map is not None:
            self._inverse = compile_matrix(self.inverse_map.xreplace(self._values), self.chained_states)

    # ---------------------------------------------------------------------------- verification
    def _prove_identity(self) -> bool:
        """``(dPhi/dq) G = G_chained(Phi) beta``, entry by entry, symbolically (for moderate sizes).

        Rows x1, x2 hold by the definition of beta.  Row k >= 3 reads ``L_gj x_k = x_(k-1) L_gj h1``: with
        ``g_j = (L_gj h1) f1 + c_j f2`` and ``x_(k-1) = L_f1 x_k`` it is ``c_j L_f2 x_k = 0``, which follows
        from
        ``dh2 . Delta2 = 0`` (checked symbolically by the search).  Large expressions are therefore checked
        numerically only (200 random states of the domain); the result says which.
        """
        lhs = self.jacobian * self.system.G
        rhs = self.chained.G.xreplace(dict(zip(self.chained_states, self.map))) * self.beta
        small = sum(sp.count_ops(e) for e in self.map) < 600
        proved = small and all(is_zero(simplify(a - b)) for a, b in zip(lhs, rhs))
        gap = self.push_forward_gap(self.sample_states(np.random.default_rng(3), 200))
        if not gap < 1e-7:  # pragma: no cover - a derivation error would land here
            raise AssertionError(f"chained_transform: the push-forward identity fails (gap {gap:.3g})")
        self.numeric_gap = gap
        return proved

    def push_forward_gap(self, q) -> float:
        """``max |(dPhi/dq) G(q) beta(q)^{-1} - G_chained(Phi(q))|`` over the states q.

        Each entry's gap is divided by ``1 + `` the sum of the magnitudes of the terms that make it up (near
        the
        boundary of the domain the terms are large and cancel), so round-off counts as ~1e-16.

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            As for :meth:`to_chained` (each in the domain).

        Examples
        --------
        >>> import numpy as np
        >>> import nonholonomic as nh
        >>> T, q = chained_transform(nh.models.unicycle()), np.array([1.0, 2.0, 0.3])
        >>> T.push_forward_gap([q, [0.0, 0.0, 1.0]]) < 1e-12
        True
        """
        rows, _ = self._checked(q, "chained_transform.push_forward_gap")
        J = self._jacobian(rows)
        G = self.system.G_numeric(rows)
        B = self._beta_inverse(rows)
        pushed = np.einsum("nij,njk,nkl->nil", J, G, B)
        scale = np.einsum("nij,njk,nkl->nil", np.abs(J), np.abs(G), np.abs(B))  # size of the terms summed
        target = self.chained.G_numeric(self._map(rows)[..., 0])
        return float(np.max(np.abs(pushed - target) / (1.0 + scale)))

    # ---------------------------------------------------------------------------- domain
    @property
    def singular_conditions(self) -> tuple[str, ...]:
        """The domain as inequalities, for example ``("cos(theta) > 0", "cos(phi) > 0")``."""
        return tuple(text for text, _ in self._conditions)

    @property
    def domain_description(self) -> str:
        """One sentence saying where the transform is valid."""
        if not self._conditions:
            return f"{self.system.name}: the chained coordinates are defined for every state"
        return f"{self.system.name}: the chained coordinates are valid where " + ", ".join(
            self.singular_conditions
        )

    def domain_margins(self, q) -> np.ndarray:
        """The singular factors at q, signed to be positive inside the domain: shape (k,) or (N, k).

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            The state(s), as for :meth:`to_chained`.

        Examples
        --------
        >>> import nonholonomic as nh
        >>> T = chained_transform(nh.models.kinematic_car(wheelbase=1.0))  # states (x, y, theta, phi)
        >>> T.singular_conditions, T.domain_margins([0.0, 0.0, 0.3, 0.2]).round(4)
        (('cos(phi) > 0', 'cos(theta) > 0'), array([0.9801, 0.9553]))
        """
        rows, single = as_rows(q, self.system.n, name="chained_transform.domain_margins", what="q")
        if self._guards is None:
            return finish(np.ones((len(rows), 0)), single)
        return finish(self._guards(rows)[..., 0] * self._signs, single)

    def _checked(self, q, name: str, what: str = "q") -> tuple[np.ndarray, bool]:
        """q as rows, refused outside the domain."""
        rows, single = as_rows(q, self.system.n, name=name, what=what)
        if self._guards is not None:
            values = self._guards(rows)[..., 0] * self._signs
            refuse(
                name,
                values,
                self._conditions,
                single,
                domain=self.domain_description,
                tolerance=self.tolerance,
            )
        return rows, single

    def check_domain(self, q) -> np.ndarray:
        """Return q as an array, or raise :class:`~nonholonomic.SingularConfigurationError` outside.

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            The state(s) to check (each a state of the system).

        Examples
        --------
        >>> import nonholonomic as nh
        >>> T = chained_transform(nh.models.kinematic_car(wheelbase=1.0))
        >>> T.check_domain([0.0, 0.0, 2.0, 0.0])  # theta = 2 rad: cos(theta) < 0
        Traceback (most recent call last):
        ...
        nonholonomic.core.errors.SingularConfigurationError: chained_transform.check_domain: ... cos(theta)...
        """
        rows, single = self._checked(q, "chained_transform.check_domain")
        return finish(rows, single)

    def in_domain(self, q) -> np.ndarray | bool:
        """Boolean mask (or bool) of the states inside the domain (by more than the tolerance).

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            The state(s), as for :meth:`to_chained`.

        Examples
        --------
        >>> import nonholonomic as nh
        >>> T = chained_transform(nh.models.kinematic_car(wheelbase=1.0))  # states (x, y, theta, phi)
        >>> T.in_domain([0.0, 0.0, 0.3, 0.2]), T.in_domain([[0, 0, 0.3, 0.2], [0, 0, 2.0, 0]]).tolist()
        (True, [True, False])
        """
        margins = np.asarray(self.domain_margins(q))
        inside = np.all(margins > self.tolerance, axis=-1)
        return bool(inside) if inside.ndim == 0 else inside

    def sample_states(self, rng: np.random.Generator, count: int, *, margin: float = 0.05) -> np.ndarray:
        """``count`` random states (from ``state_ranges``) inside the domain by at least ``margin``.

        Parameters
        ----------
        rng : numpy.random.Generator
            The random generator.
        count : int
            How many states (non-negative).
        margin : float, default 0.05
            How far inside the domain (and inside the system's ``state_ranges``) every state lies.

        Examples
        --------
        >>> import numpy as np
        >>> import nonholonomic as nh
        >>> T = chained_transform(nh.models.kinematic_car(wheelbase=1.0))
        >>> q = T.sample_states(np.random.default_rng(0), 5)
        >>> q.shape, bool(np.all(T.domain_margins(q) > 0.05))
        ((5, 4), True)
        """
        count = check_integer(count, "count", where="chained_transform.sample_states", minimum=0)
        kept: list[np.ndarray] = []
        for _ in range(200):
            if sum(len(k) for k in kept) >= count:
                break
            q = self.system.sample_states(rng, max(4 * count, 16), margin=margin)
            inside = np.all(np.asarray(self.domain_margins(q)).reshape(len(q), -1) > margin, axis=1)
            kept.append(q[inside])
        states = np.concatenate(kept) if kept else np.zeros((0, self.system.n))
        return states[:count]

    # ---------------------------------------------------------------------------- maps
    def to_chained(self, q) -> np.ndarray:
        """Chained coordinates ``x = Phi(q)`` of one state (n,) or a batch (N, n).

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            State(s) of the system.
            Each must lie in the domain.

        Examples
        --------
        >>> import numpy as np
        >>> import nonholonomic as nh
        >>> T, q = chained_transform(nh.models.unicycle()), np.array([1.0, 2.0, 0.3])
        >>> T.to_chained(q).round(4)  # (theta, x cos(theta) + y sin(theta), x sin(theta) - y cos(theta))
        array([ 0.3   ,  1.5464, -1.6152])
        """
        rows, single = self._checked(q, "chained_transform.to_chained")
        return finish(self._map(rows)[..., 0], single)

    def from_chained(self, x, *, guess=None) -> np.ndarray:
        """The state ``q = Phi^{-1}(x)`` in the domain: the closed form if sympy found one, else Newton.

        Parameters
        ----------
        x : array_like, shape (n,) or (N, n)
            Chained coordinates.
        guess : array_like, optional
            Starting states for Newton's method (default: the reference configuration); used only when
            there is no closed-form inverse.

        Raises
        ------
        SingularConfigurationError
            When the preimage is outside the domain (or Newton's method finds none).

        Examples
        --------
        >>> import numpy as np
        >>> import nonholonomic as nh
        >>> T = chained_transform(nh.models.unicycle())
        >>> T.from_chained([0.3, 1.5463769, -1.61515277]).round(6)
        array([1. , 2. , 0.3])
        """
        name = "chained_transform.from_chained"
        rows, single = as_rows(x, self.system.n, name=name, what="x")
        if self._inverse is not None:
            with np.errstate(all="ignore"):
                q = self._inverse(rows)[..., 0]
        else:
            q = self._newton(rows, guess, name)
        bad = ~np.all(np.isfinite(q), axis=1)
        if np.any(bad):
            row = int(np.argmax(bad))
            raise SingularConfigurationError(
                f"{name}: x{'' if single else f' in row {row}'} has no preimage in the domain "
                f"({self.domain_description})",
                states=tuple(self.system.state_names),
                reason="x outside the image of the domain",
                row=None if single else row,
            )
        rows_q, _ = self._checked(q, name)
        return finish(rows_q, single)

    def _newton(self, x: np.ndarray, guess, name: str) -> np.ndarray:
        """Newton's method for ``Phi(q) = x`` from the guess (NaN rows where it does not converge)."""
        if guess is None:
            q = np.broadcast_to(self.reference, x.shape).copy()
        else:
            q = np.array(
                np.broadcast_to(check_array(guess, "guess", where=name, shape=(..., self.system.n)), x.shape)
            )
        for _ in range(60):
            with np.errstate(all="ignore"):
                residual = self._map(q)[..., 0] - x
                step = np.linalg.solve(self._jacobian(q), residual[..., None])[..., 0]
            q = q - step
            if np.all(np.abs(step) < 1e-13 * (1 + np.abs(q))):
                break
        with np.errstate(all="ignore"):
            residual = np.max(np.abs(self._map(q)[..., 0] - x) / (1 + np.abs(x)), axis=1)
        q[~(residual < 1e-9)] = np.nan
        return q

    def jacobian_at(self, q) -> np.ndarray:
        """``dPhi/dq`` at one state (n, n) or a batch (N, n, n).

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            As for :meth:`to_chained` (each in the domain).

        Examples
        --------
        >>> import numpy as np
        >>> import nonholonomic as nh
        >>> T, q = chained_transform(nh.models.unicycle()), np.array([1.0, 2.0, 0.3])
        >>> T.jacobian_at(q)[0]  # x1 = theta
        array([0., 0., 1.])
        """
        rows, single = self._checked(q, "chained_transform.jacobian_at")
        out = self._jacobian(rows)
        return out[0] if single else out

    def inputs_to_chained(self, q, v) -> np.ndarray:
        """Chained inputs ``u = beta(q) v``.

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            State(s) of the system.
        v : array_like, shape (2,) or (N, 2)
            The system's inputs; a single state or input is paired with every row of the other
            argument's batch.

        Examples
        --------
        >>> import numpy as np
        >>> import nonholonomic as nh
        >>> T, q = chained_transform(nh.models.unicycle()), np.array([1.0, 2.0, 0.3])
        >>> u = T.inputs_to_chained(q, [1.0, 0.5])  # v = (forward speed, turn rate): u1 = theta' = 0.5
        >>> u.round(4)
        array([0.5   , 1.8076])
        """
        return self._apply(self._beta, q, v, "chained_transform.inputs_to_chained", "v")

    def inputs_from_chained(self, q, u) -> np.ndarray:
        """The system's inputs ``v = beta(q)^{-1} u``.

        Parameters
        ----------
        q : array_like, shape (n,) or (N, n)
            State(s) of the system.
        u : array_like, shape (2,) or (N, 2)
            Chained inputs; a single state or input is paired with every row of the other argument's
            batch.

        Examples
        --------
        >>> import numpy as np
        >>> import nonholonomic as nh
        >>> T, q = chained_transform(nh.models.unicycle()), np.array([1.0, 2.0, 0.3])
        >>> T.inputs_from_chained(q, T.inputs_to_chained(q, [1.0, 0.5]))
        array([1. , 0.5])
        """
        return self._apply(self._beta_inverse, q, u, "chained_transform.inputs_from_chained", "u")

    def _apply(self, matrix, q, w, name: str, what: str) -> np.ndarray:
        """``matrix(q) w`` row by row, q checked against the domain."""
        rows, single_q = self._checked(q, name)
        inputs, single_w = as_rows(w, 2, name=name, what=what)
        rows, inputs = pair_rows(rows, inputs, name=name, what=what)
        out = np.einsum("nij,nj->ni", matrix(rows), inputs)
        return finish(out, single_q and single_w)

    def input_expression(self, u: sp.Matrix) -> sp.Matrix:
        """``beta(q)^{-1} u`` as a sympy column (``u`` a column of two expressions, for example of time).

        Parameters
        ----------
        u : sympy.Matrix or sequence of two expressions
            The chained inputs ``(u1, u2)``, for example functions of time of an open-loop steering law.

        Examples
        --------
        >>> import sympy as sp
        >>> import nonholonomic as nh
        >>> T = chained_transform(nh.models.unicycle())
        >>> t = sp.Symbol("t")
        >>> T.input_expression([1, sp.cos(t)])
        Matrix([
        [x*sin(theta) - y*cos(theta) + cos(t)],
        [                                   1]])
        """
        u = sp.Matrix(u)
        if u.shape != (2, 1):
            raise ArgumentError(
                "chained_transform.input_expression",
                "u",
                "a column of 2 expressions",
                received_text=f"shape {u.shape}",
            )
        return self.beta_inverse * u

    def __repr__(self) -> str:
        return (
            f"ChainedTransform({self.system.name} -> chained({self.system.n - 1}), "
            f"h1 = {self.h[0]}, h2 = {self.h[1]}; {self.choice})"
        )


_CACHE: dict[tuple, ChainedTransform] = {}


def _system_key(system: DriftlessSystem) -> tuple:
    """What makes two systems the same for the cache: name, fields, states and parameter values."""
    return (
        system.name,
        sp.srepr(system.G),
        tuple(sp.srepr(s) for s in system.states),
        tuple((sp.srepr(p), v) for p, v in system.parameters.items()),
    )


def chained_transform(
    system: DriftlessSystem,
    h1=None,
    h2=None,
    *,
    reference=None,
    tolerance: float = DEFAULT_SINGULAR_TOLERANCE,
) -> ChainedTransform:
    """Convert a two-input driftless system to the chained form, checking Murray's conditions.

    Parameters
    ----------
    system : DriftlessSystem
        ``q' = g1(q) v1 + g2(q) v2`` on n >= 2 states, states in any order.
    h1, h2 : sympy expressions, optional
        The functions that become ``x1`` and ``xn``.  When omitted they are searched (see the module
        docstring); when given they are verified (``dh1`` annihilates Delta1, ``dh2`` annihilates Delta2,
        independent).  ``h2`` may be given without ``h1``.
    reference : array_like, optional
        A configuration inside the wanted domain (default: the origin).  The domain is the cell of
        ``{d_k(q) != 0}`` that contains it.
    tolerance : float
        Distance to the domain's boundary below which the numeric maps refuse a state.

    Returns
    -------
    ChainedTransform
        Built once per (system, h1, h2, reference, tolerance) and cached.

    Raises
    ------
    NotConvertibleError
        If a condition fails for every choice tried; ``condition`` names it (see :data:`CONDITIONS`).

    Examples
    --------
    The kinematic car: h1 = x, h2 = y (its flat outputs), generator ``f1 = g1 / cos(theta)``.

    >>> import nonholonomic as nh
    >>> T = chained_transform(nh.models.kinematic_car(wheelbase=1.0))
    >>> T.h
    (x, y)
    >>> T.map.T
    Matrix([[x, sin(phi)/(l*cos(phi)*cos(theta)**3), sin(theta)/cos(theta), y]])
    >>> T.singular_conditions
    ('cos(phi) > 0', 'cos(theta) > 0')

    An involutive system cannot be converted:

    >>> import sympy as sp
    >>> a, b, c = sp.symbols("a b c", real=True)
    >>> flat = nh.DriftlessSystem((a, b, c), [[1, 0, 0], [0, 1, 0]], name="planar")
    >>> chained_transform(flat)
    Traceback (most recent call last):
    ...
    nonholonomic.forms.chained_transform.NotConvertibleError: ... 'Delta0 spans R^n' fails ...
    """
    where = "chained_transform"
    system = check_instance(
        system, "system", where=where, types=DriftlessSystem, expected="a DriftlessSystem"
    )
    tolerance = check_tolerance(tolerance, "tolerance", where=where)
    _check_shape(system, where)
    given = [
        None if h is None else _given_function(system, h, label, where)
        for label, h in (("h1", h1), ("h2", h2))
    ]
    if reference is None:
        ref = np.zeros(system.n)
    else:
        ref = check_array(reference, "reference", where=where, shape=(system.n,))
    key = (_system_key(system), *(None if h is None else sp.srepr(h) for h in given), tuple(ref), tolerance)
    if key in _CACHE:
        return _CACHE[key]
    samples = system.sample_states(np.random.default_rng(20240613), _SAMPLES, margin=0.1)
    ctx = Context(
        system=system, states=system.states, values=dict(system.parameters), samples=samples, reference=ref
    )
    try:
        candidate, attempts = search(ctx, *given)
    except NoConversion as failed:
        raise _not_convertible(system, failed.failure, failed.attempts, where) from None
    if not candidate.reference_inside:
        ctx.reference = _reference_inside(ctx, candidate, attempts, given_reference=reference is not None)
    transform = ChainedTransform(ctx, candidate, attempts, tolerance)
    _CACHE[key] = transform
    return transform


def _check_shape(system: DriftlessSystem, where: str) -> None:
    """Two inputs (else NotConvertibleError) and at least two states (else ArgumentError)."""
    if system.m != 2:
        raise NotConvertibleError(
            f"{where}: {system.name} has {system.m} inputs; the conversion of this function is for two-input "
            "systems (the AUV's four-input form is nh.forms.auv_chained())",
            condition="two inputs",
            system=system.name,
        )
    if system.n < 2:
        raise ArgumentError(where, "system", "a system with at least 2 states", system.n)


def _given_function(system: DriftlessSystem, h, label: str, where: str) -> sp.Expr:
    """A user's h1 or h2 as an expression in the system's own state and parameter symbols."""
    expr = check_expression(h, label, where=where)
    stray = expr.free_symbols - set(system.states) - set(system.parameters)
    by_name = {s.name: s for s in (*system.states, *system.parameters)}
    expr = expr.xreplace({s: by_name[s.name] for s in stray if s.name in by_name})
    stray = expr.free_symbols - set(system.states) - set(system.parameters)
    if stray:
        raise ArgumentError(
            where,
            label,
            "an expression in the system's states and parameters",
            received_text=f"{expr}, which depends on {sorted(map(str, stray))}",
        )
    return expr


def _not_convertible(
    system: DriftlessSystem, failure, attempts: Sequence[str], where: str
) -> NotConvertibleError:
    """The error for a system that fails a condition for every choice, naming the first failure."""
    return NotConvertibleError(
        f"{where}: {system.name} cannot be converted to the chained form: the condition "
        f"'{failure.condition}' fails ({failure.text}). Tried:\n  " + "\n  ".join(attempts),
        condition=failure.condition,
        system=system.name,
        attempts=attempts,
    )


def _reference_inside(ctx: Context, candidate: Candidate, attempts: Sequence[str], *, given_reference: bool):
    """A sample state inside the domain, for a default reference on the domain's boundary."""
    where = "chained_transform"
    if given_reference:
        raise NotConvertibleError(
            f"{where}: the reference configuration {ctx.reference.tolist()} is on the boundary of the domain "
            "of the "
            f"conversion with h1 = {candidate.h1}, h2 = {candidate.h2}",
            condition="domain",
            system=ctx.system.name,
            attempts=attempts,
        )
    values = factor_values(ctx, candidate.factors, ctx.samples)
    inside = np.all(np.isfinite(values) & (np.abs(values) > 0.05), axis=1)
    if not np.any(inside):
        raise NotConvertibleError(
            f"{where}: no sample state lies inside the domain of the conversion",
            condition="domain",
            system=ctx.system.name,
        )
    return ctx.samples[int(np.argmax(inside))]
