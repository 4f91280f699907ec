"""Errata of the seed's chained and power forms: eq. (3.19)-(3.25) and (4.34)-(4.38).

Each entry's ``check`` evaluates the seed's printed formula live next to the corrected one. The formulas of
(3.25) are sympy expressions of the AUV state and inputs, written once: the generic
:func:`~nonholonomic.book.errata.checks.formula` checker compiles them, and the LaTeX these entries show is
their typeset (``TYPESET``, filled in when the table is built; the data file leaves it out). The truth they
are measured against is independent of the library's symbolic Jacobian: the rates of the chained coordinates
along the AUV's flow, by central differences of ``to_chained(q +- h G(q) v)``.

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
    """The formula check of u_(k+1) of (3.25): ``expression_of(printed)`` against the rate along the flow."""
    return formula(
        (*auv_chained().states, *V),
        expression_of(True),
        expression_of(False),
        lambda: _forward_sample(k),
        f"u{k + 1} - measured rate",
        kind="differenced",
    )


def _inverse(**printed):
    """The formula check of omega_x of the inverse (3.25) with the ``printed`` slips, against v2."""
    seed = _omega_x(**printed).xreplace(_inverse_wy_wz())
    correct = _omega_x(denominator=False, r13=False).xreplace(_inverse_wy_wz())
    return formula(
        (*auv_chained().states, *U), seed, correct, _inverse_sample, "omega_x - v2", kind="differenced"
    )


def _inverse_versions(**printed) -> dict:
    """The LaTeX of omega_x with the printed slips (``seed``) and corrected (``correct``)."""
    seed, correct = partial(_omega_x, **printed), partial(_omega_x, denominator=False, r13=False)
    return {"seed": typeset(r"\omega_x", seed), "correct": typeset(r"\omega_x", correct)}


# ---------------------------------------------------------------------- (3.19)
def _rate_in_u1(index: int):
    """d/du1 of the rate of the chained coordinate ``index`` in the form (2,2,1): zero at level 0."""
    chained = auv_chained().chained
    return sp.diff((chained.G * sp.Matrix(U))[index], U[0])


def _printed_chained(fields, name: str):
    """The chained coordinates with only the listed fields (a display of the seed that drops equations)."""
    from ...core.system import DriftlessSystem

    chained = auv_chained().chained
    return DriftlessSystem(chained.states, fields, inputs=chained.inputs[: len(fields)], name=name)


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


def _power_coordinates(printed: bool) -> sp.Matrix:
    """The power-form coordinates of (4.37) as printed (seven, z3 = x6) or the library's six."""
    from ...forms import chained_to_power

    P = chained_to_power((2, 2, 1))
    if not printed:
        return P.jacobian
    x1, x2, x3, x4, x5, x6 = P.chained.states
    seed = sp.Matrix([x1, x2, x4, x6, -x3 + x1 * x2, -x5 + x1 * x4, x6])  # (4.37): y1..y4, z1, z2, z3
    return seed.jacobian(P.chained.states)


# ---------------------------------------------------------------------- the checks, by name
#: The checks that ``data/chapter3_forms.json`` names (:func:`~nonholonomic.book.errata.table` joins them).
CHECKS = {
    "identity_319_levels": identity(
        sp.Integer(0),  # a level-0 state x_j^0 has x' = u_j, independent of the generator's input u1
        lambda: auv_chained().chained.states[1],  # level 1: x_2^1' = x_2^0 u1
        lambda: _rate_in_u1(2),
        "d/du1 of alpha_1' (alpha_1 = x3)",
    ),
    "rank_319_gamma": rank(
        lambda: _printed_chained(auv_chained().chained.fields[:3], "seed (3.19)"),
        lambda: auv_chained().chained,
        "the seed's five equations (3.19) and the chained form (2,2,1)",
    ),
    "identity_322_alpha0": _lie_coordinate((0, 1), (1, 1), 1, "L_f1 h - x2 of (3.23)"),
    "identity_322_eta0": _lie_coordinate((2, 0), (2, 1), 3, "L_f1^k h3 - x4 of (3.23)"),
    "check_322_annihilators": _check_322_annihilators,
    "formula_325_u3": deferred(_forward, _u3, 2),
    "formula_325_u4": deferred(_forward, _u4, 3),
    "formula_325_v2_denominator": deferred(partial(_inverse, denominator=True, r13=False)),
    "formula_325_v2_r13": deferred(partial(_inverse, denominator=False, r13=True)),
    "check_325_domain": _check_325_domain,
    "rank_434_chains": rank(
        lambda: _printed_chained(
            [sp.Matrix([1 if i == k else 0 for i in range(6)]) for k in (0, 1, 3, 5)], "seed (4.34)"
        ),
        lambda: auv_chained().chained,
        "(4.34) as printed (x3, x5 never move) and the chained form (3.24)",
    ),
    "formula_436_dot": deferred(_formula_436),
    "rank_437_z3": rank(
        lambda: _power_coordinates(True),
        lambda: _power_coordinates(False),
        "the Jacobian of the power coordinates (4.37) (seven functions of six states) and of the library's "
        "six",
    ),
}

#: The entries whose LaTeX (``seed``, ``correct``) is the typeset of the sympy expressions their check
#: evaluates: :func:`~nonholonomic.book.errata.table` fills them in, and the data file leaves them out.
TYPESET = {
    "3.25-u3": versions("u_3", _u3),
    "3.25-u4": versions("u_4", _u4),
    "3.25-v2-denominator": _inverse_versions(denominator=True, r13=False),
    "3.25-v2-r13": _inverse_versions(denominator=False, r13=True),
}
