"""Errata of the seed's reference trajectories and approximate-linearization tracker: §4.2-§4.3.1.

Each entry's ``check`` evaluates the seed's printed formula live next to the library's and reports
whether the seed's fails where the correct one holds.  The truths are independent of the library's
inverse maps: the forward chained map (3.23) for the roll angle, the vehicle's kinematics
``p' = R e_1 v`` for the speed, and a Jacobian of the nonlinear error equations (4.13) taken here
with sympy for the closed-loop matrix.

Confirmed correct (no entry): (4.2)-(4.3); in (4.4) ``x_d, y_d, z_d, psi_d, theta_d``; in (4.5)
``v_d1 = u_d1/(cos psi_d cos theta_d)`` and the formulas for ``v_d2, v_d3, v_d4`` (which carry the
corrections of the chapter-3 errata ``3.25-*``); all nine entries of (4.6); (4.7)-(4.10); (4.13);
(4.14); the rank condition (4.15) for ``u_d1 != 0``; the law (4.17) and the reason for dividing
``k3, k5`` by ``u_d1``; the gains of §4.3.1 for six poles at -2.

Examples
--------
>>> from nonholonomic.book.errata import chapter4_tracking
>>> chapter4_tracking.KEYS[:3]
('4.1-source', '4.4-phi-cot', '4.4-phi-x6')
>>> all(e.check().passed for e in chapter4_tracking.ENTRIES)
True
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp

from . import CheckResult, Erratum
from .checks import DIFFERENCED, EXACT, verdict

__all__ = ["ENTRIES", "KEYS", "seed_closed_loop_matrix", "seed_phi", "seed_speed"]

_SAMPLES = 24
_HOLD = EXACT  # closed forms, no differencing (see nonholonomic.book.errata.checks)


# ---------------------------------------------------------------------- shared machinery
@cache
def _transform():
    from ...forms import auv_chained

    return auv_chained()


@cache
def _forward_map():
    """x = Phi(q) of seed eq. (3.23), compiled without the domain guard (for the seed's angles)."""
    from ...core.numeric import compile_matrix

    T = _transform()
    return compile_matrix(T.map, T.states)


def _reference_points(*, with_roll: bool) -> np.ndarray:
    """Random chained reference states x_d with |x_d2|, |x_d4| in [0.2, 2] (so theta_d, psi_d != 0)."""
    rng = np.random.default_rng(4404 if with_roll else 4400)
    x = rng.uniform(-3.0, 3.0, (_SAMPLES, 6))
    for k in (1, 3):
        x[:, k] = rng.choice([-1.0, 1.0], _SAMPLES) * rng.uniform(0.2, 2.0, _SAMPLES)
    x[:, 5] = rng.choice([-1.0, 1.0], _SAMPLES) * rng.uniform(0.2, 1.5, _SAMPLES) if with_roll else 0.0
    return x


def _seed_angles(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """psi_d and theta_d as (4.4) prints them (both correct)."""
    psi = np.arctan(x[:, 1])
    theta = -np.arctan(x[:, 3] * np.cos(psi))
    return theta, psi


def seed_phi(theta, psi, *, cot_fixed: bool = False):
    """The seed's roll (4.4): ``acot(cot theta / sin psi + tan psi / sin theta)``.

    With ``cot_fixed`` the second term reads ``cot psi / sin theta`` (the typo corrected).  ``acot`` is
    taken on its principal branch (-pi/2, pi/2], as ``arctan(1/c)``.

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
    second = (1 / np.tan(psi) if cot_fixed else np.tan(psi)) / np.sin(theta)
    return np.arctan(1.0 / (1 / np.tan(theta) / np.sin(psi) + second))


def seed_speed(xdot, ydot, zdot):
    """The seed's first expression for the reference speed (4.5): ``sqrt(xdot^2 + ydot^2 + zdot^2)``."""
    return np.sqrt(np.asarray(xdot) ** 2 + np.asarray(ydot) ** 2 + np.asarray(zdot) ** 2)


def _x6_residual(x: np.ndarray, phi: np.ndarray) -> float:
    """max |x6(q) - x_d6| with q built from (4.4) and the given roll (the forward map decides)."""
    theta, psi = _seed_angles(x)
    q = np.column_stack([x[:, 0], x[:, 2], x[:, 4], phi, theta, psi])
    chained = _forward_map()(q)[..., 0]
    return float(np.max(np.abs(chained - x)))


def _library_phi(x: np.ndarray) -> np.ndarray:
    return _transform().from_chained(x)[:, 3]


def _verdict(seed: float, correct: float, what: str, extra: str = "") -> CheckResult:
    result = verdict(seed, correct, what, count=_SAMPLES, tolerance=_HOLD)
    return CheckResult(result.seed_holds, result.correct_holds, result.detail + extra)


# ---------------------------------------------------------------------- (4.1)
def _check_41_source() -> CheckResult:
    from ...control.trajectories import sinusoid
    from ...forms import chained_form

    T = _transform()
    ref = sinusoid(a=1.0, omega=np.pi)
    t = np.linspace(0.05, 2.0, _SAMPLES)
    h = 1e-5
    rates = (ref.chained_states(t + h) - ref.chained_states(t - h)) / (2 * h)
    x, u = ref.chained_states(t), ref.chained_inputs(t)
    chained = chained_form((2, 2, 1))
    cited = sp.Matrix.hstack(T.f1, *T.system.fields[1:])  # the basis f1..f4 of (3.20)-(3.21), on q
    from ...core.numeric import compile_matrix

    cited_rhs = np.einsum("nij,nj->ni", compile_matrix(cited, T.states)(x), u)
    seed = float(np.max(np.abs(rates - cited_rhs)))
    correct = float(np.max(np.abs(rates - chained.rhs(x, u))))
    return CheckResult(
        seed_holds=seed < DIFFERENCED,
        correct_holds=correct < DIFFERENCED,
        detail=f"max |x_d' - F(x_d) u_d| along the sinusoid (4.7): fields f1..f4 of (3.20) {seed:.3g}, "
        f"chained form (3.24) {correct:.3g} (central differences, h = 1e-5)",
    )


# ---------------------------------------------------------------------- (4.4)
def _check_44_cot() -> CheckResult:
    x = _reference_points(with_roll=False)
    theta, psi = _seed_angles(x)
    seed = _x6_residual(x, seed_phi(theta, psi))
    fixed = _x6_residual(x, seed_phi(theta, psi, cot_fixed=True))
    library = _x6_residual(x, _library_phi(x))
    return _verdict(
        seed, max(fixed, library), "Phi(q_d) - x_d", f" (x_d6 = 0; cot psi in place of tan psi: {fixed:.3g})"
    )


def _check_44_x6() -> CheckResult:
    x = _reference_points(with_roll=True)
    theta, psi = _seed_angles(x)
    seed = _x6_residual(x, seed_phi(theta, psi, cot_fixed=True))
    library = _x6_residual(x, _library_phi(x))
    return _verdict(seed, library, "Phi(q_d) - x_d", " (x_d6 != 0; seed's roll with the cot typo fixed)")


# ---------------------------------------------------------------------- (4.5)
def _check_45_speed() -> CheckResult:
    T = _transform()
    rng = np.random.default_rng(4500)
    x = _reference_points(with_roll=True)
    u = rng.uniform(-2.0, 2.0, (_SAMPLES, 4))
    u[:, 0] = np.where(np.arange(_SAMPLES) % 2 == 0, -1.0, 1.0) * rng.uniform(0.2, 2.0, _SAMPLES)
    q = T.from_chained(x)
    pdot = np.column_stack([u[:, 0], x[:, 1] * u[:, 0], x[:, 3] * u[:, 0]])  # x' = u1, y' = x2 u1, z' = x4 u1
    R = _rotations(q)
    seed_v = seed_speed(*pdot.T)
    library_v = T.inputs_from_chained(q, u)[:, 0]
    seed = float(np.max(np.abs(R[:, :, 0] * seed_v[:, None] - pdot)))
    correct = float(np.max(np.abs(R[:, :, 0] * library_v[:, None] - pdot)))
    backwards = int(np.sum(u[:, 0] < 0))
    return _verdict(seed, correct, "R e1 v_d1 - p_d'", f" ({backwards} of them with x_d' = u_d1 < 0)")


def _rotations(q: np.ndarray) -> np.ndarray:
    from ...core.numeric import compile_matrix

    T = _transform()
    return compile_matrix(T.rotation, T.states)(q)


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


@cache
def _closed_loop_matrices():
    """(seed's printed A_cl, Jacobian of the nonlinear closed-loop error dynamics at e = 0), compiled."""
    from ...control.controllers.base import SIGNALS
    from ...core.numeric import compile_matrix

    k = _gains_symbols()
    k1, k2, k3, k4, k5, k6 = k
    ud1, xd2, xd4 = SIGNALS["ud1"], SIGNALS["xd2"], SIGNALS["xd4"]
    seed = seed_closed_loop_matrix()
    # nonlinear error equations (4.13) with u = u_d + u_e and u_e of (4.17), linearized here
    e = sp.Matrix(sp.symbols("e1:7", real=True))
    ue = sp.Matrix([-k1 * e[0], -k2 * e[1] - k3 / ud1 * e[2], -k4 * e[3] - k5 / ud1 * e[4], -k6 * e[5]])
    u1 = ud1 + ue[0]
    x2, x4 = xd2 + e[1], xd4 + e[3]
    edot = sp.Matrix([ue[0], ue[1], x2 * u1 - xd2 * ud1, ue[2], x4 * u1 - xd4 * ud1, ue[3]])
    truth = edot.jacobian(e).xreplace(dict.fromkeys(e, 0))
    symbols = (ud1, xd2, xd4, *k)
    return compile_matrix(seed, symbols), compile_matrix(truth, symbols)


def _check_419_signs() -> CheckResult:
    from ...control.controllers import ApproximateLinearization

    rng = np.random.default_rng(4190)
    seed_M, true_M = _closed_loop_matrices()
    worst_seed = worst_true = 0.0
    largest_seed_real = -np.inf
    cases = [
        ApproximateLinearization(gains=[2, 4, 4, 4, 4, 2]),
        ApproximateLinearization(poles=[-1.0, -0.8, -2.5, -1.5 + 1j, -1.5 - 1j, -3.0]),
    ]
    for ctrl in cases:
        target = np.poly(ctrl.poles).real
        for _ in range(_SAMPLES // 2):
            ud1 = rng.choice([-1.0, 1.0]) * rng.uniform(0.3, 3.0)
            args = np.array([ud1, *rng.uniform(-3.0, 3.0, 2), *ctrl.gains])
            Ms, Mt = seed_M(args), true_M(args)
            worst_seed = max(worst_seed, float(np.max(np.abs(np.poly(Ms) - target))))
            worst_true = max(worst_true, float(np.max(np.abs(np.poly(Mt) - target))))
            largest_seed_real = max(largest_seed_real, float(np.max(np.linalg.eigvals(Ms).real)))
    return CheckResult(
        worst_seed < EXACT,
        worst_true < EXACT,
        f"max |char. poly coefficients - prod(s - p_i)| at {_SAMPLES} random (u_d1, x_d2, x_d4), two gain "
        f"sets: seed's (4.19) {worst_seed:.3g} (largest eigenvalue real part {largest_seed_real:.3g}), "
        f"Jacobian of (4.13) under (4.17) {worst_true:.3g}",
    )


# ---------------------------------------------------------------------- §4.3.1
_SEED_431_INITIAL = (1.0, np.pi, 2.0, 0.0, 3.0, 0.0)  # "x_d(0)" as printed, with a = 1, omega = pi


def _check_431_initial() -> CheckResult:
    from ...control.trajectories import sinusoid
    from ..scenarios import scenario_a

    reference_start = sinusoid(a=1.0, omega=np.pi).chained_states(0.0)[0]
    printed = np.array(_SEED_431_INITIAL)
    seed_holds = bool(np.allclose(reference_start, printed))
    plant_start = np.asarray(scenario_a().initial_state)
    eq_410 = np.array([0.0, np.pi, 0.0, 0.0, 1.0, 0.0])
    correct = bool(np.allclose(plant_start, printed) and np.allclose(reference_start, eq_410))
    return CheckResult(
        seed_holds,
        correct,
        f"the reference (4.7) starts at x_d(0) = {np.round(reference_start, 4).tolist()} = (4.10); "
        f"the printed values {np.round(printed, 4).tolist()} differ from it by "
        f"{np.round(printed - reference_start, 4).tolist()} and are scenario A's plant initial state",
    )


# ---------------------------------------------------------------------- the entries
ENTRIES: tuple[Erratum, ...] = (
    Erratum(
        key="4.1-source",
        equation="(4.1)",
        seed=r"From (3.20) we have $\dot x_{d1} = u_{d1}, \dots, \dot x_{d6} = u_{d4}$",
        correct=r"From the chained form (3.24)",
        severity="typo",
        explanation="(3.20) is the normal form of the basis f1..f4 of the AUV's distribution, in the "
        "vehicle's coordinates; the reference equations (4.1) are the chained form (3.24) along (x_d, u_d).",
        check=_check_41_source,
        how_checked="The reference's rates (central differences) compared with F(x_d) u_d for the "
        "chained fields of (3.24) and for the fields f1..f4 of (3.20)-(3.21).",
    ),
    Erratum(
        key="4.4-phi-cot",
        equation="(4.4)",
        seed=r"$\phi_d = \cot^{-1}\left(\frac{\cot\theta_d}{\sin\psi_d} + "
        r"\frac{\tan\psi_d}{\sin\theta_d}\right)$",
        correct=r"(for $x_{d6} = 0$) $\phi_d = \cot^{-1}\left(\frac{\cot\theta_d}{\sin\psi_d} + "
        r"\frac{\cot\psi_d}{\sin\theta_d}\right) = \tan^{-1}\frac{\sin\theta_d\sin\psi_d}{\cos\theta_d + "
        r"\cos\psi_d} = 2\tan^{-1}\left(\tan\frac{\theta_d}{2}\tan\frac{\psi_d}{2}\right)$",
        severity="wrong maths",
        explanation="x6 = 0 means r32 = r23, i.e. sin(phi)(cos theta + cos psi) = cos(phi) sin theta "
        "sin psi, so cot(phi) = cot(theta)/sin(psi) + cot(psi)/sin(theta): the seed has tan(psi) for "
        "cot(psi). Either form is 0/0-singular where theta_d = 0 or psi_d = 0 (at every time of the planar "
        "sinusoid (4.7), where the limit is phi_d = 0); the half-angle form is regular on the whole domain.",
        check=_check_44_cot,
        how_checked="q_d is built from (4.4) with each roll and mapped forward by (3.23): x6 must vanish "
        "(the references have x_d6 = 0).",
    ),
    Erratum(
        key="4.4-phi-x6",
        equation="(4.4)",
        seed=r"$\phi_d$ depends on $\theta_d, \psi_d$ only",
        correct=r"$\phi_d = 2\tan^{-1}\left(\tan\frac{\theta_d}{2}\tan\frac{\psi_d}{2}\right)"
        r" + 2\tan^{-1} x_{d6}$",
        severity="incomplete",
        explanation="The roll must reproduce the flat output x_d6 = (r32 - r23)/(1 + trace R) = "
        "tan((phi - alpha)/2); the seed's formula (even with its cot typo fixed) is the special case "
        "x_d6 = 0.",
        check=_check_44_x6,
        how_checked="For references with x_d6 != 0, q_d is built from (4.4) (cot typo fixed) and from the "
        "library's inverse and mapped forward by (3.23); x6 must equal x_d6.",
    ),
    Erratum(
        key="4.5-speed-sign",
        equation="(4.5)",
        seed=r"$v_{d1} = \sqrt{\dot x_d^2 + \dot y_d^2 + \dot z_d^2} = u_{d1}/(\cos\psi_d\cos\theta_d)$",
        correct=r"$v_{d1} = u_{d1}/(\cos\psi_d\cos\theta_d) = \operatorname{sign}(\dot x_d)"
        r"\sqrt{\dot x_d^2 + \dot y_d^2 + \dot z_d^2}$",
        severity="incomplete",
        explanation="On the chart's domain r11 = cos psi cos theta > 0, so v has the sign of x_d' = u_d1; "
        "the square root gives |v| and is the speed only for references with x_d' > 0. (The seed also writes "
        "v(d_1), u d_1 for v_d1, u_d1.)",
        check=_check_45_speed,
        how_checked="The vehicle's kinematics p' = R e1 v evaluated with each v_d1 against the reference's "
        "(x', y', z') = (u1, x2 u1, x4 u1), at reference points moving forwards and backwards.",
    ),
    Erratum(
        key="4.18-label",
        equation="(4.18)",
        seed=r"$u_{e4} = \begin{bmatrix} k_1 & 0 & \cdots \\ \vdots \end{bmatrix}$ ($4\times 6$)",
        correct=r"$K = \begin{bmatrix} k_1 & 0 & \cdots \\ \vdots \end{bmatrix}$, $u_e = -K x_e$",
        severity="typo",
        explanation="The left-hand side of the gain matrix is mislabelled u_e4 (a scalar).",
        check=_check_418_label,
        how_checked="Shape of the printed matrix, and -K x_e compared symbolically with (4.17) and with the "
        "library's gain matrix.",
    ),
    Erratum(
        key="4.19-signs",
        equation="(4.19)",
        seed=r"$A_{cl}$ with $+k_1$, $+x_{d2}k_1$, $+x_{d4}k_1$, $+k_6$",
        correct=r"$A_{cl} = A - BK$ with $-k_1$, $-x_{d2}k_1$, $-x_{d4}k_1$, $-k_6$; "
        r"$\det(sI - A_{cl}) = (s + k_1)(s^2 + k_2 s + k_3)(s^2 + k_4 s + k_5)(s + k_6)$",
        severity="wrong maths",
        explanation="B K has first column (k1, 0, x_d2 k1, 0, x_d4 k1, 0) and (6, 6) entry k6, which A - B K "
        "subtracts. The printed matrix has the eigenvalues +k1 and +k6: unstable for every admissible gain, "
        "contradicting the seed's own claim of constant eigenvalues with negative real parts.",
        check=_check_419_signs,
        how_checked="Characteristic polynomials at random (u_d1, x_d2, x_d4) for the seed's gains and for "
        "distinct poles: the printed matrix versus the Jacobian of (4.13) under (4.17), taken with sympy.",
    ),
    Erratum(
        key="4.3.1-initial",
        equation="§4.3.1",
        seed=r"$x_{d1}(0) = 1,\ x_{d2}(0) = a\omega,\ x_{d3}(0) = 2,\ x_{d4}(0) = 0,\ x_{d5}(0) = 3,\ "
        r"x_{d6}(0) = 0$",
        correct=r"$x(0) = (1, a\omega, 2, 0, 3, 0)$ is the plant's initial state; the reference starts at "
        r"(4.10), $x_d(0) = (0, a\omega, 0, 0, 1, 0)$",
        severity="typo",
        explanation="The values are labelled x_d(0), but the reference (4.7) is pinned by its flat outputs "
        "(x_d1(0) = 0, x_d3(0) = 0, x_d5 = 1); a plant started on the reference would show no tracking "
        "error, whereas figures 4.1-4.12 show a transient. The library's scenario A starts the plant there.",
        check=_check_431_initial,
        how_checked="The printed values compared with the reference (4.7) at t = 0 and with scenario A's "
        "plant initial state.",
    ),
)

KEYS: tuple[str, ...] = tuple(e.key for e in ENTRIES)

