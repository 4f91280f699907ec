"""Errata of the seed's chained and power forms: eq. (3.19)-(3.25) and (4.34)-(4.38).

Each entry's ``check`` evaluates the seed's printed formula live next to the library's and
reports whether the seed's fails where the library's holds.  The truth the input maps are
measured against is independent of the library's symbolic Jacobian: the rates of the chained
coordinates along the AUV's flow, by central differences of ``to_chained(q +- h G(q) v)``.

Confirmed correct (no entry): (3.21) ``f1``; (3.23) all six coordinates; (3.24); in (3.25)
``u1``, ``u2`` and the inverse formulas for ``v1 = v``, ``v3 = wy`` and ``v4 = wz``; the signs and
factorials of (4.35).

Examples
--------
>>> from nonholonomic.book.errata import chapter3_forms
>>> [e.key for e in chapter3_forms.ENTRIES][:3]
['3.19-levels', '3.19-gamma', '3.22-alpha0']
>>> all(e.check().passed for e in chapter3_forms.ENTRIES)
True
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp

from . import CheckResult, Erratum
from .checks import DIFFERENCED, EXACT, formula, verdict
from .checks import residual as _residual
from .checks import trig as _trig

__all__ = ["ENTRIES", "KEYS"]

_SAMPLES = 24
_REGULAR = 1e-3  # a determinant above this is regular at every random state (not round-off)


def _verdict(seed_residual: float, library_residual: float, what: str) -> CheckResult:
    return verdict(seed_residual, library_residual, what, count=_SAMPLES, tolerance=DIFFERENCED)


# ---------------------------------------------------------------------- shared machinery
@cache
def _transform():
    from ...forms import auv_chained

    return auv_chained()


@cache
def _states() -> np.ndarray:
    """Random AUV states well inside the domain of the chained coordinates."""
    T = _transform()
    rng = np.random.default_rng(31925)
    q = np.column_stack([rng.uniform(-3, 3, (4 * _SAMPLES, 3)), rng.uniform(-1.3, 1.3, (4 * _SAMPLES, 3))])
    q[:, 3] = rng.uniform(-np.pi, np.pi, 4 * _SAMPLES)
    keep = np.all(T.domain_margins(q) > 0.1, axis=1)
    return q[keep][:_SAMPLES]


@cache
def _inputs() -> np.ndarray:
    return np.random.default_rng(3250).uniform(-2, 2, (_SAMPLES, 4))


def _chained_rates(q: np.ndarray, v: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """d/dt of the chained coordinates along q' = G(q) v, by central differences."""
    T = _transform()
    qdot = T.system.rhs(q, v)
    return (T.to_chained(q + h * qdot) - T.to_chained(q - h * qdot)) / (2 * h)


def _true_u(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """u = (x1', x2', x4', x6') along the AUV (the definition of the chained inputs)."""
    return _chained_rates(q, v)[:, [0, 1, 3, 5]]


def _seed_denominator(q):
    """The seed's denominator of u4 (``1 + cos psi cos theta + ...``): it is 1 + trace R."""
    sf, cf, st, ct, sp_, cp = _trig(q)
    return 1 + cp * ct + sp_ * st * sf + cp * cf + ct * cf


def _seed_v3_v4(q, u):
    """The seed's inverse for wy = v3 and wz = v4 (correct as printed)."""
    sf, cf, st, ct, sp_, cp = _trig(q)
    v3 = cp * ct * ((cp * sf - sp_ * st * cf) * u[:, 1] - (cf * ct) * u[:, 2])
    v4 = cp * ct * ((sp_ * st * sf + cp * cf) * u[:, 1] + (sf * ct) * u[:, 2])
    return v3, v4


# ---------------------------------------------------------------------- (3.19)
def _check_319_levels() -> CheckResult:
    T = _transform()
    u = sp.symbols("u1:5")
    xdot = T.chained.G * sp.Matrix(u)
    alpha1 = 2  # x3 = alpha_1 in (3.23)
    rate_depends_on_u1 = sp.diff(xdot[alpha1], u[0])
    # a level-0 state x_j^0 has x' = u_j, independent of the generator's input u1
    seed_holds = rate_depends_on_u1 == 0
    correct_holds = (
        T.chained.structure.position(alpha1) == (0, 1) and rate_depends_on_u1 == T.chained.states[1]
    )
    return CheckResult(
        bool(seed_holds),
        bool(correct_holds),
        f"alpha_1' = {xdot[alpha1]}: d/du1 = {rate_depends_on_u1}, so alpha_1 is level 1 of chain 2, "
        "not level 0",
    )


def _check_319_gamma() -> CheckResult:
    from ...analysis.controllability import accessibility
    from ...core.system import DriftlessSystem

    T = _transform()
    chained = T.chained
    # the seed's five equations: no field moves gamma_0 = x6 (u4 never appears)
    printed = DriftlessSystem(
        chained.states, chained.fields[:3], inputs=("u1", "u2", "u3"), name="seed (3.19)"
    )
    seed_rank = accessibility(printed).rank
    library_rank = accessibility(chained).rank
    return CheckResult(
        seed_rank == 6,
        library_rank == 6,
        f"accessibility rank: seed's five equations {seed_rank}, chained form (2,2,1) {library_rank} (n = 6)",
    )


# ---------------------------------------------------------------------- (3.22)
def _lie(h, k: int = 1):
    from ...core.lie import lie_derivative

    T = _transform()
    return lie_derivative(h, T.f1, T.states, k)


def _check_322_alpha0() -> CheckResult:
    from ...core.symbolic import is_zero

    T = _transform()
    x2 = T.map[1]  # tan(psi), seed eq. (3.23)
    h1, h2 = T.h[0], T.h[1]
    seed = _lie(h1)
    return CheckResult(
        is_zero(seed - x2),
        is_zero(_lie(h2) - x2),
        f"L_f1 h1 = {seed} (a constant), L_f1 h2 = {sp.simplify(_lie(h2))}; (3.23) has x2 = tan(psi)",
    )


def _check_322_eta0() -> CheckResult:
    from ...core.symbolic import is_zero

    T = _transform()
    x4 = T.map[3]  # -tan(theta) sec(psi), seed eq. (3.23)
    h3 = T.h[2]
    seed = _lie(h3, 0)
    return CheckResult(
        is_zero(seed - x4),
        is_zero(_lie(h3, 1) - x4),
        f"L_f1^0 h3 = {seed} (= eta_1 again), L_f1^1 h3 = {sp.simplify(_lie(h3, 1))}",
    )


@cache
def _annihilation_values():
    from ...core.numeric import compile_matrix

    T = _transform()
    h1, h2, h3, h4 = T.h
    G0 = T.system.G[:, 1:]  # f2, f3, f4 = g2, g3, g4
    seed_list = sp.Matrix([h1, h2, h2, _lie(h2), h3, h3, _lie(h3), h4])
    lower = sp.Matrix([h1, h2, h3])
    tops = sp.Matrix([_lie(h2), _lie(h3), h4])
    seed = compile_matrix(seed_list.jacobian(T.states) * G0, T.states)(_states())
    low = compile_matrix(lower.jacobian(T.states) * G0, T.states)(_states())
    decoupling = compile_matrix(tops.jacobian(T.states) * G0, T.states)(_states())
    return seed, low, decoupling


def _check_322_annihilators() -> CheckResult:
    seed, low, decoupling = _annihilation_values()
    worst_seed = float(np.max(np.abs(seed)))
    worst_low = float(np.max(np.abs(low)))
    smallest_det = float(np.min(np.abs(np.linalg.det(decoupling))))
    return CheckResult(
        worst_seed < DIFFERENCED,
        worst_low < DIFFERENCED and smallest_det > _REGULAR,
        f"max |dlambda . f_i| over the seed's list {worst_seed:.3g}; over dh1, dh2, dh3 {worst_low:.3g}; "
        f"min |det [dL h2; dL h3; dh4] [f2 f3 f4]| = {smallest_det:.3g}",
    )


# ---------------------------------------------------------------------- (3.25)
# The seed's formulas as sympy expressions of the AUV state and inputs: each is written once, compiled by
# the generic checker, and compared with the chained inputs' definition u = (x1', x2', x4', x6').
_Q = sp.symbols("x y z phi theta psi", real=True)
_V = sp.symbols("v1:5", real=True)


def _points() -> np.ndarray:
    return np.hstack([_states(), _inputs()])


def _library_u(k: int):
    return lambda p: _transform().inputs_to_chained(p[:, :6], p[:, 6:])[:, k]


def _defined_u(k: int):
    return lambda p: _true_u(p[:, :6], p[:, 6:])[:, k]


def _seed_u3() -> sp.Expr:
    """u3 as printed in (3.25): the wrong denominator cos^2(psi) cos^2(theta)."""
    phi, theta, psi = _Q[3:]
    sf, cf, st, ct, sp_, cp = sp.sin(phi), sp.cos(phi), sp.sin(theta), sp.cos(theta), sp.sin(psi), sp.cos(psi)
    denominator = cp**2 * ct**2
    return (-sp_ * sf * st - cp * cf) / denominator * _V[2] + (-sp_ * cf * st - cp * sf) / denominator * _V[3]


def _seed_u4() -> sp.Expr:
    """u4 as printed in (3.25): the numerator over the seed's denominator (1 + trace R)."""
    phi, theta, psi = _Q[3:]
    sf, cf, st, ct, sp_, cp = sp.sin(phi), sp.cos(phi), sp.sin(theta), sp.cos(theta), sp.sin(psi), sp.cos(psi)
    numerator = (1 + cp * ct) * _V[1] + (cp * st * sf - sp_ * cf) * _V[2] + (sp_ * st * cf + sp_ * sf) * _V[3]
    return numerator / (1 + cp * ct + sp_ * st * sf + cp * cf + ct * cf)


_check_325_u3 = formula(
    (*_Q, *_V), _seed_u3(), _library_u(2), _defined_u(2), _points, "u3 - x4'", tolerance=DIFFERENCED
)
_check_325_u4 = formula(
    (*_Q, *_V), _seed_u4(), _library_u(3), _defined_u(3), _points, "u4 - x6'", tolerance=DIFFERENCED
)


def _seed_v2(q, u, *, denominator: str, r13: str):
    sf, cf, st, ct, sp_, cp = _trig(q)
    v3, v4 = _seed_v3_v4(q, u)
    r13_term = (sp_ * st * cf + sp_ * sf) if r13 == "seed" else (cp * st * cf + sp_ * sf)
    bracket = _seed_denominator(q) * u[:, 3] - (cp * st * sf - sp_ * cf) * v3 - r13_term * v4
    scale = cp * ct if denominator == "seed" else 1 + cp * ct
    return np.column_stack([u[:, 0] / (cp * ct), bracket / scale, v3, v4])


def _check_v2(denominator: str, r13: str) -> CheckResult:
    """Apply the seed's inverse (one discrepancy at a time) and measure u again along the flow."""
    T = _transform()
    q, u = _states(), _inputs()
    seed_v = _seed_v2(q, u, denominator=denominator, r13=r13)
    library_v = T.inputs_from_chained(q, u)
    return _verdict(_residual(_true_u(q, seed_v), u), _residual(_true_u(q, library_v), u), "u(v(u)) - u")


def _check_325_v2_denominator() -> CheckResult:
    return _check_v2(denominator="seed", r13="correct")


def _check_325_v2_r13() -> CheckResult:
    return _check_v2(denominator="correct", r13="seed")


def _check_325_domain() -> CheckResult:
    from ...core.errors import SingularConfigurationError
    from ...core.numeric import compile_matrix

    T = _transform()
    raw = compile_matrix(T.map, T.states)
    q = np.array([0.4, -0.2, 0.1, 0.3, 0.2, 0.1])
    twin = q + np.array([0, 0, 0, np.pi, np.pi - 2 * q[4], np.pi])  # (phi + pi, pi - theta, psi + pi)
    theta, psi = 0.5, 0.6
    alpha = 2 * np.arctan(np.tan(theta / 2) * np.tan(psi / 2))
    rotation_by_pi = np.array([0, 0, 0, alpha + np.pi, theta, psi])
    both = np.stack([q, twin, rotation_by_pi])
    seed_condition = bool(np.all(np.abs(np.cos(both[:, 4]) * np.cos(both[:, 5])) > 0.1))
    same_image = np.allclose(raw(q)[:, 0], raw(twin)[:, 0])
    x6_blows_up = abs(raw(rotation_by_pi)[5, 0]) > 1e8 or not np.isfinite(raw(rotation_by_pi)[5, 0])
    seed_holds = seed_condition and not same_image and not x6_blows_up
    states = _states()
    back = T.from_chained(T.to_chained(states))
    round_trip = _residual((back - states + np.pi) % (2 * np.pi) - np.pi, 0.0)
    refused = 0
    for bad in (twin, rotation_by_pi):
        try:
            T.to_chained(bad)
        except SingularConfigurationError:
            refused += 1
    return CheckResult(
        seed_holds,
        round_trip < 1e-12 and refused == 2,
        f"cos psi cos theta != 0 at both twins and at phi = alpha + pi; twins share x: {same_image}; "
        f"x6 infinite at phi = alpha + pi: {x6_blows_up}; library round trip on D {round_trip:.2g}, "
        f"refuses the twin and the rotation by pi: {refused == 2}",
    )


# ---------------------------------------------------------------------- (4.34)-(4.38)
def _check_434() -> CheckResult:
    from ...analysis.controllability import accessibility
    from ...core.system import DriftlessSystem

    T = _transform()
    chained = T.chained
    tops = [sp.Matrix([1 if i == k else 0 for i in range(6)]) for k in (0, 1, 3, 5)]
    printed = DriftlessSystem(chained.states, tops, inputs=chained.inputs, name="seed (4.34)")
    seed_rank, library_rank = accessibility(printed).rank, accessibility(chained).rank
    return CheckResult(
        seed_rank == 6,
        library_rank == 6,
        f"accessibility rank: (4.34) as printed {seed_rank} (x3, x5 never move), (3.24) {library_rank}",
    )


def _check_436() -> CheckResult:
    from ...core.numeric import compile_matrix
    from ...forms import chained_to_power

    P = chained_to_power((3, 2))  # a pattern with levels k = 1 and 2
    rng = np.random.default_rng(436)
    x = rng.uniform(-2, 2, (_SAMPLES, P.structure.n))
    u = rng.uniform(-2, 2, (_SAMPLES, P.structure.m))
    p = P.to_power(x)
    jacobian = compile_matrix(P.jacobian, P.chained.states)(x)
    pdot = np.einsum("nij,nj->ni", jacobian, P.chained.rhs(x, u))
    seed_gap, library_gap = 0.0, 0.0
    for (j, k), index in P.power.z_index.items():
        target = p[:, 0] ** k / np.prod(np.arange(1, k + 1)) * u[:, j + 1]
        seed_gap = max(seed_gap, _residual(p[:, index], target))  # z = y1^k u / k! as printed
        library_gap = max(library_gap, _residual(pdot[:, index], target))  # z' = y1^k u / k!
    return CheckResult(
        seed_gap < DIFFERENCED,
        library_gap < EXACT,
        f"pattern (3, 2): max |z - y1^k u/k!| = {seed_gap:.3g}, max |z' - y1^k u/k!| = {library_gap:.3g}",
    )


def _check_437() -> CheckResult:
    from ...forms import chained_to_power

    P = chained_to_power((2, 2, 1))
    x1, x2, x3, x4, x5, x6 = P.chained.states
    seed = sp.Matrix([x1, x2, x4, x6, -x3 + x1 * x2, -x5 + x1 * x4, x6])  # (4.37): y1..y4, z1, z2, z3
    seed_rank = seed.jacobian(P.chained.states).rank()
    determinant = P.jacobian.det()
    return CheckResult(
        seed_rank == len(seed),
        abs(determinant) == 1,
        f"(4.37): {len(seed)} functions of 6 states, Jacobian rank {seed_rank}, "
        f"z3 - y4 = {seed[6] - seed[3]}; "
        f"library's 6 coordinates: det = {determinant}",
    )


# ---------------------------------------------------------------------- the entries
ENTRIES: tuple[Erratum, ...] = (
    Erratum(
        key="3.19-levels",
        equation="(3.19)",
        seed=r"$\dot\alpha_1 = \dot x^0_{n2} = \alpha_0 u_1,\ \dot\eta_1 = \dot x^0_{n3} = \eta_0 u_1$",
        correct=r"$\alpha_1 = x_2^{1} = x_2^{n_2},\ \eta_1 = x_3^{1} = x_3^{n_3}$: "
        r"$\dot x_j^{k} = x_j^{k-1} u_1$",
        severity="typo",
        explanation="Sub- and superscripts are swapped: alpha_1 and eta_1 are the bottom levels "
        "(k = n_j = 1) of chains 2 and 3, not level 0 (the tops alpha_0, eta_0, whose rates are u2, u3).",
        check=_check_319_levels,
        how_checked="In the chained form (2,2,1), alpha_1 = x3 has rate x2 u1, which depends on u1: it "
        "is level 1 of chain 2, not a level-0 state.",
    ),
    Erratum(
        key="3.19-gamma",
        equation="(3.19)",
        seed=r"five equations for $\xi_0, \alpha_0, \alpha_1, \eta_0, \eta_1$",
        correct=r"add the fourth chain $\dot\gamma_0 = \dot x_4^0 = u_4$ ($n_4 = 0$): "
        "six states, four inputs",
        severity="incomplete",
        explanation="The display omits the one-state chain gamma_0 = x6 (x6' = u4 in (3.24)); without it "
        "the form has five states and three inputs for a six-state, four-input vehicle.",
        check=_check_319_gamma,
        how_checked="Accessibility rank of the printed equations (on the six chained coordinates) versus "
        "the chained form (2,2,1).",
    ),
    Erratum(
        key="3.22-alpha0",
        equation="(3.22)",
        seed=r"$\alpha_0 = L^1_{f_1} h_1$",
        correct=r"$\alpha_0 = L^1_{f_1} h_2 = \tan\psi$",
        severity="typo",
        explanation="L_f1 h1 = L_f1 x = 1 is constant (f1 is normalised so), so it cannot be a coordinate; "
        "(3.23) uses the intended L_f1 h2 = tan(psi).",
        check=_check_322_alpha0,
        how_checked="Lie derivatives computed with nh.lie.lie_derivative and compared with x2 of (3.23).",
    ),
    Erratum(
        key="3.22-eta0",
        equation="(3.22)",
        seed=r"$\eta_0 = L^0_{f_1} h_3$",
        correct=r"$\eta_0 = L^1_{f_1} h_3 = -\tan\theta\sec\psi$",
        severity="typo",
        explanation="L^0 h3 = h3 = z is eta_1 again; the top of chain 3 is the first Lie derivative, as "
        "(3.23) has it.",
        check=_check_322_eta0,
        how_checked="Lie derivatives computed with nh.lie.lie_derivative and compared with x4 of (3.23).",
    ),
    Erratum(
        key="3.22-annihilators",
        equation="(3.22)",
        seed=r"$G_0$ is annihilated by $dh_1, dh_2, dL^0_{f_1}h_2, dL^1_{f_1}h_2, dh_3, dL^0_{f_1}h_3, "
        r"dL^1_{f_1}h_3, dh_4$",
        correct=r"$G_0$ is annihilated by $dh_1, dh_2, dh_3$ (the levels below the tops); the tops "
        r"$dL_{f_1}h_2, dL_{f_1}h_3, dh_4$ must not annihilate it: "
        r"$[dL_{f_1}h_2; dL_{f_1}h_3; dh_4]\,[f_2\ f_3\ f_4]$ is nonsingular",
        severity="wrong maths",
        explanation="If the tops annihilated G0 = span{f2, f3, f4}, the inputs u2, u3, u4 would not depend "
        "on wx, wy, wz and the input map beta(q) would be singular. The condition is that "
        "dL^k h_j annihilates G0 for k < n_j only; d tan(psi) . f3 = sin(phi) sec^2(psi) sec(theta) != 0.",
        check=_check_322_annihilators,
        how_checked="Gradients of the listed functions applied to f2, f3, f4 at random states, and the "
        "determinant of the tops' decoupling matrix.",
    ),
    Erratum(
        key="3.25-u3",
        equation="(3.25)",
        seed=r"$u_3 = \dots + \frac{-\sin\psi\cos\phi\sin\theta - \cos\psi\sin\phi}"
        r"{\cos^2\psi\cos^2\theta}\,\nu_4$",
        correct=r"$u_3 = \dots + \frac{\cos\psi\sin\phi - \sin\psi\sin\theta\cos\phi}"
        r"{\cos^2\psi\cos^2\theta}\,\nu_4"
        r" = -\frac{r_{22}\,\omega_y + r_{23}\,\omega_z}{r_{11}^2}$",
        severity="wrong maths",
        explanation="Sign of the cos(psi) sin(phi) term in the omega_z coefficient of u3 = x4'. The seed's "
        "inverse formulas for omega_y, omega_z are those of the correct u3.",
        check=_check_325_u3,
        how_checked="u3 compared with x4' measured by central differences along the AUV's flow.",
    ),
    Erratum(
        key="3.25-u4",
        equation="(3.25)",
        seed=r"$u_4 = [\dots + (\sin\psi\sin\theta\cos\phi + \sin\psi\sin\phi)\,\nu_4]/(1 + \mathrm{tr}R)$",
        correct=r"$u_4 = [(1 + r_{11})\,\omega_x + r_{12}\,\omega_y + r_{13}\,\omega_z]/(1 + \mathrm{tr}R)$, "
        r"$r_{13} = \cos\psi\sin\theta\cos\phi + \sin\psi\sin\phi$",
        severity="wrong maths",
        explanation="The omega_z coefficient must be r13 (cos psi in its first term, not sin psi). The "
        "denominator 1 + trace R (not its square, as the quotient rule suggests) is right: the identity "
        "(r32 - r23)^2 + (1 + trace R)^2 = 2 (1 + r11)(1 + trace R) cancels one factor.",
        check=_check_325_u4,
        how_checked="u4 compared with x6' measured by central differences along the AUV's flow.",
    ),
    Erratum(
        key="3.25-v2-denominator",
        equation="(3.25)",
        seed=r"$\omega_x = v_2 = \frac{1}{\cos\psi\cos\theta}\{\dots\}$",
        correct=r"$\omega_x = \frac{(1 + \mathrm{tr}R)\,u_4 - r_{12}\,\omega_y - r_{13}\,\omega_z}"
        r"{1 + \cos\psi\cos\theta}$",
        severity="wrong maths",
        explanation="Solving u4 for omega_x divides by its coefficient (1 + r11)/(1 + trace R), i.e. by "
        "1 + cos psi cos theta, not by cos psi cos theta.",
        check=_check_325_v2_denominator,
        how_checked="The seed's inverse (with only this discrepancy) is fed back through the flow and the "
        "measured chained inputs compared with the u it started from.",
    ),
    Erratum(
        key="3.25-v2-r13",
        equation="(3.25)",
        seed=r"$\omega_x = \dots - (\sin\psi\sin\theta\cos\phi + \sin\psi\sin\phi)\,\nu_4$",
        correct=r"$\omega_x = \dots - (\cos\psi\sin\theta\cos\phi + \sin\psi\sin\phi)\,\nu_4"
        r" = \dots - r_{13}\,\omega_z$",
        severity="wrong maths",
        explanation="The same r13 slip as in u4, carried into the inverse.",
        check=_check_325_v2_r13,
        how_checked="The seed's inverse (with only this discrepancy) is fed back through the flow and the "
        "measured chained inputs compared with the u it started from.",
    ),
    Erratum(
        key="3.25-domain",
        equation="(3.25)",
        seed=r"the inputs can be calculated provided $\cos\psi\cos\theta \neq 0$",
        correct=r"the transformation is a diffeomorphism on "
        r"$\{\cos\psi > 0,\ \cos\theta > 0,\ 1 + \mathrm{tr}R > 0\}$ onto $\mathbb{R}^6$",
        severity="incomplete",
        explanation="x6 is infinite where 1 + trace R = 0 (R is a rotation by pi: "
        "phi = alpha(theta, psi) + pi), and the Euler triples (phi + pi, pi - theta, psi + pi) have "
        "the same R and hence the same chained coordinates: with cos psi cos theta != 0 alone the map "
        "is not invertible.",
        check=_check_325_domain,
        how_checked="Two distinct states with cos psi cos theta != 0 and the same chained coordinates, and "
        "one where x6 is infinite; the library's round trip on its domain and its refusals.",
    ),
    Erratum(
        key="4.34-chains",
        equation="(4.34)",
        seed=r"$\dot x_1 = x_1^0 = u_1,\ \dot x_2 = x_2^0 = u_2,\ \dot x_4 = x_3^0 = u_3,\ "
        r"\dot x_6 = x_4^0 = u_4$",
        correct=r"$x_1 = x_1^0, x_2 = x_2^0, x_4 = x_3^0, x_6 = x_4^0$ with $\dot x = u$, and "
        r"$\dot x_3 = x_2 u_1,\ \dot x_5 = x_4 u_1$ (3.24)",
        severity="incomplete",
        explanation="The display equates states with their rates and drops the two chain equations, which "
        "carry all of the nonholonomy; what is printed is an integrator chain of rank 4.",
        check=_check_434,
        how_checked="Accessibility rank of the printed equations versus the chained form (3.24).",
    ),
    Erratum(
        key="4.36-dot",
        equation="(4.36)",
        seed=r"$z_{j0}^k = \frac{1}{k!}(y_1)^k u_j$",
        correct=r"$\dot z_{j}^k = \frac{1}{k!}(y_1)^k u_j$",
        severity="typo",
        explanation="The time derivative is missing: the power form prescribes the rates of the z's.",
        check=_check_436,
        how_checked="For the pattern (3, 2), z and z' from the chained -> power map compared with "
        "y1^k u_j / k! at random states and inputs.",
    ),
    Erratum(
        key="4.37-z3",
        equation="(4.37)-(4.38)",
        seed=r"$y_4 = x_6$ and $z_3 = z_{40}^0 = x_6$, $\dot z_{40}^0 = u_4$: seven coordinates",
        correct=r"six coordinates $(y_1, y_2, y_3, y_4, z_1, z_2)$; chain 4 has $n_4 = 0$, "
        r"so (4.35) gives it no $z$",
        severity="wrong maths",
        explanation="z3 duplicates y4 (k = 0 is outside 1 <= k <= n_j in (4.35)), so (4.37) is not a "
        "coordinate system and (4.38) repeats y4' = u4. The library uses the six coordinates with chain "
        "lengths (2, 2, 1); rho(z) of (4.39) then reads z1^2 + z2^2 + y4^2.",
        check=_check_437,
        how_checked="Rank of the Jacobian of the seed's seven functions versus the determinant of the "
        "library's six.",
    ),
)

KEYS: tuple[str, ...] = tuple(e.key for e in ENTRIES)

