"""Errata of the seed's AUV model and its controllability: eq. (3.1)-(3.18), §3.1-3.2.

Each entry's ``check`` evaluates the seed's printed version live next to the library's and
reports whether the seed's fails where the library's holds.  The truths used are independent of
the seed: the rotation ``Rz(psi) Ry(theta) Rx(phi)`` (checked against scipy in the tests), the
accessibility filtration and nilpotency report of :mod:`nonholonomic.analysis.controllability`, finite
differences of the right-hand side, and controllability Gramians integrated along references.

Confirmed correct (no entry): the eight entries of (3.2) that are printed; J1 and J2 of (3.5);
the equations (3.6), the matrix (3.7), the vector form (3.8) and the fields (3.12); the first
expanded constraint after (3.8) and the matrix (3.10); the bracket convention (3.16) and the
brackets ``[g1,g3] = a``, ``[g1,g4] = -s`` with the matrix ``C_c`` of §3.2.1 (determinant
``1/cos(theta)``); the rank 4 of (3.14); the block ``A1`` and ``B(t)`` of (3.18).

Examples
--------
>>> from nonholonomic.book.errata import table
>>> [e.key for e in table("chapter3_model")][:3]
['3.2-r13', '3.9-a-row', '3.15-nilpotent']
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp

from . import CheckResult
from .checks import auv, deferred, euler_trig, formula, tolerance, versions

__all__: list[str] = []

_SAMPLES = 16


# ---------------------------------------------------------------------- shared machinery
@cache
def _states() -> np.ndarray:
    return auv().sample_states(np.random.default_rng(3102), _SAMPLES, margin=0.1)


@cache
def _inputs() -> np.ndarray:
    return np.random.default_rng(3103).uniform(-2.0, 2.0, (_SAMPLES, 4))


#: The AUV's inputs (v, wx, wy, wz) as symbols.
V = sp.symbols("v omega_x omega_y omega_z", real=True)
#: The entry the seed's (3.2) does not print.
UNPRINTED = sp.Symbol("?")


def _rotation(printed: bool) -> sp.Matrix:
    """R of (3.2): ``printed`` has the seed's eight entries and :data:`UNPRINTED` for r13; else complete."""
    sf, cf, st, ct, sp_, cp = euler_trig()
    r13 = UNPRINTED if printed else cp * st * cf + sp_ * sf
    return sp.Matrix(
        [
            [ct * cp, st * sf * cp - cf * sp_, r13],
            [ct * sp_, st * sf * sp_ + cf * cp, st * cf * sp_ - sf * cp],
            [-st, sf * ct, cf * ct],
        ]
    )


def _elementary_rotations(q: np.ndarray) -> np.ndarray:
    """Rz(psi) Ry(theta) Rx(phi) at states ``(N, 6)``: the truth for (3.2), one elementary rotation each."""

    def about(axis: int, angle: np.ndarray) -> np.ndarray:
        i, j = [k for k in range(3) if k != axis]
        c, s = np.cos(angle), np.sin(angle)
        M = np.zeros((len(angle), 3, 3))
        M[:, axis, axis] = 1.0
        M[:, i, i] = M[:, j, j] = c
        M[:, i, j], M[:, j, i] = (-s, s) if axis != 1 else (s, -s)
        return M

    return about(2, q[:, 5]) @ about(1, q[:, 4]) @ about(0, q[:, 3])


def _formula_32_r13():
    return formula(
        auv().states,
        _rotation(True).xreplace({UNPRINTED: 0}),
        _rotation(False),
        lambda: (_states(), _elementary_rotations(_states())),
        "R - Rz Ry Rx (r13 not printed: 0)",
    )


# ---------------------------------------------------------------------- (3.9): expanded constraints
def _constraint_row(printed: bool) -> sp.Matrix:
    """The coefficients of (x', y', z') in the expanded second constraint a^T p' = 0 below (3.8)."""
    sf, cf, st, ct, sp_, cp = euler_trig()
    first = (sp_ * st * cf - sp_ * sf) if printed else (cp * st * cf + sp_ * sf)
    return sp.Matrix([[first, sp_ * st * cf - cp * sf, ct * cf]])


def _along_the_model(row: sp.Matrix) -> sp.Expr:
    """row . p' with p' = J1 v the AUV's translational kinematics."""
    return (row * auv().G[:3, :] * sp.Matrix(V))[0]


def _formula_39_a_row():
    return formula(
        (*auv().states, *V),
        _along_the_model(_constraint_row(True)),
        _along_the_model(_constraint_row(False)),
        lambda: (np.hstack([_states(), _inputs()]), np.zeros(_SAMPLES)),
        "row . p'",
    )


@cache
def _accessibility():
    from ...analysis.controllability import accessibility

    return accessibility(auv())


@cache
def _nilpotency():
    from ...analysis.controllability import nilpotency

    return nilpotency(auv(), max_length=4)


@cache
def _so3_identities() -> bool:
    """[g2,g3] = g4 and ad_g2^4 g3 = g3: the body rotations never stop bracketing."""
    from ...core.lie import ad, bracket
    from ...core.symbolic import is_zero

    vehicle = auv()
    _, g2, g3, g4 = vehicle.fields
    first = bracket(g2, g3, vehicle.states, simplify=False) - g4
    fourth = ad(g2, g3, vehicle.states, 4, simplify=False) - g3
    return all(is_zero(e) for e in (*first, *fourth))


@cache
def _frozen_condition():
    from ...analysis.linearization import frozen_kalman_condition

    return frozen_kalman_condition(auv())


@cache
def _silverman_at_rest():
    from ...analysis.linearization import silverman_condition

    return silverman_condition(auv(), fixed={"v_d1": 0})


@cache
def _rotating_reference(v: tuple[float, ...], t_final: float = 3.0):
    """The LTV linearization along the constant-input run from a fixed state (exact reference)."""
    from ...analysis.linearization import along_reference, reference_from_simulation
    from ...sim.simulation import simulate

    q0 = np.array([0.0, 0.0, 1.0, 0.2, 0.3, -0.4])
    run = simulate(auv(), q0, t_final, list(v), timepts=np.linspace(0.0, t_final, 301))
    velocity = np.asarray(v, dtype=float)
    q_ref, v_ref = reference_from_simulation(run, inputs=lambda t: velocity)
    return along_reference(auv(), q_ref, v_ref)


# ---------------------------------------------------------------------- (3.15) / §3.2.1
def _check_315_nilpotent() -> CheckResult:
    report = _nilpotency()
    acc = _accessibility()
    so3 = _so3_identities()
    counts = {length: len(labels) for length, labels in report.nonzero.items()}
    seed_claim = report.order == 2 and set(report.nonzero[2]) == {"[g1,g3]", "[g1,g4]"}
    return CheckResult(
        seed_holds=seed_claim,
        correct_holds=report.order is None
        and all(counts[k] > 0 for k in (2, 3, 4))
        and so3
        and acc.growth_vector == (4, 6)
        and acc.labels[4:] == ("[g1,g3]", "[g1,g4]"),
        detail=f"non-zero left-normed brackets by length: {counts}; [g2,g3] = g4 and "
        f"ad_g2^4 g3 = g3 (never zero): {so3}; growth vector {acc.growth_vector} with {acc.labels[4:]}",
    )


def _check_315_singular_set() -> CheckResult:
    from ...analysis.controllability import rank_at
    from ...core.errors import SingularConfigurationError

    singular = _accessibility().singular_set
    theta = auv().states[4]
    solutions = singular.solutions.get(sp.cos(theta), sp.EmptySet)
    refused = 0
    for value in (np.pi / 2, -np.pi / 2):
        try:
            rank_at(auv(), [0.0, 0.0, 0.0, 0.3, value, 0.2])
        except SingularConfigurationError:
            refused += 1
    near = [rank_at(auv(), [0.0, 0.0, 0.0, 0.3, s * (np.pi / 2 - 1e-4), 0.2]) for s in (1, -1)]
    seed_set = sp.FiniteSet(sp.pi / 2)
    return CheckResult(
        seed_holds=solutions == seed_set and bool(singular.rank_drop),
        correct_holds=solutions == sp.FiniteSet(-sp.pi / 2, sp.pi / 2)
        and not singular.rank_drop
        and sp.simplify(singular.determinant * sp.cos(theta) - 1) == 0
        and refused == 2
        and near == [6, 6],
        detail=f"det C_c = {singular.determinant} (no zeros: rank drop factors {singular.rank_drop}); "
        f"fields undefined where cos(theta) = 0, theta in {solutions} of (-pi, pi]; rank 6 at "
        f"|theta| = pi/2 - 1e-4: {near}",
    )


# ---------------------------------------------------------------------- (3.18)
def _linearization(printed: bool) -> sp.Matrix:
    """A(t) of (3.18) in the reference symbols: the printed blocks (O, A1; O, A2 missing: O) or the whole."""
    from ...analysis.linearization import reference_symbols, symbolic_matrices

    if not printed:
        return symbolic_matrices(auv())[0]
    (_, _, _, _, theta, psi), (v1, *_) = reference_symbols(auv())
    st, ct, sp_, cp = sp.sin(theta), sp.cos(theta), sp.sin(psi), sp.cos(psi)
    A = sp.zeros(6, 6)
    A[0, 4], A[0, 5] = -cp * st * v1, -sp_ * ct * v1
    A[1, 4], A[1, 5] = -sp_ * st * v1, cp * ct * v1
    A[2, 4] = -ct * v1
    return A


def _differenced_jacobian() -> tuple[np.ndarray, np.ndarray]:
    """Random references (q_d, v_d) and d(G(q) v)/dq there by central differences (the truth for (3.18))."""
    vehicle, q, v, h = auv(), _states(), _inputs(), 1e-6
    columns = [(vehicle.rhs(q + h * e, v) - vehicle.rhs(q - h * e, v)) / (2 * h) for e in np.eye(6)]
    return np.hstack([q, v]), np.stack(columns, axis=-1)


def _formula_318_A2():
    from ...analysis.linearization import reference_symbols

    q_d, v_d = reference_symbols(auv())
    return formula(
        (*q_d, *v_d),
        _linearization(True),
        _linearization(False),
        _differenced_jacobian,
        "A - differenced Jacobian",
        kind="differenced",
    )


def _check_318_condition() -> CheckResult:
    from ...analysis.controllability import kalman_rank
    from ...analysis.linearization import reference_symbols

    vehicle = auv()
    condition = _frozen_condition()
    q_d, v_d = reference_symbols(vehicle)
    q = np.array([0.0, 0.0, 0.0, 0.2, 0.3, -0.4])
    outside_seed = [1.0, -0.5, 0.3, -0.2]  # v_d1 != 0 and v_d3 != v_d1: the seed's condition fails
    on_seed = [0.0, 0.7, 0.0, 0.0]  # and at v_d1 = 0 no v_d2..v_d4 restore the rank
    rank_outside = kalman_rank(*vehicle.linearize(q, outside_seed))
    rank_zero = kalman_rank(*vehicle.linearize(q, on_seed))
    return CheckResult(
        seed_holds=rank_outside < 6,
        correct_holds=condition.exact
        and condition.vanishing == (v_d[0],)
        and sp.simplify(condition.determinant - v_d[0] ** 2 / sp.cos(q_d[4])) == 0
        and rank_outside == 6
        and rank_zero == 4,
        detail=f"minor {condition.columns[4:]} of [B, AB]: det = {condition.determinant}; rank where "
        f"v_d1 = 0: {condition.rank_where_vanishing[v_d[0]]}; frozen rank at v_d = {outside_seed}: "
        f"{rank_outside}, at v_d = {on_seed}: {rank_zero}",
    )


def _check_318_frozen() -> CheckResult:
    from ...analysis.linearization import reference_symbols

    vehicle = auv()
    ltv = _rotating_reference((0.0, 0.5, 0.0, 0.5))  # at rest, rotating about (1, 0, 1)/sqrt(2)
    frozen = sorted(set(ltv.frozen_kalman_ranks(np.linspace(0.0, 3.0, 7)).tolist()))
    smallest = float(np.linalg.eigvalsh(ltv.gramian(0.0, 3.0))[0])
    at_rest = _silverman_at_rest()
    q_d, v_d = reference_symbols(vehicle)
    expected = -v_d[1] * (v_d[2] ** 2 + v_d[3] ** 2) / sp.cos(q_d[4])
    return CheckResult(
        # the seed's test predicts controllability exactly when the frozen rank is 6
        seed_holds=(frozen == [6]) == (smallest > tolerance("significant")),
        correct_holds=frozen == [4]
        and smallest > tolerance("significant")
        and at_rest.exact
        and sp.simplify(at_rest.determinant - expected) == 0,
        detail=f"reference at rest with (wx, wz) = (0.5, 0.5): frozen Kalman ranks {frozen}, smallest "
        f"Gramian eigenvalue on [0, 3] s {smallest:.3g} (controllable); Silverman-Meadows minor at "
        f"v_d1 = 0: {at_rest.determinant}",
    )


# ---------------------------------------------------------------------- the checks, by name
#: The checks that ``data/chapter3_model.json`` names (:func:`~nonholonomic.book.errata.table` joins them).
CHECKS = {
    "formula_32_r13": deferred(_formula_32_r13),
    "formula_39_a_row": deferred(_formula_39_a_row),
    "check_315_nilpotent": _check_315_nilpotent,
    "check_315_singular_set": _check_315_singular_set,
    "formula_318_A2": deferred(_formula_318_A2),
    "check_318_condition": _check_318_condition,
    "check_318_frozen": _check_318_frozen,
}

#: The entries whose LaTeX (``seed``, ``correct``) is the typeset of the sympy expressions their check
#: evaluates: :func:`~nonholonomic.book.errata.table` fills them in, and the data file leaves them out.
TYPESET = {
    "3.2-r13": versions("R", _rotation),
    "3.9-a-row": versions(r"a^T", _constraint_row),
    "3.18-A2": versions("A(t)", _linearization),
}
