"""Errata of the seed's exact linearization and point stabilization: §4.4-4.5, eq. (4.20)-(4.41).

Each entry's ``check`` evaluates the seed's printed version live next to the library's and reports
whether the seed's fails where the library's holds.  The dynamic-extension checks (§4.4) derive the
extended system's output derivatives symbolically and simulate the closed loop of
:class:`~nonholonomic.control.controllers.DynamicExtension`; the stabilization checks (§4.5) simulate
:class:`~nonholonomic.control.controllers.PowerFormStabilizer` on the power-form plant and compare with the
averaged dynamics

    seed law (4.39):  y1 ~ rho cos t,   z1' ~ +c1 rho z1 / 4,   z2' ~ +c2 rho z2 / 4,
    corrected law:    y1 ~ rho sin t,   z1' ~ -c1 rho z1 / 4,   z2' ~ -c2 rho z2 / 4,

obtained by replacing the fast states y by their periodic steady state for frozen z
(``y1' = -y1 + rho (cos t -+ sin t)``, ``y2 ~ c1 z1 (cos t + sin t) / 2``, so that
``u2 ~ c1 z1 (cos t - sin t) / 2``).

Confirmed correct (no entry): (4.20)-(4.21) (the form of a dynamic compensator); (4.22)-(4.25) (outputs
and the singular static decoupling matrix, rank 2); the rows of u2, u3 in (4.29); (4.28), (4.30), (4.31);
the reference signals of §4.4.3 (x_d2 = a omega cos omega t, u_d2 = -a omega^2 sin omega t); the other
rows of (4.32).
The seven-coordinate power form (4.37)-(4.38) is entry ``4.37-z3`` of :mod:`.chapter3_forms`.

Examples
--------
>>> from nonholonomic.book.errata import table
>>> [e.key for e in table("chapter4_stabilization")][:3]
['4.26-zeta-dot', '4.27-zeta1', '4.32-x2']
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp

from ...analysis.averaging import drift_over_one_period
from ...control.controllers.extension import (
    extended_system,
    output_derivatives,
    predicted_zeta1,
    zeta1_minimum,
)
from ...core.singularity import DEFAULT_EVENT_MARGIN
from . import CheckResult
from .checks import holds, identity, rank, residual, simulation

__all__ = ["seed_initialization"]


# ---------------------------------------------------------------------- §4.4: the dynamic extension
def _decoupling_matrix(printed: bool) -> sp.Matrix:
    """The matrix multiplying the inputs in the outputs' derivatives: z' with (4.26) as printed, else z''.

    As printed, "zeta1 = u1' = r1" (no dot) makes zeta1 the new input itself: u1 = r1, u4 = r4, no state is
    added and the outputs' first derivatives already contain the inputs through the static matrix (4.23).
    """
    from ...control.controllers import CHAINED_STATES

    _, (r1, u2, u3, r4), _ = extended_system()
    if not printed:
        return output_derivatives()[2].jacobian([r1, u2, u3, r4])
    x = CHAINED_STATES
    static_field = sp.Matrix([r1, u2, x[1] * r1, u3, x[3] * r1, r4])
    z = sp.Matrix([x[0], x[2], x[4], x[5]])
    return (z.jacobian(x) * static_field).jacobian([r1, u2, u3, r4])


def _z3_second_derivative(printed: bool) -> sp.Expr:
    """z3'' = x5'' as (4.27) prints it ("x4' u1 + x4 zeta1'") or with zeta1 for u1 (x4' = u3, zeta1' = r1)."""
    from ...control.controllers import CHAINED_STATES

    state, (r1, _, u3, _), _ = extended_system()
    u1 = sp.Symbol("u1", real=True)  # after the extension u1 is no input any more: it is the state zeta1
    return sp.expand(u3 * (u1 if printed else state[6]) + CHAINED_STATES[3] * r1)


@cache
def _closed_loop_outputs():
    """(z, z', z'', state) along the extended field (4.26) closed by the law's (u2, u3) and (r1, r4) = xi'."""
    from ...control.controllers import CHAINED_STATES, DynamicExtension

    state, inputs, field = extended_system()
    controller = DynamicExtension()
    u, xi_dot = controller.law()
    zeta1, zeta2 = controller.compensator_symbols
    law = dict(zip(inputs, (xi_dot[0], u[1], u[2], xi_dot[1])))
    closed = field.xreplace(law).xreplace({state[6]: zeta1, state[7]: zeta2})
    z = DynamicExtension.outputs()
    full_state = [*CHAINED_STATES, zeta1, zeta2]
    zddot = (z.jacobian(full_state) * closed).jacobian(full_state) * closed
    return z, z.jacobian(full_state) * closed, zddot, full_state


def _error_law_is_exact(kp, kv) -> bool:
    """e = z - z_d obeys e'' + kv e' + kp e = 0 identically along the closed loop (the exact linear loop)."""
    from ...control.controllers.base import SIGNALS

    z, zdot, zddot, _ = _closed_loop_outputs()
    zd, zd_dot, zd_ddot = ([SIGNALS[f"zd{i}{d}"] for i in range(1, 5)] for d in ("", "_dot", "_ddot"))
    residual = [
        sp.simplify(zddot[i] - zd_ddot[i] + kv[i] * (zdot[i] - zd_dot[i]) + kp[i] * (z[i] - zd[i]))
        for i in range(4)
    ]
    return all(r == 0 for r in residual)


def _closed_loop_polynomial(kp, kv) -> tuple[sp.Expr, list]:
    """prod (s^2 + kv_i s + kp_i) at the library's gains, and its roots with multiplicity."""
    from ...control.controllers import DynamicExtension

    s = sp.Symbol("s")
    values = {k: sp.nsimplify(v) for k, v in DynamicExtension().gain_values().items()}
    polynomial = sp.expand(sp.prod([s**2 + values[kv[i]] * s + values[kp[i]] for i in range(4)]))
    roots = sp.roots(sp.Poly(polynomial, s))
    return polynomial, [root for root, multiplicity in roots.items() for _ in range(multiplicity)]


def _check_443_poles() -> CheckResult:
    from ...control.controllers import DynamicExtension

    kp, kv = sp.symbols("kp1:5", real=True), sp.symbols("kv1:5", real=True)
    exact = _error_law_is_exact(kp, kv)
    polynomial, poles = _closed_loop_polynomial(kp, kv)
    states = len(_closed_loop_outputs()[3])
    try:
        DynamicExtension(poles=[-2.0] * 6)
        six_accepted = True
    except ValueError:
        six_accepted = False
    return CheckResult(
        exact and len(poles) == 6 and six_accepted,
        exact and len(poles) == states == 8 and set(poles) == {-2},
        f"e'' + kv e' + kp e = 0 holds identically: {exact}; closed-loop polynomial {sp.factor(polynomial)} "
        f"of degree {len(poles)} on {states} states; six poles accepted by the law: {six_accepted}",
    )


def seed_initialization(reference, parameters: dict | None = None, *, printed: bool) -> np.ndarray:
    """Plant and compensator state at t0 = 0 from seed eq. (4.32).

    Parameters
    ----------
    reference : FlatReference
        The reference (for example :func:`nonholonomic.control.trajectories.sinusoid`).
    parameters : dict, optional
        Values of the reference's parameters.
    printed : bool
        ``True``: (4.32) as printed, ``x2(t0) = y_d(t0) / x_d'(t0)``; ``False``: the corrected version,
        the library's start on the reference (``reference.chained_states(0)`` with
        ``DynamicExtension.initial_compensator``), ``x2(t0) = y_d'(t0) / x_d'(t0)``.

    Returns
    -------
    numpy.ndarray
        ``(x1, ..., x6, zeta1, zeta2)``.

    Examples
    --------
    >>> import numpy as np
    >>> from nonholonomic.control.trajectories import sinusoid
    >>> s0 = seed_initialization(sinusoid(), {"a": 1.0, "omega": np.pi}, printed=False)
    >>> s0.shape, round(float(s0[1]), 4)  # x2(0) = y_d'(0) / x_d'(0) = a omega
    ((8,), 3.1416)
    """
    from ...control.controllers import DynamicExtension
    from ...control.trajectories import SIGNAL_NAMES

    signals = reference.signals(0.0, parameters=parameters)
    compensator = DynamicExtension().initial_compensator(signals)
    if not printed:  # the library: on the reference
        return np.concatenate([reference.chained_states(0.0, parameters=parameters)[0], compensator])
    s = dict(zip(SIGNAL_NAMES, signals))
    x = (s["zd1"], s["zd2"] / s["zd1_dot"], s["zd2"], s["zd3_dot"] / s["zd1_dot"], s["zd3"], s["zd4"])
    return np.concatenate([x, compensator])


def _tracking_run(printed: bool):
    """The dynamic extension on the sinusoid (a = 1, omega = pi) for 3 s, started from (4.32)."""
    from ...control.controllers import DynamicExtension
    from ...control.trajectories import sinusoid
    from ...sim.closed_loop import simulate_closed_loop

    reference, parameters = sinusoid(), {"a": 1.0, "omega": np.pi}
    s0 = seed_initialization(reference, parameters, printed=printed)
    return simulate_closed_loop(
        DynamicExtension(),
        "chained",
        s0[:6],
        3.0,
        reference=reference,
        reference_parameters=parameters,
        initial_compensator=s0[6:],
        timepts=np.linspace(0, 3, 61),
    )


def _check_432_global() -> CheckResult:
    from ..scenarios import scenario_b

    far = scenario_b(offset=(2.0, 0.0, 4.0, 0.0, 4.0, 0.0), t_final=10.0).run(
        "chained", timepts=np.linspace(0, 10, 201)
    )
    near = scenario_b(offset=(1.3, 0.0, 2.6, 0.0, 2.6, 0.0), t_final=10.0).run(
        "chained", timepts=np.linspace(0, 10, 201)
    )
    predicted_min, _ = zeta1_minimum(2.0, 0.0, 4.0, 4.0, 2.0)
    times = np.linspace(0.0, 0.5, 5001)
    crossing = float(times[np.argmax(predicted_zeta1(times, 2.0, 0.0, 4.0, 4.0) <= DEFAULT_EVENT_MARGIN)])
    threshold = np.e / 2  # poles at -2, zeta1(0) = x_d1' : min zeta1 = 1 - 2 d / e
    far_converges = far.completed and holds(np.linalg.norm(far.chained_error[-1]), "significant")
    near_converges = near.completed and holds(np.linalg.norm(near.chained_error[-1]), "significant")
    stopped = far.status == "singular" and "zeta1" in far.message and abs(far.time[-1] - crossing) < 2e-4
    return CheckResult(
        far_converges and near_converges,
        stopped and near_converges and predicted_min < 0 < 1.3 < threshold < 2.0,
        f"x1 offset 2 (> e/2 = {threshold:.4f}): {far.message}; the linear error law predicts min zeta1 = "
        f"{predicted_min:.3f}, zeta1 = {DEFAULT_EVENT_MARGIN:g} at t = {crossing:.4f} s; "
        f"x1 offset 1.3: {near.message}, final "
        f"|e| = {np.linalg.norm(near.chained_error[-1]):.2g}",
    )


# ---------------------------------------------------------------------- §4.5: time-varying stabilization
def _check_439_phase() -> CheckResult:
    z0 = (0.05, 0.04)
    lines, shrinks, agree = [], {}, {}
    for variant in ("seed", "corrected"):
        measured, predicted = drift_over_one_period(z0, variant)
        shrinks[variant] = bool(np.dot(measured, z0) < 0)
        agree[variant] = bool(np.allclose(measured, predicted, rtol=0.05))
        lines.append(
            f"{variant}: z' = {np.array2string(measured, precision=3)} (averaged "
            f"{np.array2string(predicted, precision=3)})"
        )
    return CheckResult(
        shrinks["seed"],
        shrinks["corrected"] and agree["seed"] and agree["corrected"],
        f"mean rate of z over one period from z = {z0} on the periodic orbit; " + "; ".join(lines),
    )


def _escape_time(variant: str, bound: float) -> tuple[str, float]:
    from ..scenarios import scenario_c

    run = scenario_c(variant=variant, saturation=None, t_final=10.0).run(
        "power", timepts=np.linspace(0, 10, 101), divergence_bound=bound
    )
    return run.status, float(run.time[-1])


def _check_439_global() -> CheckResult:
    from ...control.controllers import PowerFormStabilizer
    from ...sim.closed_loop import simulate_closed_loop

    escapes = {}
    for variant in ("seed", "corrected"):
        (status3, t3), (status9, t9) = _escape_time(variant, 1e3), _escape_time(variant, 1e9)
        escapes[variant] = (status3 == status9 == "diverged", t3, t9)
    small = 0.05 * np.array([-5.0, -2.0, -7.0, -5.0, 1.0, 1.0])
    periods = 2 * np.pi * np.arange(65)  # sampled once per period: the oscillation at frequency 1 drops out
    run = simulate_closed_loop(
        PowerFormStabilizer(variant="corrected"), "power", small, periods[-1], timepts=periods
    )
    z = np.linalg.norm(run.states[:, 4:6], axis=1)
    local = run.completed and bool(np.all(np.diff(z[3:]) < 0))
    finite_time = all(ok and t9 - t3 < 0.05 for ok, t3, t9 in escapes.values())
    return CheckResult(
        not any(ok for ok, _, _ in escapes.values()),
        finite_time and local,
        "from the §4.5.4 state, |state| = 1e3 and 1e9 reached at t = "
        + ", ".join(f"{t3:.4f} and {t9:.4f} s ({v})" for v, (_, t3, t9) in escapes.items())
        + f"; corrected law from 0.05 x that state, once per period: |z| {z[3]:.4f} (t = 6 pi) -> "
        f"{z[-1]:.4f} (t = 128 pi), decreasing: {local}",
    )


def _check_440_sigma() -> CheckResult:
    from ...control.controllers import smooth_saturation

    delta, eps, h = 0.26, 0.001, 1e-7
    # The seed's "linear on (-delta, delta)" and "|sigma| <= delta" leave only the clip function:
    clip = lambda s: np.clip(s, -delta, delta)  # noqa: E731
    left = (clip(delta) - clip(delta - h)) / h
    right = (clip(delta + h) - clip(delta)) / h
    seed_smooth = holds(abs(left - right), "significant")
    r = sp.Symbol("r", positive=True)
    g = r / (1 + r**4) ** sp.Rational(1, 4)
    series = sp.series(g, r, 0, 5).removeO()  # r + O(r^5): the identity to fourth order at the junction
    s = np.linspace(-50, 50, 200001)
    sigma = smooth_saturation(s, eps, delta)
    inner = np.abs(s) <= eps
    correct = (
        series == r
        and bool(np.all(sigma[inner] == s[inner]))
        and bool(np.all(np.abs(sigma) < delta))
        and bool(np.all(np.diff(sigma) >= 0))
    )
    return CheckResult(
        bool(seed_smooth),
        bool(correct),
        f"identity on [-delta, delta] and bounded by delta: one-sided slopes at delta {left:.3g} and "
        f"{right:.3g} (not even C^1); library sigma (eps = {eps}, delta = {delta}): g(r) = {series} + "
        f"O(r^5), identity on "
        "[-eps, eps], |sigma| < delta, non-decreasing on [-50, 50]",
    )


def _check_454_levels() -> CheckResult:
    from ...control.controllers import Saturation

    def valid(**levels) -> bool:
        try:
            Saturation(**levels)
        except ValueError:
            return False
        return True

    # delta = 0.001 as the bound of the three saturations, 0.26, 0.5, 0.1 as their linear zones (eps < delta
    # fails), or delta = 0.001 as bound and linear zone at once (see 4.40-sigma)
    as_bound = any(valid(rho=0.001, z1=0.001, z2=0.001, eps=e) for e in (0.26, 0.5, 0.1))
    as_both = valid(rho=0.001, z1=0.001, z2=0.001, eps=0.001)
    library = valid(rho=0.26, z1=0.5, z2=0.1, eps=0.001)
    return CheckResult(
        as_bound or as_both,
        library,
        f"delta = 0.001 as the bound, 0.26/0.5/0.1 as linear zones: admissible {as_bound}; 0.001 as bound "
        f"and zone: {as_both}; bounds 0.26/0.5/0.1 with linear zone eps = 0.001: {library}",
    )


def _check_441() -> CheckResult:
    from ...control.controllers import PowerFormStabilizer
    from ...sim.closed_loop import closed_loop
    from ..scenarios import SEED_SATURATION

    controller = PowerFormStabilizer(variant="corrected", saturation=SEED_SATURATION)
    loop = closed_loop(controller, "power")
    rng = np.random.default_rng(441)
    states = rng.uniform(-2, 2, (16, 6))
    t = rng.uniform(0, 10, 16)
    gains = np.array([controller.gain_values()[s] for s in loop.gain_symbols])
    args = loop.arguments(t, states, np.zeros(22), gains)
    rates, u = loop.derivative(args), loop.inputs(args)
    gap = residual(rates[:, 4:6], states[:, [0]] * u[:, 1:3])
    printed_equations = 4  # y1' ... y4' only
    return CheckResult(
        printed_equations == loop.n,
        loop.n == 6 and holds(gap),
        f"(4.41) lists {printed_equations} equations; the closed loop has {loop.n} states and its z-rates "
        f"equal y1 (u2, u3) (max gap {gap:.1g} at 16 random states)",
    )


# ---------------------------------------------------------------------- the checks, by name
#: The checks that ``data/chapter4_stabilization.json`` names (:func:`~nonholonomic.book.errata.table` joins
#: them).
CHECKS = {
    "rank_426_zeta_dot": rank(
        lambda: _decoupling_matrix(True),
        lambda: _decoupling_matrix(False),
        "the decoupling matrix: of z' with zeta1 = r1 (no integrator), of z'' with zeta1' = r1 (det zeta1^2)",
    ),
    "identity_427_zeta1": identity(
        lambda: _z3_second_derivative(True),
        lambda: _z3_second_derivative(False),
        lambda: output_derivatives()[2][2],
        "z3'' along the extended system",
    ),
    "simulation_432_x2": simulation(
        lambda: _tracking_run(True),
        lambda: _tracking_run(False),
        lambda run: residual(run.chained_error, 0.0),
        "DE from (4.32) on the sinusoid (a = 1, omega = pi), 3 s: max |x - x_d| (x2(0) = y_d(0)/x_d'(0) "
        "printed, y_d'(0)/x_d'(0) corrected)",
    ),
    "check_432_global": _check_432_global,
    "check_443_poles": _check_443_poles,
    "check_439_phase": _check_439_phase,
    "check_439_global": _check_439_global,
    "check_440_sigma": _check_440_sigma,
    "check_441": _check_441,
    "check_454_levels": _check_454_levels,
}
