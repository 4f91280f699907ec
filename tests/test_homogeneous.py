"""Exponential point stabilization: the dilation, the homogeneous norm, the homogeneous law and the
discontinuous sigma-process law (lib/nonholonomic/control/controllers/homogeneous.py, discontinuous.py)."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic.analysis.diagnostics import fit_decay
from nonholonomic.book.scenarios import scenario_c, scenario_d
from nonholonomic.control.controllers import (
    HomogeneousStabilizer,
    PowerFormStabilizer,
    SigmaProcessStabilizer,
)
from nonholonomic.control.controllers.homogeneous import (
    CHAINED_DILATION,
    CHAINED_NORM,
    POWER_DILATION,
    POWER_NORM,
    Dilation,
    HomogeneousNorm,
    homogeneous_degree,
)
from nonholonomic.core.errors import ArgumentError, SingularConfigurationError
from nonholonomic.forms import chained_to_power
from nonholonomic.sim.closed_loop import closed_loop, simulate_closed_loop

coordinate = st.floats(-10, 10, allow_nan=False)
states6 = st.lists(coordinate, min_size=6, max_size=6).map(np.array)
scales = st.floats(0.05, 20.0)
POWER = chained_to_power((2, 2, 1))


# ----------------------------------------------------------------------------- dilation and norm
@given(states6, scales, scales)
def test_dilations_compose_and_invert(s, a, b):
    for d in (POWER_DILATION, CHAINED_DILATION):
        assert np.allclose(d(d(s, a), b), d(s, a * b), rtol=1e-12, atol=1e-12)
        assert np.allclose(d(d(s, a), 1 / a), s, rtol=1e-12, atol=1e-12)
        assert np.array_equal(d(s, 1.0), s)


@given(states6, scales)
def test_the_power_chained_change_commutes_with_the_dilation(x, lam):
    """x3 = y1 y2 - z1 and x5 = y1 y3 - z2 have degree 2: the two dilations are one."""
    lhs = POWER.to_power(CHAINED_DILATION(x, lam))
    rhs = POWER_DILATION(POWER.to_power(x), lam)
    assert np.allclose(lhs, rhs, rtol=1e-10, atol=1e-9)


@given(states6, scales)
def test_rho_is_positive_definite_and_homogeneous_of_degree_one(s, lam):
    for d, rho in ((POWER_DILATION, POWER_NORM), (CHAINED_DILATION, CHAINED_NORM)):
        value = float(rho(s))
        assert (value > 0) == bool(np.any(s != 0))
        assert float(rho(d(s, lam))) == pytest.approx(lam * value, rel=1e-12, abs=1e-300)
        # the numeric norm is the symbolic one
        symbols = sp.symbols("s0:6", real=True)
        exact = float(rho.expression(symbols).subs(dict(zip(symbols, s))))
        assert value == pytest.approx(exact, rel=1e-12, abs=1e-300)


def test_rho_is_zero_only_at_the_origin_and_does_not_underflow():
    assert float(POWER_NORM(np.zeros(6))) == 0.0
    tiny = np.array([1e-120, 0.0, 0.0, 0.0, 0.0, 1e-240])  # fourth powers underflow to zero
    assert float(POWER_NORM(tiny)) == pytest.approx(2**0.25 * 1e-120, rel=1e-12)
    # a weight-1 entry so small that its square underflows, beside zero weight-2 entries (found by hypothesis)
    subnormal = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 3.07e-306])
    assert float(CHAINED_NORM(subnormal)) == pytest.approx(3.07e-306, rel=1e-12)
    assert float(POWER_NORM(subnormal)) == pytest.approx(3.07e-306**0.5, rel=1e-12)
    huge = np.array([1e300, 0.0, 0.0, 0.0, 0.0, 1e300])  # fourth powers would overflow
    assert float(POWER_NORM(huge)) == pytest.approx(1e300, rel=1e-12)
    rows = np.vstack([np.ones(6), 2 * np.ones(6), np.zeros(6)])
    assert POWER_NORM(rows).shape == (3,)


def test_rho_is_equivalent_to_the_euclidean_norm_only_in_the_homogeneous_sense():
    """On the unit rho-sphere the Euclidean norm is bounded above and below (equivalence of norms)."""
    rng = np.random.default_rng(3)
    s = rng.normal(size=(2000, 6))
    on_sphere = POWER_DILATION(s[0], 1.0)
    lam = 1.0 / POWER_NORM(s)
    unit = s * lam[:, None] ** np.array(POWER_DILATION.weights, dtype=float)
    assert np.allclose(POWER_NORM(unit), 1.0)
    e = np.linalg.norm(unit, axis=1)
    assert 0.4 < e.min() and e.max() < 2.5 and on_sphere.shape == (6,)


def test_bad_dilations_and_norms_are_refused():
    with pytest.raises(ArgumentError, match="weights"):
        Dilation((1, -2))
    with pytest.raises(ArgumentError, match="weights"):
        Dilation(())
    with pytest.raises(ArgumentError, match="scale"):
        POWER_DILATION(np.ones(6), -1.0)
    with pytest.raises(ArgumentError, match="entries"):
        POWER_DILATION(np.ones(5), 2.0)
    with pytest.raises(ArgumentError, match="multiple of 4"):
        HomogeneousNorm(POWER_DILATION, p=6)
    with pytest.raises(ArgumentError):
        POWER_NORM(np.ones(4))
    with pytest.raises(ArgumentError, match="one per weight"):
        POWER_NORM.expression(sp.symbols("a b", real=True))
    with pytest.raises(ArgumentError, match="nonzero"):
        homogeneous_degree(sp.Integer(0), sp.symbols("s0:6", real=True), POWER_DILATION)


# ----------------------------------------------------------------------------- homogeneity of the loop
def _power_closed_loop(controller):
    u, s = controller.power_law(floor=False)
    y1 = s[0]
    return sp.Matrix([*u, y1 * u[1], y1 * u[2]]), s


def test_the_homogeneous_closed_loop_has_degree_zero_symbolically():
    """Each component f_i of the power-form closed loop is homogeneous of degree r_i."""
    f, s = _power_closed_loop(HomogeneousStabilizer())
    degrees = [homogeneous_degree(fi, s, POWER_DILATION) for fi in f]
    assert degrees == list(POWER_DILATION.weights)
    assert homogeneous_degree(POWER_NORM.expression(s), s, POWER_DILATION) == 1
    assert homogeneous_degree(s[0] + s[4], s, POWER_DILATION) is None  # mixed degrees are detected
    # the guarded law (rho floored) is what is compiled; away from the floor it is the same law
    guarded, _ = HomogeneousStabilizer().power_law(floor=True)
    unguarded, _ = HomogeneousStabilizer().power_law(floor=False)
    point = {**dict(zip(s, (0.3, -1.0, 2.0, 0.5, 1.5, -0.7))), **HomogeneousStabilizer().gain_values()}
    point[HomogeneousStabilizer().time] = 0.4
    for g, e in zip(guarded, unguarded):
        assert float(g.subs(point)) == pytest.approx(float(e.subs(point)), rel=1e-14)


def test_the_smooth_law_is_not_homogeneous_of_degree_zero():
    """The seed's smooth law (4.39) has rho = |z|^2 + y4^2: its u1 mixes degrees (why it is algebraic)."""
    u, _ = PowerFormStabilizer(variant="corrected").law()
    p = nh.controllers.time_varying.power_coordinates()
    x = nh.controllers.CHAINED_STATES
    assert homogeneous_degree(u[0], x, CHAINED_DILATION) is None
    assert homogeneous_degree(p[4], x, CHAINED_DILATION) == 2


@pytest.mark.parametrize("plant, dilation", [("power", POWER_DILATION), ("chained", CHAINED_DILATION)])
def test_the_compiled_closed_loop_scales_under_the_dilation(plant, dilation):
    """f(t, delta_lambda s) = delta_lambda f(t, s) at random states, times and scales (numerically)."""
    controller = HomogeneousStabilizer(k=0.7, a=1.3, c1=2.0, c2=1.5, omega=1.7)
    loop = closed_loop(controller, plant)
    gains = np.array(list(controller.gain_values().values()))
    signals = np.zeros(22)
    rng = np.random.default_rng(11)
    for _ in range(50):
        s = rng.normal(scale=3.0, size=6)
        t, lam = rng.uniform(0, 20), np.exp(rng.uniform(-8, 8))
        f = loop.derivative(loop.arguments(t, s, signals, gains))
        f_scaled = loop.derivative(loop.arguments(t, dilation(s, lam), signals, gains))
        assert np.allclose(f_scaled, dilation(f, lam), rtol=1e-10, atol=1e-300)


def test_trajectories_scale_with_the_dilation():
    """The solution from delta_lambda s0 is delta_lambda of the solution from s0, at the same times."""
    controller = HomogeneousStabilizer()
    s0 = np.asarray(scenario_c().initial_state)
    t = np.linspace(0, 20, 201)
    base = simulate_closed_loop(controller, "power", s0, 20.0, timepts=t, rtol=1e-11, atol=1e-14)
    for lam in (1e-3, 10.0):
        scaled = simulate_closed_loop(
            controller, "power", POWER_DILATION(s0, lam), 20.0, timepts=t, rtol=1e-11, atol=1e-14 * lam
        )
        ratio = POWER_NORM(scaled.states) / POWER_NORM(base.states)
        assert np.allclose(ratio, lam, rtol=1e-6), ratio[[0, -1]]


# ----------------------------------------------------------------------------- decay
@pytest.fixture(scope="module")
def runs_d():
    d = scenario_d()
    return {plant: d.run(plant) for plant in ("power", "chained", "original")}


def _rho(run):
    return POWER_NORM(POWER.to_power(run.chained_states))


@pytest.mark.parametrize("plant", ["power", "chained", "original"])
def test_scenario_d_decays_exponentially_in_rho(runs_d, plant):
    run = runs_d[plant]
    assert run.completed, run.message
    rho = _rho(run)
    assert rho[-1] <= 1e-3 * rho[0], (rho[0], rho[-1])
    fit = fit_decay(run.time, rho, window=(5.0, 50.0))
    assert fit.better == "exponential" and fit.exponential_r2 > 0.995, fit
    # the averaged rate of z is a c omega / (2 (k^2 + omega^2)); rho has half of it
    predicted = scenario_d().controller.averaged_rate() / 2
    assert 0.8 * predicted < fit.exponential_rate < 1.6 * predicted, (fit, predicted)
    # exponential: the time to lose each decade is the same at every scale
    decades = [run.time[np.argmax(rho <= 10.0**-n * rho[0])] for n in (1, 2, 3, 4, 5)]
    steps = np.diff(decades)
    assert steps.max() < 1.6 * steps.min(), decades


def test_rho_exponential_stability_holds_uniformly_over_random_states_and_scales():
    """rho(s(t)) <= C rho(s0) exp(-gamma t), one C and one gamma for random directions and sizes 1e-3..1e3."""
    controller = HomogeneousStabilizer()
    rng = np.random.default_rng(7)
    t = np.linspace(0, 40, 401)
    for _ in range(24):
        s = rng.normal(size=6)
        s = POWER_DILATION(s, 10 ** rng.uniform(-3, 3) / float(POWER_NORM(s)))
        rho0 = float(POWER_NORM(s))
        run = simulate_closed_loop(controller, "power", s, 40.0, timepts=t, atol=1e-14 * rho0)
        assert run.completed, run.message
        bound = POWER_NORM(run.states) / rho0 * np.exp(0.2 * t)
        assert bound.max() < 3.0, (s, bound.max())


def test_scenario_d_is_the_same_law_on_every_plant(runs_d):
    power, chained, original = (runs_d[k] for k in ("power", "chained", "original"))
    assert np.abs(power.chained_states - chained.chained_states).max() < 1e-6
    assert np.abs(power.chained_states - original.chained_states).max() < 1e-6


def test_from_the_same_start_the_smooth_law_is_algebraic_and_the_homogeneous_law_exponential():
    """A fifth of scenario C's state, no saturation: the fits disagree on which law each run follows."""
    start = 0.2 * np.asarray(scenario_c().initial_state)
    smooth = simulate_closed_loop(
        PowerFormStabilizer(variant="corrected"), "power", start, 1000.0, timepts=np.linspace(0, 1000, 2001)
    )
    fit_smooth = fit_decay(smooth.time, POWER_NORM(smooth.states), window=(500.0, 1000.0))
    assert fit_smooth.better == "algebraic" and fit_smooth.algebraic_r2 > 0.99, fit_smooth
    homogeneous = simulate_closed_loop(
        HomogeneousStabilizer(), "power", start, 60.0, timepts=np.linspace(0, 60, 601), atol=1e-15
    )
    fit_homogeneous = fit_decay(homogeneous.time, POWER_NORM(homogeneous.states), window=(5.0, 50.0))
    assert fit_homogeneous.better == "exponential" and fit_homogeneous.exponential_r2 > 0.99, fit_homogeneous


def test_the_smooth_law_is_algebraic_where_the_homogeneous_law_is_exponential(runs_d):
    """From scenario C's start without saturation, over the same 60 s: the smooth law has barely begun."""
    smooth = scenario_c(saturation=None, t_final=60.0).run("power")
    rho_smooth = POWER_NORM(smooth.states)
    rho_d = _rho(runs_d["power"])
    assert rho_smooth[-1] > 1e3 * rho_d[-1]
    assert rho_smooth[-1] > 1e-2 * rho_smooth[0]


# ----------------------------------------------------------------------------- the sigma-process
@pytest.mark.parametrize("plant", ["chained", "original", "power"])
def test_the_sigma_process_converges_exponentially(plant):
    ctrl = SigmaProcessStabilizer()
    s0 = scenario_c().initial_state_for(plant)
    run = simulate_closed_loop(ctrl, plant, s0, 25.0, timepts=np.linspace(0, 25, 1251), atol=1e-14)
    assert run.completed, run.message
    x = run.chained_states
    norm = np.linalg.norm(x, axis=1)
    assert norm[-1] < 1e-8 * norm[0]
    fit = fit_decay(run.time, norm, window=(5.0, 25.0))
    assert fit.better == "exponential" and fit.exponential_r2 > 0.99, fit
    assert 0.9 < fit.exponential_rate < 1.1  # the slowest mode is x1 at rate k = 1
    # away from the singular set: x1 / rho tends to a nonzero constant
    ratio = np.abs(x[:, 0]) / CHAINED_NORM(x)
    assert ratio.min() > 0.1


def test_the_sigma_process_refuses_a_start_on_its_singular_set():
    s0 = np.array([0.0, 1.0, 1.0, 0.0, 1.0, 0.0])
    with pytest.raises(SingularConfigurationError, match="x1 = 0"):
        simulate_closed_loop(SigmaProcessStabilizer(), "chained", s0, 5.0)


def test_the_sigma_process_is_discontinuous_at_x1_zero():
    """x3 / x1 has no limit at x1 = 0: u2 is unbounded on a neighbourhood of every point with x3 != 0."""
    u, _ = SigmaProcessStabilizer().law()
    x1, *_ = nh.controllers.CHAINED_STATES
    assert sp.limit(u[1].subs(nh.controllers.CHAINED_STATES[2], 1), x1, 0, "+") != sp.limit(
        u[1].subs(nh.controllers.CHAINED_STATES[2], 1), x1, 0, "-"
    )


def test_sigma_gains_place_the_poles_and_bad_poles_are_refused():
    for k in (0.5, 1.0, 3.0):
        ctrl = SigmaProcessStabilizer(k=k, poles=(-1 + 1j, -1 - 1j))
        g1, g2 = ctrl.gains
        eig = np.sort_complex(np.linalg.eigvals([[-g1, -g2], [-k, k]]))
        assert np.allclose(eig, [-1 - 1j, -1 + 1j])
    with pytest.raises(ArgumentError, match="left half-plane"):
        SigmaProcessStabilizer(poles=(-1.0, 0.0))
    with pytest.raises(ArgumentError, match="conjugate"):
        SigmaProcessStabilizer(poles=(-1 + 1j, -2.0))
    with pytest.raises(ArgumentError, match="k"):
        SigmaProcessStabilizer(k=0.0)


# ----------------------------------------------------------------------------- compiled core
@pytest.mark.parametrize(
    "controller, t_final",
    [(HomogeneousStabilizer(omega=1.5), 15.0), (SigmaProcessStabilizer(poles=(-1.5, -2.5)), 10.0)],
    ids=["homogeneous", "sigma"],
)
@pytest.mark.parametrize("plant", ["chained", "original"])
def test_compiled_and_scipy_paths_agree(controller, t_final, plant):
    s0 = scenario_c().initial_state_for(plant)
    t = np.linspace(0, t_final, 301)
    options = dict(timepts=t, rtol=1e-10, atol=1e-12)
    compiled = simulate_closed_loop(controller, plant, s0, t_final, **options)
    reference = simulate_closed_loop(controller, plant, s0, t_final, solver="scipy", **options)
    assert compiled.completed and reference.completed
    scale = np.abs(reference.states).max()
    assert np.abs(compiled.states - reference.states).max() < 1e-7 * scale


def test_structure_keys_name_the_law_and_gains_do_not_recompile():
    a, b = HomogeneousStabilizer(k=1.0), HomogeneousStabilizer(k=2.0, omega=3.0)
    assert a.structure_key == b.structure_key
    assert a.structure_key != SigmaProcessStabilizer().structure_key
    assert a.structure_key != PowerFormStabilizer().structure_key
    assert POWER_DILATION.weights in a.structure_key


def test_bad_gains_are_refused():
    for bad in ({"k": 0.0}, {"a": -1.0}, {"c1": np.nan}, {"omega": 1e4}):
        with pytest.raises(ArgumentError):
            HomogeneousStabilizer(**bad)


def test_generated_kernels_handle_the_nonsmooth_functions_of_these_laws():
    """Max (the rho floor), fractional powers (rho), Abs and sign: printed as scalar code numba compiles."""
    import math

    import numba

    from nonholonomic.sim.codegen import KERNEL_SIGNATURE, kernel_source

    a, b = sp.symbols("a b", real=True)
    rho = (a**4 + b**2) ** sp.Rational(1, 4)
    expressions = sp.Matrix([a / sp.Max(rho, 1e-100), rho, sp.Abs(b) * sp.sign(a), b / sp.Max(rho, 1e-100)])
    source = kernel_source("f", expressions, time=None, states=[a, b], parameters=[])
    namespace: dict = {"math": math}
    exec(source, namespace)
    compiled = numba.njit(KERNEL_SIGNATURE)(namespace["f"])
    rng = np.random.default_rng(5)
    for point in [*rng.normal(size=(20, 2)), np.zeros(2)]:
        out = np.empty(4)
        compiled(0.0, np.ascontiguousarray(point), np.empty(0), out)
        expected = [float(e.subs({a: point[0], b: point[1]})) for e in expressions]
        np.testing.assert_allclose(out, expected, rtol=1e-13, atol=1e-300)
    # where a^4 underflows the floor keeps the divisions finite (rho itself rounds to zero there)
    out = np.empty(4)
    compiled(0.0, np.array([1e-130, 0.0]), np.empty(0), out)
    assert np.all(np.isfinite(out)) and out[0] == pytest.approx(1e-30)


def test_the_decay_figure_reports_each_curves_time_to_the_level():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from nonholonomic.analysis.diagnostics import time_to_fraction
    from nonholonomic.book.figures import make_decay_figure

    t_fast, t_slow = np.linspace(0, 20, 401), np.linspace(0, 500, 2001)
    curves = {"fast": (t_fast, 3 * np.exp(-t_fast)), "slow": (t_slow, (1 + t_slow) ** -0.5)}
    fig = make_decay_figure(curves, level=1e-3)
    left, right = fig.axes[:2]
    labels = [text.get_text() for text in fig.legends[0].get_texts()]
    reached = time_to_fraction(t_fast, 3 * np.exp(-t_fast), 1e-3)
    assert reached == pytest.approx(np.log(1e3), abs=0.05)
    assert f"fast: below 0.001 from {reached:,.1f} s" in labels, labels
    assert "slow: never below 0.001" in labels, labels
    assert left.get_yscale() == "log" and left.get_xscale() == "linear" and left.get_xlim() == (0.0, 40.0)
    assert right.get_xscale() == "log" and right.get_yscale() == "log"
    plt.close(fig)
