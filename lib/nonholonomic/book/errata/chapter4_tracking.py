"""Errata of the seed's reference trajectories and approximate-linearization tracker: §4.2-§4.3.1.

Each entry's ``check`` evaluates the seed's printed formula live next to the library's and reports
whether the seed's fails where the correct one holds.  The truths are independent of the library's
inverse maps: the forward chained map (3.23) for the roll angle, the vehicle's kinematics
``p' = R e_1 v`` for the speed, and the placed poles for the closed-loop matrix (whose corrected form,
``ApproximateLinearization.closed_loop_matrix``, the tests compare with the Jacobian of the nonlinear error
equations (4.13) under (4.17)).

Confirmed correct (no entry): (4.2)-(4.3); in (4.4) ``x_d, y_d, z_d, psi_d, theta_d``; in (4.5)
``v_d1 = u_d1/(cos psi_d cos theta_d)`` and the formulas for ``v_d2, v_d3, v_d4`` (which carry the
corrections of the chapter-3 errata ``3.25-*``); all nine entries of (4.6); (4.7)-(4.10); (4.13);
(4.14); the rank condition (4.15) for ``u_d1 != 0``; the law (4.17) and the reason for dividing
``k3, k5`` by ``u_d1``; the gains of §4.3.1 for six poles at -2.

Examples
--------
>>> from nonholonomic.book.errata import table
>>> [e.key for e in table("chapter4_tracking")][:3]
['4.1-source', '4.4-phi-cot', '4.4-phi-x6']
"""

from __future__ import annotations

from functools import cache, partial

import numpy as np
import sympy as sp

from . import CheckResult
from .checks import SAMPLES, auv_chained, deferred, equation, formula, holds, residual, typeset, versions

__all__ = ["seed_closed_loop_matrix", "seed_phi", "seed_speed"]


# ---------------------------------------------------------------------- shared machinery
def _reference_points(*, with_roll: bool) -> np.ndarray:
    """Random chained reference states x_d with |x_d2|, |x_d4| in [0.2, 2] (so theta_d, psi_d != 0)."""
    rng = np.random.default_rng(4404 if with_roll else 4400)
    x = rng.uniform(-3.0, 3.0, (SAMPLES, 6))
    for k in (1, 3):
        x[:, k] = rng.choice([-1.0, 1.0], SAMPLES) * rng.uniform(0.2, 2.0, SAMPLES)
    x[:, 5] = rng.choice([-1.0, 1.0], SAMPLES) * rng.uniform(0.2, 1.5, SAMPLES) if with_roll else 0.0
    return x


#: The reference's attitude and velocity, as (4.4)-(4.5) name them.
THETA, PSI = sp.symbols("theta_d psi_d", real=True)
VELOCITY = sp.symbols(r"\dot{x}_d \dot{y}_d \dot{z}_d", real=True)
UD1, XD6 = sp.symbols("u_d1 x_d6", real=True)
_U = (UD1, *sp.symbols("u_d2:5", real=True))  # the chained reference inputs


def _roll(*, cot_fixed: bool) -> sp.Expr:
    """phi_d of (4.4) in theta_d, psi_d; ``cot_fixed`` reads cot psi_d for the printed tan psi_d."""
    second = (sp.cot(PSI) if cot_fixed else sp.tan(PSI)) / sp.sin(THETA)
    return sp.acot(sp.cot(THETA) / sp.sin(PSI) + second)


def _speed(printed: bool) -> sp.Expr:
    """v_d1 of (4.5): the printed square root, or u_d1 / (cos psi_d cos theta_d)."""
    return sp.sqrt(sum(v**2 for v in VELOCITY)) if printed else UD1 / (sp.cos(PSI) * sp.cos(THETA))


@cache
def _compiled_roll(cot_fixed: bool):
    return sp.lambdify((THETA, PSI), _roll(cot_fixed=cot_fixed), modules="numpy")


def seed_phi(theta, psi, *, cot_fixed: bool = False):
    """The seed's roll (4.4): ``acot(cot theta / sin psi + tan psi / sin theta)``.

    Parameters
    ----------
    theta, psi : array_like
        The reference's pitch and yaw (rad).
    cot_fixed : bool, optional
        Read ``cot psi / sin theta`` for the second term (the typo corrected).

    Returns
    -------
    numpy.ndarray
        ``acot`` on its principal branch (-pi/2, pi/2], as ``arctan(1/c)`` (compiled from the same sympy
        expression the erratum's check evaluates).

    Examples
    --------
    >>> import numpy as np
    >>> theta, psi = np.array([0.3]), np.array([0.5])
    >>> alpha = 2 * np.arctan(np.tan(theta / 2) * np.tan(psi / 2))  # the roll that makes x6 = 0
    >>> bool(np.isclose(seed_phi(theta, psi, cot_fixed=True)[0], alpha[0]))
    True
    >>> bool(np.isclose(seed_phi(theta, psi)[0], alpha[0]))
    False
    """
    theta, psi = np.asarray(theta, dtype=float), np.asarray(psi, dtype=float)
    return np.asarray(_compiled_roll(bool(cot_fixed))(theta, psi), dtype=float)


def seed_speed(xdot, ydot, zdot):
    """The seed's first expression for the reference speed (4.5): ``sqrt(xdot^2 + ydot^2 + zdot^2)``.

    Parameters
    ----------
    xdot, ydot, zdot : array_like
        The reference's velocity in the earth frame.

    Returns
    -------
    numpy.ndarray

    Examples
    --------
    >>> float(seed_speed(-3.0, 0.0, 4.0))  # never negative: the sign of x_d' is lost
    5.0
    """
    speed = sp.lambdify(VELOCITY, _speed(True), modules="numpy")
    return np.asarray(speed(*(np.asarray(v, dtype=float) for v in (xdot, ydot, zdot))), dtype=float)


def _on_reference(expression: sp.Expr) -> sp.Expr:
    """An expression of (4.4)-(4.5) as a function of the chained reference (x_d, u_d), angles from (4.4)."""
    T = auv_chained()
    x, u = T.chained_states, _U
    psi = sp.atan(x[1])
    theta = -sp.atan(x[3] * sp.cos(psi))
    velocity = (u[0], x[1] * u[0], x[3] * u[0])  # x' = u1, y' = x2 u1, z' = x4 u1 (the chained form)
    known = {PSI: psi, UD1: u[0], XD6: x[5], **dict(zip(VELOCITY, velocity))}
    return expression.xreplace(known).xreplace({THETA: theta})


def _x6(roll: sp.Expr) -> sp.Expr:
    """x6 of the forward map (3.23) at the attitude (roll, theta_d, psi_d) (x6 depends on the angles only)."""
    T = auv_chained()
    phi, theta, psi = T.states[3:]
    return T.map[5].xreplace({phi: roll, theta: THETA, psi: PSI})


def _roll_check(seed: sp.Expr, correct: sp.Expr, *, with_roll: bool):
    def sample():
        x = _reference_points(with_roll=with_roll)
        return x, x[:, 5]

    return formula(
        auv_chained().chained_states,
        _on_reference(_x6(seed)),
        _on_reference(_x6(correct)),
        sample,
        "x6(q_d) - x_d6",
    )


def _formula_44_cot():
    """(4.4) as printed and with cot psi: x6 at the attitude must vanish (references with x_d6 = 0)."""
    return _roll_check(_roll(cot_fixed=False), _roll(cot_fixed=True), with_roll=False)


def _formula_44_x6():
    """(4.4) with cot psi and the library's roll: x6 at the attitude must be x_d6 (x_d6 != 0)."""
    return _roll_check(_roll(cot_fixed=True), _library_roll(), with_roll=True)


def _library_roll() -> sp.Expr:
    """The library's closed-form roll (the inverse map), rewritten in theta_d, psi_d and x_d6."""
    T = auv_chained()
    _, theta, psi = T.states[3:]
    return 2 * sp.atan(XD6) + T.alpha.xreplace({theta: THETA, psi: PSI})


def _speed_sample():
    rng = np.random.default_rng(4500)
    x = _reference_points(with_roll=True)
    u = rng.uniform(-2.0, 2.0, (SAMPLES, 4))
    u[:, 0] = np.where(np.arange(SAMPLES) % 2 == 0, -1.0, 1.0) * rng.uniform(0.2, 2.0, SAMPLES)
    return np.hstack([x, u]), np.zeros((SAMPLES, 3))


def _speed_check():
    """p' = R e1 v_d1 with each v_d1, against the reference's (x', y', z') (truth: zero residual)."""
    e1_column = sp.Matrix([sp.cos(THETA) * sp.cos(PSI), sp.cos(THETA) * sp.sin(PSI), -sp.sin(THETA)])

    def gap(printed: bool) -> sp.Matrix:
        return _on_reference(e1_column * _speed(printed) - sp.Matrix(VELOCITY))

    return formula(
        (*auv_chained().chained_states, *_U), gap(True), gap(False), _speed_sample, "R e1 v_d1 - p_d'"
    )


# ---------------------------------------------------------------------- (4.1)
def _formula_41_source():
    """x_d' = F(x_d) u_d with F the basis f1..f4 of (3.20)-(3.21) (cited) or the chained fields of (3.24)."""
    from ...control.trajectories import sinusoid

    T = auv_chained()
    u = sp.Matrix(_U)
    cited = sp.Matrix.hstack(T.f1, *T.system.fields[1:]).xreplace(dict(zip(T.states, T.chained_states)))

    def sample():  # points (x_d, u_d) along the sinusoid (4.7) and x_d' there by central differences
        ref, t, h = sinusoid(a=1.0, omega=np.pi), np.linspace(0.05, 2.0, SAMPLES), 1e-5
        points = np.hstack([ref.chained_states(t), ref.chained_inputs(t)])
        return points, (ref.chained_states(t + h) - ref.chained_states(t - h)) / (2 * h)

    return formula(
        (*T.chained_states, *_U), cited * u, T.chained.G * u, sample, "x_d' - F(x_d) u_d", kind="differenced"
    )


# ---------------------------------------------------------------------- (4.18)
def _gains_symbols():
    return sp.symbols("k1:7", real=True)


def _check_418_label() -> CheckResult:
    from ...control.controllers import ApproximateLinearization
    from ...control.controllers.base import SIGNALS

    k1, k2, k3, k4, k5, k6 = _gains_symbols()
    ud1 = SIGNALS["ud1"]
    printed = sp.Matrix(
        [
            [k1, 0, 0, 0, 0, 0],
            [0, k2, k3 / ud1, 0, 0, 0],
            [0, 0, 0, k4, k5 / ud1, 0],
            [0, 0, 0, 0, 0, k6],
        ]
    )
    e = sp.Matrix(sp.symbols("e1:7", real=True))
    law_417 = sp.Matrix([-k1 * e[0], -k2 * e[1] - k3 / ud1 * e[2], -k4 * e[3] - k5 / ud1 * e[4], -k6 * e[5]])
    seed_holds = printed.shape == (1, 1)  # "u_e4 = [...]": a scalar equal to a 4 x 6 matrix
    reproduces = (-printed * e - law_417).is_zero_matrix
    library = (printed - ApproximateLinearization.gain_matrix()).is_zero_matrix
    return CheckResult(
        seed_holds,
        reproduces and library,
        f"the printed matrix has shape {printed.shape} (u_e4 is a scalar); as K it gives -K e = (4.17): "
        f"{reproduces}; equals the library's gain matrix: {library}",
    )


# ---------------------------------------------------------------------- (4.19)
def seed_closed_loop_matrix() -> sp.Matrix:
    """The closed-loop matrix exactly as the seed prints it in (4.19) (with its sign errors).

    In the gain symbols ``k1..k6`` and the signal symbols ``ud1, xd2, xd4`` of
    :data:`nonholonomic.control.controllers.base.SIGNALS`.

    Examples
    --------
    >>> M = seed_closed_loop_matrix()
    >>> M[0, 0], M[5, 5]  # the seed's +k1 and +k6 (A - B K has -k1 and -k6)
    (k1, k6)
    """
    from ...control.controllers.base import SIGNALS

    k1, k2, k3, k4, k5, k6 = _gains_symbols()
    ud1, xd2, xd4 = SIGNALS["ud1"], SIGNALS["xd2"], SIGNALS["xd4"]
    return sp.Matrix(
        [
            [k1, 0, 0, 0, 0, 0],
            [0, -k2, -k3 / ud1, 0, 0, 0],
            [xd2 * k1, ud1, 0, 0, 0, 0],
            [0, 0, 0, -k4, -k5 / ud1, 0],
            [xd4 * k1, 0, 0, ud1, 0, 0],
            [0, 0, 0, 0, 0, k6],
        ]
    )


def _characteristic(matrix: sp.Matrix) -> sp.Matrix:
    """The coefficients of det(sI - M) after the leading 1, as a column."""
    return sp.Matrix(matrix.charpoly(sp.Symbol("s")).all_coeffs()[1:])


def _gain_sample():
    """Random (u_d1, x_d2, x_d4) for the seed's gains and for distinct poles; truth: prod (s - p_i)."""
    from ...control.controllers import ApproximateLinearization

    rng = np.random.default_rng(4190)
    cases = [
        ApproximateLinearization(gains=[2, 4, 4, 4, 4, 2]),
        ApproximateLinearization(poles=[-1.0, -0.8, -2.5, -1.5 + 1j, -1.5 - 1j, -3.0]),
    ]
    points, truth = [], []
    for ctrl in cases:
        for _ in range(SAMPLES // 2):
            ud1 = rng.choice([-1.0, 1.0]) * rng.uniform(0.3, 3.0)
            points.append([ud1, *rng.uniform(-3.0, 3.0, 2), *ctrl.gains])
            truth.append(np.poly(ctrl.poles).real[1:])
    return np.array(points), np.array(truth)


def _formula_419():
    from ...control.controllers import ApproximateLinearization
    from ...control.controllers.base import SIGNALS

    symbols = (SIGNALS["ud1"], SIGNALS["xd2"], SIGNALS["xd4"], *_gains_symbols())
    return formula(
        symbols,
        _characteristic(seed_closed_loop_matrix()),
        _characteristic(ApproximateLinearization.closed_loop_matrix()),
        _gain_sample,
        "char. poly coefficients - prod(s - p_i)",
    )


# ---------------------------------------------------------------------- §4.3.1
_SEED_431_INITIAL = (1.0, np.pi, 2.0, 0.0, 3.0, 0.0)  # "x_d(0)" as printed, with a = 1, omega = pi


def _check_431_initial() -> CheckResult:
    from ...control.trajectories import sinusoid
    from ..scenarios import scenario_a

    reference_start = sinusoid(a=1.0, omega=np.pi).chained_states(0.0)[0]
    printed = np.array(_SEED_431_INITIAL)
    seed_holds = holds(residual(reference_start, printed))
    plant_start = np.asarray(scenario_a().initial_state)
    eq_410 = np.array([0.0, np.pi, 0.0, 0.0, 1.0, 0.0])
    correct = holds(residual(plant_start, printed)) and holds(residual(reference_start, eq_410))
    return CheckResult(
        seed_holds,
        correct,
        f"the reference (4.7) starts at x_d(0) = {np.round(reference_start, 4).tolist()} = (4.10); "
        f"the printed values {np.round(printed, 4).tolist()} differ from it by "
        f"{np.round(printed - reference_start, 4).tolist()} and are scenario A's plant initial state",
    )


# ---------------------------------------------------------------------- the checks, by name
#: The checks that ``data/chapter4_tracking.json`` names (:func:`~nonholonomic.book.errata.table` joins them).
CHECKS = {
    "formula_41_source": deferred(_formula_41_source),
    "formula_44_phi_cot": deferred(_formula_44_cot),
    "formula_44_phi_x6": deferred(_formula_44_x6),
    "formula_45_speed_sign": deferred(_speed_check),
    "check_418_label": _check_418_label,
    "formula_419_signs": deferred(_formula_419),
    "check_431_initial": _check_431_initial,
}

#: The entries whose LaTeX (``seed``, ``correct``) is the typeset of the sympy expressions their check
#: evaluates: :func:`~nonholonomic.book.errata.table` fills them in, and the data file leaves them out.
TYPESET = {
    "4.4-phi-cot": {
        "seed": typeset(r"\phi_d", partial(_roll, cot_fixed=False)),
        "correct": lambda: "(for $x_{d6} = 0$) " + equation(r"\phi_d", _roll(cot_fixed=True)),
    },
    "4.4-phi-x6": {
        "seed": typeset(r"\phi_d", partial(_roll, cot_fixed=True)),
        "correct": typeset(r"\phi_d", _library_roll),
    },
    "4.5-speed-sign": versions("v_{d1}", _speed),
}
