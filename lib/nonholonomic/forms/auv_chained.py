"""The AUV in chained form: coordinates, inputs, inverses and domain (seed §3.3, eq. (3.21)-(3.25)).

Construction (seed eq. (3.21)-(3.23), with the index slips of (3.22) corrected):

* ``f1 = g1 / (cos psi cos theta) = d/dx + tan(psi) d/dy - tan(theta) sec(psi) d/dz``
  (seed eq. (3.21)), normalised so that ``L_f1 x = 1``; ``f2, f3, f4 = g2, g3, g4``.
* ``h1 = x, h2 = y, h3 = z`` and ``h4 = (r32 - r23) / (1 + trace R)``.
* ``x1 = h1, x2 = L_f1 h2, x3 = h2, x4 = L_f1 h3, x5 = h3, x6 = h4`` (Lie derivatives computed
  with :func:`nonholonomic.core.lie.lie_derivative`), which gives

      x = (x, tan psi, y, -tan(theta) sec(psi), z, (r32 - r23)/(1 + trace R)).

  In terms of the rotation matrix ``R = [r_ij]``: ``x2 = r21/r11`` and ``x4 = r31/r11`` (the
  slopes of the body x axis), and ``x6`` is the **first Rodrigues (Gibbs) parameter** of R: for
  a rotation by the angle a about the unit axis n, ``x6 = n_1 tan(a/2)``.

Closed-form inverse.  With ``1 + r11 = 1 + cos psi cos theta`` and the identity
``(cos theta + cos psi)^2 + (sin psi sin theta)^2 = (1 + cos psi cos theta)^2``,

    x6 = tan((phi - alpha)/2),   alpha(theta, psi) = 2 atan(tan(theta/2) tan(psi/2)),

so ``psi = atan(x2)``, ``theta = -atan(x4 cos psi)`` and ``phi = alpha + 2 atan(x6)``.  The branch
is ``phi - alpha in (-pi, pi)``: the maximal interval on which x6 is defined, it contains
``phi = 0`` (``|alpha| < pi/2`` on the domain), and on it ``d x6/d phi = (1 + x6^2)/2 >= 1/2``.
The one excluded roll angle ``phi = alpha + pi`` is exactly ``1 + trace R = 0`` (a rotation by
pi, where the Gibbs parameter is infinite).  The inverse returns phi wrapped to (-pi, pi].

Domain.  The map is a diffeomorphism from

    D = {cos psi > 0, cos theta > 0, 1 + trace R > 0}   (angles taken modulo 2 pi)

onto all of R^6.  The signs matter: the Euler triples ``(phi + pi, pi - theta, psi + pi)`` give
the same R, hence the same chained coordinates, and the half ``r11 = cos psi cos theta < 0``
(vehicle heading towards -x) is mapped onto R^6 a second time; the seed's condition
``cos psi cos theta != 0`` alone does not make the map invertible.  Outside D (within the
tolerance of its boundary) every map raises :class:`~nonholonomic.SingularConfigurationError`.

Jacobian: ``det(d x/d q) = -(1 + r11) / ((1 + trace R) r11^2 cos psi)``: finite and non-zero on
D, infinite on its boundary.

Inputs (seed eq. (3.25), corrected): ``u = beta(q) v`` with the rows of ``(d x/d q) G(q)`` that
belong to ``x1, x2, x4, x6``,

    u1 = r11 v,   u2 = (r32 wy + r33 wz)/r11^2,   u3 = -(r22 wy + r23 wz)/r11^2,
    u4 = ((1 + r11) wx + r12 wy + r13 wz)/(1 + trace R),

and ``v = beta(q)^{-1} u``:

    v = u1/r11,  wy = -r11 (r23 u2 + r33 u3),  wz = r11 (r22 u2 + r32 u3),
    wx = ((1 + trace R) u4 - r12 wy - r13 wz)/(1 + r11),

with ``det beta = (1 + r11)/((1 + trace R) r11^2)``.  Both are derived symbolically from the
model in :class:`AUVChainedTransform` and checked against these compact forms.  The seed's
printed u3 and u4 (one coefficient each) and its wx (denominator and one coefficient) differ
from these; see :mod:`nonholonomic.book.errata.chapter3_forms`.
"""

from __future__ import annotations

from functools import cache, cached_property

import numpy as np
import sympy as sp

from ..core.lie import lie_derivative
from ..core.numeric import compile_matrix
from ..core.symbolic import is_zero, trig_reduce
from ..core.system import DEFAULT_SINGULAR_TOLERANCE, DriftlessSystem
from ..core.validation import check_bool, check_finite_result, check_tolerance
from ..models import auv, rotation_matrix
from .chained import ChainedSystem, as_rows, chained_form, finish, pair_rows, refuse

__all__ = ["AUVChainedTransform", "auv_chained"]

_CONDITIONS = (
    ("cos(psi) > 0", ("psi",)),
    ("cos(theta) > 0", ("theta",)),
    ("1 + trace(R) > 0", ("phi", "theta", "psi")),
)
_DOMAIN = (
    "the chained coordinates of seed eq. (3.23) cover cos(psi) > 0, cos(theta) > 0 and "
    "1 + trace(R) > 0 (roll phi != alpha(theta, psi) + pi)"
)


class AUVChainedTransform:
    """The AUV's transformation to the chained form (2, 2, 1) and back (seed eq. (3.21)-(3.25)).

    Build it with :func:`auv_chained` (cached).  Numeric maps accept one state ``(6,)`` or a batch
    ``(N, 6)``; inputs ``(4,)`` or ``(N, 4)``.

    Attributes
    ----------
    system : DriftlessSystem
        The AUV model ``nh.models.auv()``: q = (x, y, z, phi, theta, psi), v = (v, wx, wy, wz).
    chained : ChainedSystem
        The chained form (3.24), ``chained_form((2, 2, 1))``: states x1..x6, inputs u1..u4.
    f1 : sympy.Matrix
        ``g1 / (cos psi cos theta)`` (seed eq. (3.21)).
    h : tuple of sympy.Expr
        ``(h1, h2, h3, h4) = (x, y, z, (r32 - r23)/(1 + trace R))``.
    map : sympy.Matrix
        x(q), a (6, 1) column (seed eq. (3.23)).
    jacobian : sympy.Matrix
        ``d x / d q`` (6 x 6).
    jacobian_determinant : sympy.Expr
        ``-(1 + r11) / ((1 + trace R) r11^2 cos psi)`` (closed form; the tests prove it).
    alpha : sympy.Expr
        ``2 atan(tan(theta/2) tan(psi/2))``: ``x6 = tan((phi - alpha)/2)``.
    inverse_map : sympy.Matrix
        q(x) on the chained symbols (phi unwrapped, in ``(alpha - pi, alpha + pi)``).
    beta, beta_inverse : sympy.Matrix
        ``u = beta(q) v`` and ``v = beta(q)^{-1} u`` (4 x 4, in the AUV states).
    beta_derived : sympy.Matrix
        The rows (x1, x2, x4, x6) of ``(d x/d q) G(q)`` as computed, before simplification.
    tolerance : float
        Distance to the domain boundary below which the maps refuse a state.

    Examples
    --------
    >>> import numpy as np
    >>> T = auv_chained()
    >>> q = np.array([1.0, 2.0, 3.0, 0.3, -0.2, 0.4])
    >>> x = T.to_chained(q)
    >>> np.allclose(T.from_chained(x), q, rtol=0, atol=1e-12)
    True
    >>> v = np.array([1.0, 0.1, -0.2, 0.3])
    >>> np.allclose(T.inputs_from_chained(q, T.inputs_to_chained(q, v)), v, atol=1e-12)
    True
    >>> T.to_chained([[0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 2.0]])
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.SingularConfigurationError: auv_chained.to_chained: outside the domain: ... ...
    """

    def __init__(self, tolerance: float = DEFAULT_SINGULAR_TOLERANCE) -> None:
        self.tolerance = check_tolerance(tolerance, "tolerance", where="AUVChainedTransform")
        self.system: DriftlessSystem = auv()
        self.chained: ChainedSystem = chained_form((2, 2, 1), name="auv chained form")
        self.states = self.system.states
        self.chained_states = self.chained.states
        _, _, _, phi, theta, psi = self.states
        self.rotation = rotation_matrix(phi, theta, psi)
        self._coordinates()
        self._inputs()
        self._derive_inverse()
        self._guards = compile_matrix(
            sp.Matrix([sp.cos(psi), sp.cos(theta), 1 + self.rotation.trace()]), self.states
        )
        self._map = compile_matrix(self.map, self.states)
        self._jacobian = compile_matrix(self.jacobian, self.states)
        self._beta = compile_matrix(self.beta, self.states)
        self._beta_inverse = compile_matrix(self.beta_inverse, self.states)

    def _r(self, i: int, j: int) -> sp.Expr:
        """The seed's 1-based entry r_ij of the rotation matrix."""
        return self.rotation[i - 1, j - 1]

    def _coordinates(self) -> None:
        """f1, h and the chained coordinates (seed eq. (3.21)-(3.23)), derived and checked (readable form)."""
        q = self.states
        x, y, z, phi, theta, psi = q
        r, trace1 = self._r, 1 + self.rotation.trace()
        # seed eq. (3.21): normalise g1 so that L_f1 h1 = 1
        self.f1 = (self.system.fields[0] / (sp.cos(psi) * sp.cos(theta))).applyfunc(trig_reduce)
        self.h = (x, y, z, (r(3, 2) - r(2, 3)) / trace1)
        h1, h2, h3, h4 = self.h
        derived = sp.Matrix([h1, lie_derivative(h2, self.f1, q), h2, lie_derivative(h3, self.f1, q), h3, h4])
        readable = sp.Matrix([x, sp.tan(psi), y, -sp.tan(theta) * sp.sec(psi), z, h4])
        for a, b in zip(derived, readable):
            if not is_zero(a - b):  # pragma: no cover - a derivation error would land here
                raise AssertionError(f"chained coordinate {a} != {b}")
        self.map = readable
        self.jacobian = self.map.jacobian(q)
        self.jacobian_determinant = -(1 + r(1, 1)) / (trace1 * r(1, 1) ** 2 * sp.cos(psi))

    def _inputs(self) -> None:
        """beta (seed eq. (3.25), corrected), derived as rows of (dx/dq) G and checked; its inverse."""
        r, trace1 = self._r, 1 + self.rotation.trace()
        # inputs: u = (x1', x2', x4', x6') = rows of (dx/dq) G(q) v
        JG = self.jacobian * self.system.G
        self.beta_derived = JG.extract([0, 1, 3, 5], list(range(4)))
        self.beta = sp.Matrix(
            [
                [r(1, 1), 0, 0, 0],
                [0, 0, r(3, 2) / r(1, 1) ** 2, r(3, 3) / r(1, 1) ** 2],
                [0, 0, -r(2, 2) / r(1, 1) ** 2, -r(2, 3) / r(1, 1) ** 2],
                [0, (1 + r(1, 1)) / trace1, r(1, 2) / trace1, r(1, 3) / trace1],
            ]
        )
        for a, b in zip(self.beta_derived, self.beta):
            if not is_zero(a - b):  # pragma: no cover
                raise AssertionError(f"input map entry {a} != {b}")
        self.beta_inverse = self._invert_beta()

    def _derive_inverse(self) -> None:
        """The closed-form inverse of the coordinate map: psi, theta, then phi = alpha + 2 atan(x6)."""
        _, _, _, _, theta, psi = self.states
        X = self.chained_states
        self.alpha = 2 * sp.atan(sp.tan(theta / 2) * sp.tan(psi / 2))
        psi_x = sp.atan(X[1])
        theta_x = -sp.atan(X[3] * sp.cos(psi_x))
        phi_x = 2 * sp.atan(X[5]) + self.alpha.xreplace({theta: theta_x, psi: psi_x})
        self.inverse_map = sp.Matrix([X[0], X[2], X[4], phi_x, theta_x, psi_x])

    def _invert_beta(self) -> sp.Matrix:
        """Solve ``u = beta v`` for v by its block structure (u1 | u2, u3 | u4)."""
        b = self.beta
        M = b.extract([1, 2], [2, 3])  # (u2, u3) = M (wy, wz)
        det = trig_reduce(M.det())
        Minv = (M.adjugate() / det).applyfunc(trig_reduce)
        u = sp.symbols("_u1:5")
        wy, wz = Minv * sp.Matrix([u[1], u[2]])
        v = u[0] / b[0, 0]
        wx = (u[3] - b[3, 2] * wy - b[3, 3] * wz) / b[3, 1]
        solution = sp.Matrix([v, wx, wy, wz])
        return solution.jacobian(u).applyfunc(trig_reduce)

    # ------------------------------------------------------------------ domain
    def domain_margins(self, q) -> np.ndarray:
        """``(cos psi, cos theta, 1 + trace R)`` at q: all three must exceed the tolerance.

        Shape (3,) for one state, (N, 3) for a batch; no check is made (for plots of the domain).

        Parameters
        ----------
        q : array_like, shape (6,) or (N, 6)
            As for :meth:`to_chained`.

        Examples
        --------
        >>> import numpy as np
        >>> T = auv_chained()
        >>> T.domain_margins(np.zeros(6))
        array([1., 1., 4.])
        >>> T.domain_margins([0, 0, 0, 0, 0, np.pi / 2]).round(12)  # heading along y: cos(psi) = 0
        array([0., 1., 2.])
        """
        rows, single = as_rows(q, 6, name="auv_chained.domain_margins", what="q")
        return finish(self._guards(rows)[..., 0], single)

    def _checked(self, q, name: str, what: str = "q") -> tuple[np.ndarray, bool]:
        """q as rows, refused outside the domain."""
        rows, single = as_rows(q, 6, name=name, what=what)
        self._refuse_outside(rows, single, name, _DOMAIN)
        return rows, single

    def _refuse_outside(self, rows: np.ndarray, single: bool, name: str, domain: str) -> None:
        """Raise SingularConfigurationError for the first row within the tolerance of the boundary."""
        refuse(name, self._guards(rows)[..., 0], _CONDITIONS, single, domain=domain, tolerance=self.tolerance)

    def check_domain(self, q) -> np.ndarray:
        """Return q as an array, or raise :class:`~nonholonomic.SingularConfigurationError` outside D.

        For a batch the error names the first offending row (attribute ``row`` and the message).

        Parameters
        ----------
        q : array_like, shape (6,) or (N, 6)
            As for :meth:`to_chained`.

        Examples
        --------
        >>> T = auv_chained()
        >>> T.check_domain([0.0, 0.0, 0.0, 0.1, 0.2, 0.3])
        array([0. , 0. , 0. , 0.1, 0.2, 0.3])
        >>> T.check_domain([[0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 2.0]])
        Traceback (most recent call last):
        ...
        nonholonomic.core.errors.SingularConfigurationError: auv_chained.check_domain: ... in row 1, ...
        """
        rows, single = self._checked(q, "auv_chained.check_domain")
        return finish(rows, single)

    def in_domain(self, q) -> np.ndarray | bool:
        """Boolean mask (or bool) of the states inside D (at more than the tolerance from its boundary).

        Parameters
        ----------
        q : array_like, shape (6,) or (N, 6)
            As for :meth:`to_chained`.

        Examples
        --------
        >>> T = auv_chained()
        >>> T.in_domain([0, 0, 0, 0, 0, 0]), T.in_domain([[0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 2.0]]).tolist()
        (True, [True, False])
        """
        margins = np.asarray(self.domain_margins(q))
        inside = np.all(margins > self.tolerance, axis=-1)
        return bool(inside) if inside.ndim == 0 else inside

    # ------------------------------------------------------------------ maps
    def to_chained(self, q) -> np.ndarray:
        """Chained coordinates x = Phi(q) (seed eq. (3.23)) of one state (6,) or a batch (N, 6).

        Parameters
        ----------
        q : array_like, shape (6,) or (N, 6)
            AUV state(s) ``(x, y, z, phi, theta, psi)``.
            Each must lie in the domain D (see :meth:`check_domain`).

        Examples
        --------
        >>> import numpy as np
        >>> T = auv_chained()
        >>> x = T.to_chained([1.0, 2.0, 3.0, 0.0, 0.0, np.pi / 4])  # yawed by 45 degrees: x2 = tan(psi) = 1
        >>> x.round(12) + 0.0
        array([1., 1., 2., 0., 3., 0.])
        """
        rows, single = self._checked(q, "auv_chained.to_chained")
        out = check_finite_result(self._map(rows)[..., 0], where="auv_chained.to_chained", arguments="q")
        return finish(out, single)

    def from_chained(self, x, *, wrap: bool = True) -> np.ndarray:
        """The AUV state q = Phi^{-1}(x) (closed form; see the module docstring).

        Every finite x has a preimage in D.  ``phi`` is returned in (-pi, pi] (``wrap=True``) or
        on the branch ``(alpha - pi, alpha + pi)`` (``wrap=False``); theta and psi lie in
        (-pi/2, pi/2).  Raises :class:`~nonholonomic.SingularConfigurationError` when x is so
        large that its preimage is within the tolerance of the boundary of D.

        Parameters
        ----------
        x : array_like, shape (6,) or (N, 6)
            Chained coordinates (any finite values).
        wrap : bool, default True
            Return phi wrapped to (-pi, pi] instead of on the branch around alpha.

        Examples
        --------
        >>> T = auv_chained()
        >>> x = [0.0, 1.5, 0.0, -1.5, 0.0, 20.0]
        >>> T.from_chained(x).round(4)
        array([ 0.    ,  0.    ,  0.    , -2.8592,  0.694 ,  0.9828])
        >>> float(T.from_chained(x, wrap=False)[3].round(4))  # the same roll, branch (alpha - pi, alpha + pi)
        3.424
        >>> T.to_chained(T.from_chained(x)).round(9) + 0.0
        array([ 0. ,  1.5,  0. , -1.5,  0. , 20. ])
        """
        name = "auv_chained.from_chained"
        wrap = check_bool(wrap, "wrap", where=name)
        rows, single = as_rows(x, 6, name=name, what="x")
        psi = np.arctan(rows[:, 1])
        theta = -np.arctan(rows[:, 3] * np.cos(psi))
        alpha = 2.0 * np.arctan(np.tan(theta / 2.0) * np.tan(psi / 2.0))
        phi = alpha + 2.0 * np.arctan(rows[:, 5])
        if wrap:
            phi = np.where(phi > np.pi, phi - 2 * np.pi, phi)
            phi = np.where(phi <= -np.pi, phi + 2 * np.pi, phi)
        q = np.column_stack([rows[:, 0], rows[:, 2], rows[:, 4], phi, theta, psi])
        self._refuse_outside(q, single, name, "x is too large: its preimage is at the boundary of the domain")
        return finish(q, single)

    def jacobian_at(self, q) -> np.ndarray:
        """``d x/d q`` at one state (6, 6) or a batch (N, 6, 6).

        Parameters
        ----------
        q : array_like, shape (6,) or (N, 6)
            As for :meth:`to_chained`.

        Examples
        --------
        >>> import numpy as np
        >>> T = auv_chained()
        >>> q = [0.0, 0.0, 0.0, 0.3, -0.2, 0.4]
        >>> J = T.jacobian_at(q)
        >>> det = float(T.jacobian_determinant.subs(dict(zip(T.states, q))))
        >>> J.shape, bool(np.isclose(np.linalg.det(J), det))
        ((6, 6), True)
        """
        rows, single = self._checked(q, "auv_chained.jacobian_at")
        out = check_finite_result(self._jacobian(rows), where="auv_chained.jacobian_at", arguments="q")
        return out[0] if single else out

    def inputs_to_chained(self, q, v) -> np.ndarray:
        """Chained inputs ``u = beta(q) v`` (seed eq. (3.25), corrected); v = (v, wx, wy, wz).

        Parameters
        ----------
        q : array_like, shape (6,) or (N, 6)
            As for :meth:`to_chained`.
        v : array_like, shape (4,) or (N, 4)
            AUV inputs ``(v, wx, wy, wz)``; a single state or input is paired with every row of
            the other argument's batch.

        Examples
        --------
        At the origin ``R = I``: ``u = (v, wz, -wy, wx / 2)``.

        >>> import numpy as np
        >>> auv_chained().inputs_to_chained(np.zeros(6), [1.0, 0.1, -0.2, 0.3])
        array([1.  , 0.3 , 0.2 , 0.05])
        """
        return self._apply(self._beta, q, v, "auv_chained.inputs_to_chained", "v")

    def inputs_from_chained(self, q, u) -> np.ndarray:
        """AUV inputs ``v = beta(q)^{-1} u`` (the inverse printed after seed eq. (3.25), corrected).

        Parameters
        ----------
        q : array_like, shape (6,) or (N, 6)
            As for :meth:`to_chained`.
        u : array_like, shape (4,) or (N, 4)
            Chained inputs ``(u1, u2, u3, u4)``.

        Examples
        --------
        >>> import numpy as np
        >>> T = auv_chained()
        >>> T.inputs_from_chained(np.zeros(6), [1.0, 0.3, 0.2, 0.05])
        array([ 1. ,  0.1, -0.2,  0.3])
        """
        return self._apply(self._beta_inverse, q, u, "auv_chained.inputs_from_chained", "u")

    def _apply(self, matrix, q, w, name: str, what: str) -> np.ndarray:
        """``matrix(q) w`` row by row, q checked against the domain, the result finite."""
        rows, single_q = self._checked(q, name)
        inputs, single_w = as_rows(w, 4, name=name, what=what)
        rows, inputs = pair_rows(rows, inputs, name=name, what=what)
        with np.errstate(over="ignore", invalid="ignore"):
            out = np.einsum("nij,nj->ni", matrix(rows), inputs)
        return finish(check_finite_result(out, where=name, arguments=f"q, {what}"), single_q and single_w)

    @cached_property
    def singular_conditions(self) -> tuple[str, ...]:
        """The boundary of the domain, as sentences."""
        return (
            "cos(psi) = 0: x2 = tan(psi) is infinite (heading perpendicular to the x axis)",
            "cos(theta) = 0: x4 = -tan(theta) sec(psi) is infinite (gimbal lock of the model)",
            "1 + trace(R) = 0: x6 is infinite (R is a rotation by pi; phi = alpha(theta, psi) + pi)",
        )

    def __repr__(self) -> str:
        return "AUVChainedTransform(auv -> chained(2,2,1), seed eq. (3.23)-(3.25))"


def auv_chained(tolerance: float = DEFAULT_SINGULAR_TOLERANCE) -> AUVChainedTransform:
    """The AUV's chained-form transformation (seed eq. (3.23)-(3.25)), built once and cached.

    Parameters
    ----------
    tolerance : float, optional
        Distance to the domain boundary below which the maps refuse a state (positive); one transformation
        is cached per tolerance.

    Examples
    --------
    >>> T = auv_chained()
    >>> T.map[:5, 0].T
    Matrix([[x, tan(psi), y, -tan(theta)*sec(psi), z]])
    >>> T.h[3] == (T.rotation[2, 1] - T.rotation[1, 2]) / (1 + T.rotation.trace())
    True
    >>> T.to_chained([0.0, 0.0, 0.0, 0.5, 0.0, 0.0]).round(6) + 0.0  # pure roll: x6 = tan(phi/2)
    array([0.      , 0.      , 0.      , 0.      , 0.      , 0.255342])
    """
    return _auv_chained(check_tolerance(tolerance, "tolerance", where="auv_chained"))


@cache
def _auv_chained(tolerance: float) -> AUVChainedTransform:
    return AUVChainedTransform(tolerance)
