"""Errata of the seed's chained and power forms: eq. (3.19)-(3.25) and (4.34)-(4.38).

Each entry's ``check`` evaluates the seed's printed formula live next to the corrected one.  The formulas
of (3.25) are sympy expressions of the AUV state and inputs, written once: the generic
:func:`~nonholonomic.book.errata.checks.formula` checker compiles them and the LaTeX the table shows is
generated from them.  The truth they are measured against is independent of the library's symbolic
Jacobian: the rates of the chained coordinates along the AUV's flow, by central differences of
``to_chained(q +- h G(q) v)``.

Confirmed correct (no entry): (3.21) ``f1``; (3.23) all six coordinates; (3.24); in (3.25)
``u1``, ``u2`` and the inverse formulas for ``v1 = v``, ``v3 = wy`` and ``v4 = wz``; the signs and
factorials of (4.35).

Examples
--------
>>> from nonholonomic.book.errata import table
>>> [e.key for e in table("chapter3_forms")][:3]
['3.19-levels', '3.19-gamma', '3.22-alpha0']
"""

from __future__ import annotations

from functools import cache, partial

import numpy as np
import sympy as sp

from . import CheckResult
from .checks import (
    SAMPLES,
    auv_chained,
    deferred,
    euler_trig,
    formula,
    holds,
    identity,
    rank,
    residual,
    tolerance,
    typeset,
    versions,
)

__all__: list[str] = []


# ---------------------------------------------------------------------- shared machinery
@cache
def _states() -> np.ndarray:
    """Random AUV states well inside the domain of the chained coordinates."""
    T = auv_chained()
    rng = np.random.default_rng(31925)
    q = np.column_stack([rng.uniform(-3, 3, (4 * SAMPLES, 3)), rng.uniform(-1.3, 1.3, (4 * SAMPLES, 3))])
    q[:, 3] = rng.uniform(-np.pi, np.pi, 4 * SAMPLES)
    keep = np.all(T.domain_margins(q) > 0.1, axis=1)
    return q[keep][:SAMPLES]


@cache
def _inputs() -> np.ndarray:
    return np.random.default_rng(3250).uniform(-2, 2, (SAMPLES, 4))


def _chained_rates(q: np.ndarray, v: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """d/dt of the chained coordinates along q' = G(q) v, by central differences."""
    T = auv_chained()
    qdot = T.system.rhs(q, v)
    return (T.to_chained(q + h * qdot) - T.to_chained(q - h * qdot)) / (2 * h)


def _true_u(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """u = (x1', x2', x4', x6') along the AUV (the definition of the chained inputs)."""
    return _chained_rates(q, v)[:, [0, 1, 3, 5]]


# ---------------------------------------------------------------------- (3.25) as sympy, written once
#: The AUV's inputs (v, wx, wy, wz) and the chained inputs, as the seed names them.
V = sp.symbols("v omega_x omega_y omega_z", real=True)
U = sp.symbols("u1:5", real=True)


def _u3(printed: bool) -> sp.Expr:
    """u3 of (3.25): ``printed`` with the sign slip in the omega_z coefficient, else corrected."""
    sf, cf, st, ct, sp_, cp = euler_trig()
    omega_z = (-sp_ * cf * st - cp * sf) if printed else (cp * sf - sp_ * st * cf)
    return ((-sp_ * sf * st - cp * cf) * V[2] + omega_z * V[3]) / (cp**2 * ct**2)


def _denominator() -> sp.Expr:
    """The seed's denominator of u4 (``1 + cos psi cos theta + ...``): it is 1 + trace R."""
    sf, cf, st, ct, sp_, cp = euler_trig()
    return 1 + cp * ct + sp_ * st * sf + cp * cf + ct * cf


def _r13(printed: bool) -> sp.Expr:
    """r13 as (3.25) prints it (``sin psi`` for ``cos psi`` in the first term) or corrected."""
    sf, cf, st, _, sp_, cp = euler_trig()
    return (sp_ if printed else cp) * st * cf + sp_ * sf


def _u4(printed: bool) -> sp.Expr:
    """u4 of (3.25): the numerator over 1 + trace R, with the printed or the corrected r13."""
    sf, cf, st, ct, sp_, cp = euler_trig()
    numerator = (1 + cp * ct) * V[1] + (cp * st * sf - sp_ * cf) * V[2] + _r13(printed) * V[3]
    return numerator / _denominator()


def _omega_x(*, denominator: bool, r13: bool) -> sp.Expr:
    """omega_x = v2 of the inverse (3.25) in omega_y, omega_z; each flag keeps one printed slip."""
    sf, cf, st, ct, sp_, cp = euler_trig()
    bracket = _denominator() * U[3] - (cp * st * sf - sp_ * cf) * V[2] - _r13(r13) * V[3]
    return bracket / (cp * ct if denominator else 1 + cp * ct)


def _inverse_wy_wz() -> dict:
    """The seed's inverse for omega_y and omega_z (correct as printed), in u."""
    sf, cf, st, ct, sp_, cp = euler_trig()
    return {
        V[2]: cp * ct * ((cp * sf - sp_ * st * cf) * U[1] - (cf * ct) * U[2]),
        V[3]: cp * ct * ((sp_ * st * sf + cp * cf) * U[1] + (sf * ct) * U[2]),
    }


def _forward_sample(k: int):
    """Points (q, v) and the measured chained input u_k = d/dt x_(k) along the flow."""
    points = np.hstack([_states(), _inputs()])
    return points, _true_u(_states(), _inputs())[:, k]


def _inverse_sample():
    """Points (q, u) with u measured along the flow from random v, and the truth v2 = omega_x."""
    q, v = _states(), _inputs()
    return np.hstack([q, _true_u(q, v)]), v[:, 1]


def _forward(expression_of, k: int):
    return formula(
        (*auv_chained().states, *V),
        expression_of(True),
        expression_of(False),
        lambda: _forward_sample(k),
        f"u{k + 1} - measured rate",
        kind="differenced",
    )


def _input_row(k: int, printed_and_corrected, explanation: str) -> dict:
    """The row of the chained input u_(k+1) of (3.25), both versions checked against a rate along the flow."""
    x = (1, 2, 4, 6)[k]
    return dict(
        key=f"3.25-u{k + 1}",
        equation="(3.25)",
        **versions(f"u_{k + 1}", printed_and_corrected),
        severity="wrong maths",
        explanation=explanation,
        check=deferred(_forward, printed_and_corrected, k),
        how_checked=f"u{k + 1} compared with x{x}' measured by central differences along the AUV's flow.",
    )


_ROW_325_U3 = _input_row(
    2,
    _u3,
    "Sign of the cos(psi) sin(phi) term in the omega_z coefficient of u3 = x4'. The seed's inverse formulas "
    "for omega_y, omega_z are those of the correct u3.",
)
_ROW_325_U4 = _input_row(
    3,
    _u4,
    "The omega_z coefficient must be r13 (cos psi in its first term, not sin psi). The denominator "
    "1 + trace R (not its square, as the quotient rule suggests) is right: the identity "
    "(r32 - r23)^2 + (1 + trace R)^2 = 2 (1 + r11)(1 + trace R) cancels one factor.",
)


def _inverse(**printed):
    seed = _omega_x(**printed).xreplace(_inverse_wy_wz())
    correct = _omega_x(denominator=False, r13=False).xreplace(_inverse_wy_wz())
    return formula(
        (*auv_chained().states, *U), seed, correct, _inverse_sample, "omega_x - v2", kind="differenced"
    )


def _inverse_row(slip: str, explanation: str) -> dict:
    """The row of omega_x = v2 of the inverse (3.25) with one printed ``slip`` ("denominator" or "r13")."""
    printed = {"denominator": slip == "denominator", "r13": slip == "r13"}
    return dict(
        key=f"3.25-v2-{slip}",
        equation="(3.25)",
        seed=typeset(r"\omega_x", partial(_omega_x, **printed)),
        correct=typeset(r"\omega_x", partial(_omega_x, denominator=False, r13=False)),
        severity="wrong maths",
        explanation=explanation,
        check=deferred(partial(_inverse, **printed)),
        how_checked="The seed's omega_x (with only this discrepancy) at the chained inputs measured by "
        "central differences along the flow from random v, compared with the v2 that produced them.",
    )


_ROW_325_V2_DENOMINATOR = _inverse_row(
    "denominator",
    "Solving u4 for omega_x divides by its coefficient (1 + r11)/(1 + trace R), i.e. by 1 + cos psi cos "
    "theta, not by cos psi cos theta.",
)
_ROW_325_V2_R13 = _inverse_row("r13", "The same r13 slip as in u4, carried into the inverse.")


# ---------------------------------------------------------------------- (3.19)
def _rate_in_u1(index: int):
    """d/du1 of the rate of the chained coordinate ``index`` in the form (2,2,1): zero at level 0."""
    chained = auv_chained().chained
    return sp.diff((chained.G * sp.Matrix(U))[index], U[0])


_ROW_319_LEVELS = dict(
    key="3.19-levels",
    equation="(3.19)",
    seed=r"$\dot\alpha_1 = \dot x^0_{n2} = \alpha_0 u_1,\ \dot\eta_1 = \dot x^0_{n3} = \eta_0 u_1$",
    correct=r"$\alpha_1 = x_2^{1} = x_2^{n_2},\ \eta_1 = x_3^{1} = x_3^{n_3}$: "
    r"$\dot x_j^{k} = x_j^{k-1} u_1$",
    severity="typo",
    explanation="Sub- and superscripts are swapped: alpha_1 and eta_1 are the bottom levels "
    "(k = n_j = 1) of chains 2 and 3, not level 0 (the tops alpha_0, eta_0, whose rates are u2, u3).",
    check=identity(
        sp.Integer(0),  # a level-0 state x_j^0 has x' = u_j, independent of the generator's input u1
        lambda: auv_chained().chained.states[1],  # level 1: x_2^1' = x_2^0 u1
        lambda: _rate_in_u1(2),
        "d/du1 of alpha_1' (alpha_1 = x3)",
    ),
    how_checked="In the chained form (2,2,1), alpha_1 = x3 has rate x2 u1, which depends on u1: it "
    "is level 1 of chain 2, not a level-0 state.",
)


def _printed_chained(fields, name: str):
    """The chained coordinates with only the listed fields (a display of the seed that drops equations)."""
    from ...core.system import DriftlessSystem

    chained = auv_chained().chained
    return DriftlessSystem(chained.states, fields, inputs=chained.inputs[: len(fields)], name=name)


_ROW_319_GAMMA = dict(
    key="3.19-gamma",
    equation="(3.19)",
    seed=r"five equations for $\xi_0, \alpha_0, \alpha_1, \eta_0, \eta_1$",
    correct=r"add the fourth chain $\dot\gamma_0 = \dot x_4^0 = u_4$ ($n_4 = 0$): "
    "six states, four inputs",
    severity="incomplete",
    explanation="The display omits the one-state chain gamma_0 = x6 (x6' = u4 in (3.24)); without it "
    "the form has five states and three inputs for a six-state, four-input vehicle.",
    check=rank(
        lambda: _printed_chained(auv_chained().chained.fields[:3], "seed (3.19)"),
        lambda: auv_chained().chained,
        "the seed's five equations (3.19) and the chained form (2,2,1)",
    ),
    how_checked="Accessibility rank of the printed equations (on the six chained coordinates) versus "
    "the chained form (2,2,1).",
)


_ROW_434_CHAINS = dict(
    key="4.34-chains",
    equation="(4.34)",
    seed=r"$\dot x_1 = x_1^0 = u_1,\ \dot x_2 = x_2^0 = u_2,\ \dot x_4 = x_3^0 = u_3,\ "
    r"\dot x_6 = x_4^0 = u_4$",
    correct=r"$x_1 = x_1^0, x_2 = x_2^0, x_4 = x_3^0, x_6 = x_4^0$ with $\dot x = u$, and "
    r"$\dot x_3 = x_2 u_1,\ \dot x_5 = x_4 u_1$ (3.24)",
    severity="incomplete",
    explanation="The display equates states with their rates and drops the two chain equations, "
    "which carry all of the nonholonomy; what is printed is an integrator chain of rank 4.",
    check=rank(
        lambda: _printed_chained(
            [sp.Matrix([1 if i == k else 0 for i in range(6)]) for k in (0, 1, 3, 5)], "seed (4.34)"
        ),
        lambda: auv_chained().chained,
        "(4.34) as printed (x3, x5 never move) and the chained form (3.24)",
    ),
    how_checked="Accessibility rank of the printed equations versus the chained form (3.24).",
)


# ---------------------------------------------------------------------- (3.22)
def _lie(h, k: int = 1):
    from ...core.lie import lie_derivative

    T = auv_chained()
    return lie_derivative(h, T.f1, T.states, k)


def _lie_coordinate(seed: tuple[int, int], correct: tuple[int, int], x: int, what: str):
    """An identity check: L_f1^k h_j for the seed's and the corrected (j, k) against ``map[x]`` of (3.23)."""

    def derivative(j: int, k: int):
        return lambda: _lie(auv_chained().h[j], k)

    return identity(derivative(*seed), derivative(*correct), lambda: auv_chained().map[x], what)


_ROW_322_ALPHA0 = dict(
    key="3.22-alpha0",
    equation="(3.22)",
    seed=r"$\alpha_0 = L^1_{f_1} h_1$",
    correct=r"$\alpha_0 = L^1_{f_1} h_2 = \tan\psi$",
    severity="typo",
    explanation="L_f1 h1 = L_f1 x = 1 is constant (f1 is normalised so), so it cannot be a "
    "coordinate; (3.23) uses the intended L_f1 h2 = tan(psi).",
    check=_lie_coordinate((0, 1), (1, 1), 1, "L_f1 h - x2 of (3.23)"),
    how_checked="Lie derivatives computed with nh.lie.lie_derivative and compared with x2 of (3.23).",
)


_ROW_322_ETA0 = dict(
    key="3.22-eta0",
    equation="(3.22)",
    seed=r"$\eta_0 = L^0_{f_1} h_3$",
    correct=r"$\eta_0 = L^1_{f_1} h_3 = -\tan\theta\sec\psi$",
    severity="typo",
    explanation="L^0 h3 = h3 = z is eta_1 again; the top of chain 3 is the first Lie derivative, as "
    "(3.23) has it.",
    check=_lie_coordinate((2, 0), (2, 1), 3, "L_f1^k h3 - x4 of (3.23)"),
    how_checked="Lie derivatives computed with nh.lie.lie_derivative and compared with x4 of (3.23).",
)


@cache
def _annihilation_values():
    from ...core.numeric import compile_matrix

    T = auv_chained()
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
    worst_seed, worst_low = residual(seed, 0.0), residual(low, 0.0)
    smallest_det = float(np.min(np.abs(np.linalg.det(decoupling))))
    return CheckResult(
        holds(worst_seed),
        holds(worst_low) and smallest_det > tolerance("significant"),
        f"max |dlambda . f_i| over the seed's list {worst_seed:.3g}; over dh1, dh2, dh3 {worst_low:.3g}; "
        f"min |det [dL h2; dL h3; dh4] [f2 f3 f4]| = {smallest_det:.3g}",
    )


_ROW_322_ANNIHILATORS = dict(
    key="3.22-annihilators",
    equation="(3.22)",
    seed=r"$G_0$ is annihilated by $dh_1, dh_2, dL^0_{f_1}h_2, dL^1_{f_1}h_2, dh_3, dL^0_{f_1}h_3, "
    r"dL^1_{f_1}h_3, dh_4$",
    correct=r"$G_0$ is annihilated by $dh_1, dh_2, dh_3$ (the levels below the tops); the tops "
    r"$dL_{f_1}h_2, dL_{f_1}h_3, dh_4$ must not annihilate it: "
    r"$[dL_{f_1}h_2; dL_{f_1}h_3; dh_4]\,[f_2\ f_3\ f_4]$ is nonsingular",
    severity="wrong maths",
    explanation="If the tops annihilated G0 = span{f2, f3, f4}, the inputs u2, u3, u4 would not "
    "depend on wx, wy, wz and the input map beta(q) would be singular. The condition is that dL^k "
    "h_j annihilates G0 for k < n_j only; d tan(psi) . f3 = sin(phi) sec^2(psi) sec(theta) != 0.",
    check=_check_322_annihilators,
    bespoke="annihilation by lists of different lengths, and nonsingularity of the tops' matrix",
    how_checked="Gradients of the listed functions applied to f2, f3, f4 at random states, and the "
    "determinant of the tops' decoupling matrix.",
)


# ---------------------------------------------------------------------- (3.25): the domain
def _check_325_domain() -> CheckResult:
    from ...core.errors import SingularConfigurationError
    from ...core.numeric import compile_matrix

    T = auv_chained()
    raw = compile_matrix(T.map, T.states)
    q = np.array([0.4, -0.2, 0.1, 0.3, 0.2, 0.1])
    twin = q + np.array([0, 0, 0, np.pi, np.pi - 2 * q[4], np.pi])  # (phi + pi, pi - theta, psi + pi)
    theta, psi = 0.5, 0.6
    alpha = 2 * np.arctan(np.tan(theta / 2) * np.tan(psi / 2))
    rotation_by_pi = np.array([0, 0, 0, alpha + np.pi, theta, psi])
    both = np.stack([q, twin, rotation_by_pi])
    seed_condition = bool(np.all(np.abs(np.cos(both[:, 4]) * np.cos(both[:, 5])) > 0.1))
    same_image = holds(residual(raw(q), raw(twin)))
    x6 = raw(rotation_by_pi)[5, 0]
    x6_blows_up = not np.isfinite(x6) or abs(x6) > 1 / tolerance("exact")
    seed_holds = seed_condition and not same_image and not x6_blows_up
    states = _states()
    back = T.from_chained(T.to_chained(states))
    round_trip = residual((back - states + np.pi) % (2 * np.pi) - np.pi, 0.0)
    refused = 0
    for bad in (twin, rotation_by_pi):
        try:
            T.to_chained(bad)
        except SingularConfigurationError:
            refused += 1
    return CheckResult(
        seed_holds,
        holds(round_trip) and refused == 2,
        f"cos psi cos theta != 0 at both twins and at phi = alpha + pi; twins share x: {same_image}; "
        f"x6 infinite at phi = alpha + pi: {x6_blows_up}; library round trip on D {round_trip:.2g}, "
        f"refuses the twin and the rotation by pi: {refused == 2}",
    )


_ROW_325_DOMAIN = dict(
    key="3.25-domain",
    equation="(3.25)",
    seed=r"the inputs can be calculated provided $\cos\psi\cos\theta \neq 0$",
    correct=r"the transformation is a diffeomorphism on "
    r"$\{\cos\psi > 0,\ \cos\theta > 0,\ 1 + \mathrm{tr}R > 0\}$ onto $\mathbb{R}^6$",
    severity="incomplete",
    explanation="x6 is infinite where 1 + trace R = 0 (R is a rotation by pi: phi = alpha(theta, "
    "psi) + pi), and the Euler triples (phi + pi, pi - theta, psi + pi) have the same R and hence "
    "the same chained coordinates: with cos psi cos theta != 0 alone the map is not invertible.",
    check=_check_325_domain,
    bespoke="injectivity and domain of a map (twins with one image, a point where it is infinite)",
    how_checked="Two distinct states with cos psi cos theta != 0 and the same chained coordinates, "
    "and one where x6 is infinite; the library's round trip on its domain and its refusals.",
)


# ---------------------------------------------------------------------- (4.34)-(4.38)
def _formula_436():
    """z (as printed) and z' (corrected) of the pattern (3, 2), against y1^k u_j / k! at random (x, u)."""
    from ...forms import chained_to_power

    P = chained_to_power((3, 2))  # a pattern with levels k = 1 and 2
    x, u = P.chained.states, sp.symbols(f"u1:{P.structure.m + 1}", real=True)
    rates = P.jacobian * P.chained.G * sp.Matrix(u)
    z = list(P.power.z_index.items())  # ((j, k), index of z_j^k among the power coordinates)

    def sample():
        rng = np.random.default_rng(436)
        points = rng.uniform(-2, 2, (SAMPLES, len(x) + len(u)))
        y1, inputs = P.to_power(points[:, : len(x)])[:, 0], points[:, len(x) :]
        return points, np.column_stack(
            [y1**k / np.prod(np.arange(1, k + 1)) * inputs[:, j + 1] for (j, k), _ in z]
        )

    seed, correct = sp.Matrix([P.map[i] for _, i in z]), sp.Matrix([rates[i] for _, i in z])
    return formula((*x, *u), seed, correct, sample, "z - y1^k u_j/k! (pattern (3, 2))")


_ROW_436_DOT = dict(
    key="4.36-dot",
    equation="(4.36)",
    seed=r"$z_{j0}^k = \frac{1}{k!}(y_1)^k u_j$",
    correct=r"$\dot z_{j}^k = \frac{1}{k!}(y_1)^k u_j$",
    severity="typo",
    explanation="The time derivative is missing: the power form prescribes the rates of the z's.",
    check=deferred(_formula_436),
    how_checked="For the pattern (3, 2), z and z' from the chained -> power map compared with "
    "y1^k u_j / k! at random states and inputs.",
)


def _power_coordinates(printed: bool) -> sp.Matrix:
    """The power-form coordinates of (4.37) as printed (seven, z3 = x6) or the library's six."""
    from ...forms import chained_to_power

    P = chained_to_power((2, 2, 1))
    if not printed:
        return P.jacobian
    x1, x2, x3, x4, x5, x6 = P.chained.states
    seed = sp.Matrix([x1, x2, x4, x6, -x3 + x1 * x2, -x5 + x1 * x4, x6])  # (4.37): y1..y4, z1, z2, z3
    return seed.jacobian(P.chained.states)


_ROW_437_Z3 = dict(
    key="4.37-z3",
    equation="(4.37)-(4.38)",
    seed=r"$y_4 = x_6$ and $z_3 = z_{40}^0 = x_6$, $\dot z_{40}^0 = u_4$: seven coordinates",
    correct=r"six coordinates $(y_1, y_2, y_3, y_4, z_1, z_2)$; chain 4 has $n_4 = 0$, "
    r"so (4.35) gives it no $z$",
    severity="wrong maths",
    explanation="z3 duplicates y4 (k = 0 is outside 1 <= k <= n_j in (4.35)), so (4.37) is not a "
    "coordinate system and (4.38) repeats y4' = u4. The library uses the six coordinates with chain "
    "lengths (2, 2, 1); rho(z) of (4.39) then reads z1^2 + z2^2 + y4^2.",
    check=rank(
        lambda: _power_coordinates(True),
        lambda: _power_coordinates(False),
        "the Jacobian of the power coordinates (4.37) (seven functions of six states) and of the library's "
        "six",
    ),
    how_checked="Rank of the Jacobian of the seed's seven functions versus the determinant of the "
    "library's six.",
)


# ---------------------------------------------------------------------- the table, in the seed's order
#: The errata of (3.19)-(3.25) and (4.34)-(4.38), in the seed's order (built by ``errata.table``).
TABLE = (
    _ROW_319_LEVELS,
    _ROW_319_GAMMA,
    _ROW_322_ALPHA0,
    _ROW_322_ETA0,
    _ROW_322_ANNIHILATORS,
    _ROW_325_U3,
    _ROW_325_U4,
    _ROW_325_V2_DENOMINATOR,
    _ROW_325_V2_R13,
    _ROW_325_DOMAIN,
    _ROW_434_CHAINS,
    _ROW_436_DOT,
    _ROW_437_Z3,
)
