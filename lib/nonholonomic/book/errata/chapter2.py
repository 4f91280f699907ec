"""Errata of the seed's chapters 1 and 2: eq. (1.1), §2.2, (2.3), §2.5, (2.15) and (2.19).

Each entry's ``check`` evaluates the seed's statement live against the library's models and
reports whether it fails where the corrected statement holds.  The numeric checks use fixed
random states (reproducible); the symbolic ones use :mod:`nonholonomic.core.lie` and the chained-form
dynamic extension of :mod:`nonholonomic.control.controllers.dynamic`.

Confirmed correct (no entry): the unicycle and car constraints (2.16)-(2.18) and fields (2.17),
(2.19) (``C(q) G(q) = 0`` is verified when the models are built); the bracket convention (2.10);
the filtration (2.9).

Examples
--------
>>> from nonholonomic.book.errata import table
>>> [e.key for e in table("chapter2")]
['1.1-linear', '2.2-nullspace-dim', '2.3-shape', '2.5-chow-necessity', '2.15-compensator', '2.19-singular']
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp

from . import CheckResult
from .checks import deferred, formula, holds, random_states, residual

__all__: list[str] = []

_SAMPLES = 16


@cache
def _models():
    from ...models import auv, kinematic_car, unicycle

    return {"unicycle": unicycle(), "car": kinematic_car(), "AUV": auv()}


def _states(system, count: int = _SAMPLES, seed: int = 1221) -> np.ndarray:
    return random_states(system, count, seed)


# ---------------------------------------------------------------------- (1.1)
def _check_11_linear() -> CheckResult:
    """g1 of the unicycle is not linear in q; every model's q' = G(q) v is linear in v."""
    rng = np.random.default_rng(11)
    uni = _models()["unicycle"]
    g1 = uni.field_function(0)
    q, p = _states(uni), _states(uni, seed=12)
    a = rng.uniform(1.5, 3.0, (_SAMPLES, 1))
    homogeneity = residual(g1(a * q), a * g1(q))
    additivity = residual(g1(q + p), g1(q) + g1(p))
    seed_holds = holds(homogeneity) and holds(additivity)
    worst_input, worst_time = 0.0, True
    for system in _models().values():
        x = _states(system)
        v, w = rng.uniform(-2, 2, (2, _SAMPLES, system.m))
        b, c = rng.uniform(-2, 2, (2, _SAMPLES, 1))
        gap = system.rhs(x, b * v + c * w) - b * system.rhs(x, v) - c * system.rhs(x, w)
        worst_input = max(worst_input, residual(gap, 0.0))
        # time invariant: the fields depend on the states and constant parameters only
        worst_time &= system.G.free_symbols <= set(system.states) | set(system.parameters)
    return CheckResult(
        seed_holds,
        holds(worst_input) and worst_time,
        f"unicycle g1 = (cos theta, sin theta, 0): max |g1(a q) - a g1(q)| = {homogeneity:.3g}, "
        f"max |g1(q + p) - g1(q) - g1(p)| = {additivity:.3g}; G(q) v is linear in v "
        f"(max superposition gap {worst_input:.2g} over unicycle, car, AUV) and has no explicit t",
    )


# ---------------------------------------------------------------------- (2.3) and §2.2
def _check_23_shape() -> CheckResult:
    shapes = {name: s.constraints.shape for name, s in _models().items()}
    dims = {name: (s.n, s.n - s.m) for name, s in _models().items()}
    seed_holds = all(shapes[name] == (n, n) for name, (n, _) in dims.items())
    annihilates = True
    for system in _models().values():
        x = _states(system)
        CG = np.einsum("...ij,...jk->...ik", system.constraints_numeric(x), system.G_numeric(x))
        annihilates &= holds(residual(CG, 0.0))
    correct_holds = annihilates and all(shapes[name] == (k, n) for name, (n, k) in dims.items())
    listed = ", ".join(
        f"{name} {r}x{c} (n = {dims[name][0]}, k = {dims[name][1]})" for name, (r, c) in shapes.items()
    )
    return CheckResult(seed_holds, correct_holds, f"C(q) shapes: {listed}; C(q) G(q) = 0 at random states")


#: The dimension n of the state and the number k of constraints, in the formulas of §2.2.
N, K = sp.symbols("n k", integer=True, positive=True)


def _nullity_sample() -> tuple[np.ndarray, np.ndarray]:
    """(n, k) of each model at its random states, and the null space's dimension n - rank C(q) there."""
    points, truth = [], []
    for system in _models().values():
        C = system.constraints_numeric(_states(system))
        points += [(system.n, C.shape[1])] * len(C)
        truth += [system.n - int(np.linalg.matrix_rank(M)) for M in C]
    return np.array(points, dtype=float), np.array(truth, dtype=float)


# ---------------------------------------------------------------------- (2.19)
def _check_219_singular() -> CheckResult:
    from ...analysis.controllability import accessibility
    from ...core.errors import SingularConfigurationError

    car = _models()["car"]
    singular_set = accessibility(car).singular_set
    zeros = set()
    for factor in singular_set.undefined:
        zeros |= set(singular_set.solutions.get(factor, set()))
    g1 = car.field_function(0)
    theta_rate = []
    for eps in (1e-2, 1e-4):
        q = np.array([[0.0, 0.0, 0.0, np.pi / 2 - eps], [0.0, 0.0, 0.0, -np.pi / 2 + eps]])
        theta_rate.append(np.abs(g1(q)[:, 2]))
    # g1 unbounded: theta' = tan(phi)/l grows like 1/eps at both ends
    growth = theta_rate[1] / theta_rate[0]
    unbounded = bool(np.all(growth > 50))
    refused = 0
    for phi in (np.pi / 2, -np.pi / 2):
        try:
            car.check_configuration([0.0, 0.0, 0.0, phi])
        except SingularConfigurationError:
            refused += 1
    seed_holds = zeros == {sp.pi / 2} and not unbounded
    correct_holds = zeros == {sp.pi / 2, -sp.pi / 2} and unbounded and refused == 2
    return CheckResult(
        seed_holds,
        correct_holds,
        f"car singular set: {'; '.join(singular_set.conditions())}, zeros in (-pi, pi]: "
        f"{sorted(zeros, key=float)}; |theta'| per unit v at pi/2 - 1e-4 over pi/2 - 1e-2: "
        f"{growth.round(1).tolist()} (both ends, unbounded); refuses phi = +-pi/2: {refused == 2}",
    )


# ---------------------------------------------------------------------- §2.5
def _flat_system():
    """q1' = v1, q2' = exp(-1/q1^2) v2: smooth, not analytic at q1 = 0."""
    from ...core.system import DriftlessSystem

    q1, q2 = sp.symbols("q1 q2", real=True)
    return DriftlessSystem((q1, q2), [[1, 0], [0, sp.exp(-1 / q1**2)]], name="flat counterexample")


def _check_25_chow() -> CheckResult:
    from ...analysis.controllability import rank_at
    from ...core.lie import ad, bracket
    from ...sim.simulation import flow

    system = _flat_system()
    q1, q2 = system.states
    g1, g2 = system.fields
    # the brackets: ad_g1^k g2 = (0, f^(k)(q1)); brackets of two of them vanish identically
    chain = [ad(g1, g2, system.states, k) for k in range(6)]
    at_zero = [sp.limit(field[1], q1, 0) for field in chain]
    cross = [bracket(chain[i], chain[j], system.states) for i in range(3) for j in range(i + 1, 4)]
    cross_zero = all(sp.simplify(b) == sp.zeros(2, 1) for b in cross)
    larc_fails_at_zero = all(value == 0 for value in at_zero) and cross_zero
    larc_holds_elsewhere = rank_at(system, [1.0, 0.0]) == 2
    # yet (0, 0) -> (0, 1): drive q1 to 1, move q2 where exp(-1/q1^2) = 1/e, drive back
    with np.errstate(divide="ignore", invalid="ignore"):
        q = flow(system, [0.0, 0.0], [1.0, 0.0], 1.0)
        q = flow(system, q, [0.0, np.e], 1.0)
        q = flow(system, q, [-1.0, 0.0], 1.0)
    reached = residual(q, [0.0, 1.0])
    controllable_at_zero = holds(reached)
    # the corrected statement: the field is smooth but not analytic at 0 (zero Taylor series, f != 0)
    not_analytic = all(value == 0 for value in at_zero) and g2[1].subs(q1, 1) != 0
    seed_holds = not (controllable_at_zero and larc_fails_at_zero)  # "necessary": controllable => LARC
    return CheckResult(
        seed_holds,
        larc_holds_elsewhere and not_analytic and controllable_at_zero,
        f"q1' = v1, q2' = exp(-1/q1^2) v2: ad_g1^k g2 at q1 = 0 is {at_zero} (k = 0..5) and brackets "
        f"between them vanish: dim Delta_c = 1 on q1 = 0; rank 2 at q1 = 1; the three-leg manoeuvre "
        f"(0, 0) -> (0, 1) misses by {reached:.2g}; exp(-1/q1^2) has a zero Taylor series at 0 "
        "(not analytic)",
    )


# ---------------------------------------------------------------------- (2.15)
def _check_215_compensator() -> CheckResult:
    from ...control.controllers import DynamicExtension
    from ...control.controllers.base import CHAINED_STATES

    nu = len(DynamicExtension.compensator_states)
    H = DynamicExtension.static_decoupling_matrix()
    D = DynamicExtension.decoupling_matrix()
    n, m = len(CHAINED_STATES), H.shape[1]
    outputs = len(DynamicExtension.outputs())
    determinant = DynamicExtension.decoupling_determinant()
    # seed: zeta = c + d r is algebraic, so v = a(q, c + d r) + b r is a static feedback whose
    # decoupling matrix is H (rank 2 < 4); and r in R^nu cannot span the outputs' second derivatives
    static_rank = H.rank()
    seed_holds = static_rank == outputs and nu >= outputs
    zeta1 = sp.Symbol("zeta1", real=True)
    full_state = 2 * outputs == n + nu  # no internal dynamics left
    correct_holds = D.shape == (outputs, m) and sp.simplify(determinant - zeta1**2) == 0 and full_state
    return CheckResult(
        seed_holds,
        bool(correct_holds),
        f"AUV chained form (n = {n}, m = {m}): static decoupling matrix rank {static_rank} < {outputs}; with "
        f"zeta' = c + d r (nu = {nu} integrators) z'' = D r has D of shape {D.shape}, det D = {determinant}: "
        f"r has m = {m} components, not nu = {nu}; relative degrees 2 x {outputs} = n + nu = {n + nu}",
    )


# ---------------------------------------------------------------------- the checks, by name
#: The checks that ``data/chapter2.json`` names (:func:`~nonholonomic.book.errata.table` joins them).
CHECKS = {
    "check_11_linear": _check_11_linear,
    "formula_22_nullspace_dim": deferred(
        formula, (N, K), N - 1, N - K, _nullity_sample, "dim - (n - rank C(q))"
    ),
    "check_23_shape": _check_23_shape,
    "check_25_chow": _check_25_chow,
    "check_215_compensator": _check_215_compensator,
    "check_219_singular": _check_219_singular,
}
