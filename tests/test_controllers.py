"""The three controllers: gains from poles, closed-loop matrices, decoupling, saturation."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

from nonholonomic.control.controllers import (
    ApproximateLinearization,
    DynamicExtension,
    PowerFormStabilizer,
    Saturation,
    smooth_saturation,
)
from nonholonomic.control.controllers.base import (
    CHAINED_INPUTS,
    CHAINED_STATES,
    SIGNALS,
    chain_gains_from_poles,
    chained_field,
)

real_pole = st.floats(-6.0, -0.2)


def test_seed_gains_from_six_poles_at_minus_two():
    ctrl = ApproximateLinearization()
    np.testing.assert_allclose(ctrl.gains, [2, 4, 4, 4, 4, 2])  # seed §4.3.1
    de = DynamicExtension()
    np.testing.assert_allclose(de.kp, 4.0)
    np.testing.assert_allclose(de.kv, 4.0)


@given(
    st.lists(real_pole, min_size=6, max_size=6),
    st.floats(-3, 3).filter(lambda u: abs(u) > 0.1),
    st.floats(-3, 3),
    st.floats(-3, 3),
)
def test_closed_loop_matrix_has_the_placed_poles_for_any_reference(poles, ud1, xd2, xd4):
    ctrl = ApproximateLinearization(poles=poles)
    Acl = ApproximateLinearization.closed_loop_matrix().subs(
        {**ctrl.gain_values(), SIGNALS["ud1"]: ud1, SIGNALS["xd2"]: xd2, SIGNALS["xd4"]: xd4}
    )
    eig = np.sort_complex(np.linalg.eigvals(np.array(Acl, dtype=float)))
    np.testing.assert_allclose(eig, np.sort_complex(np.asarray(poles, dtype=complex)), atol=1e-6)


def test_characteristic_polynomial_is_free_of_the_reference():
    poly = ApproximateLinearization.characteristic_polynomial()
    assert not (poly.free_symbols & set(SIGNALS.values()))


def test_complex_and_invalid_poles():
    ctrl = ApproximateLinearization(poles=[-1, -1 + 2j, -1 - 2j, -3, -3, -0.5])
    assert np.all(np.isreal(ctrl.gains))
    with pytest.raises(ValueError, match="negative real part"):
        ApproximateLinearization(poles=[-1, -1, -1, -1, -1, 0.0])
    with pytest.raises(ValueError, match="conjugates"):
        ApproximateLinearization(poles=[-1 + 1j, -1, -1, -1, -1, -1])
    with pytest.raises(ValueError, match="6 poles"):
        ApproximateLinearization(poles=[-1, -1])
    with pytest.raises(ValueError, match="Hurwitz"):
        ApproximateLinearization(gains=[1, 1, -1, 1, 1, 1])
    with pytest.raises(ValueError, match="8 poles"):
        DynamicExtension(poles=[-1] * 6)


def test_python_control_place_refuses_repeated_poles_but_acker_does_not():
    import control

    A = np.array([[0.0, 0.0], [1.0, 0.0]])
    B = np.array([[1.0], [0.0]])
    with pytest.raises(ValueError):
        control.place(A, B, [-2.0, -2.0])
    np.testing.assert_allclose(chain_gains_from_poles([-2.0, -2.0], integrators=2), [4.0, 4.0])


def test_static_decoupling_singular_dynamic_invertible():
    H = DynamicExtension.static_decoupling_matrix()
    assert H.rank() == 2  # u2, u3 do not appear: seed eq. (4.23)
    D = DynamicExtension.decoupling_matrix()
    zeta1 = sp.Symbol("zeta1", real=True)
    assert sp.simplify(D.det() - zeta1**2) == 0  # seed eq. (4.27)


def test_smooth_saturation_properties():
    eps, delta = 0.01, 0.3
    s = np.linspace(-5, 5, 20001)
    sigma = smooth_saturation(s, eps, delta)
    assert np.all(np.diff(sigma) >= -1e-15)  # non-decreasing
    assert np.all(np.abs(sigma) < delta)  # bounded
    inner = np.abs(s) <= eps
    np.testing.assert_array_equal(sigma[inner], s[inner])  # identity near 0
    x = sp.Symbol("x", positive=True)
    expr = smooth_saturation(x, eps, delta)
    numeric = sp.lambdify(x, expr, modules="numpy")
    np.testing.assert_allclose(numeric(s[s > 0]), sigma[s > 0], rtol=1e-12, atol=1e-15)
    outside = expr.subs(sp.Max(x - eps, 0), x - eps)
    for k in range(1, 5):  # C^4 at the junction: derivatives match the identity's
        left = 1 if k == 1 else 0
        right = float(sp.diff(outside, x, k).subs(x, eps))
        assert abs(right - left) < 1e-9
    with pytest.raises(ValueError):
        smooth_saturation(s, 0.5, 0.3)
    with pytest.raises(ValueError):
        Saturation(rho=0.0005)


def test_power_stabilizer_validation():
    with pytest.raises(ValueError, match="positive"):
        PowerFormStabilizer(c1=0.0)
    with pytest.raises(ValueError, match="variant"):
        PowerFormStabilizer(variant="other")


# ---------------------------------------------------------------- the seed's equations, checked independently
_chained_value = st.floats(-2.0, 2.0)


def _chained_field():
    """The (2, 2, 1) chained field ``F(x)`` and the inputs u, in the controllers' symbols (from the forms)."""
    return chained_field(), sp.Matrix(CHAINED_INPUTS)


def test_the_laws_plant_is_the_seeds_chained_form():
    # (3.24) as printed: x1' = u1, x2' = u2, x3' = x2 u1, x4' = u3, x5' = x4 u1, x6' = u4
    x1, x2, x3, x4, x5, x6 = CHAINED_STATES
    u1, u2, u3, u4 = CHAINED_INPUTS
    G, u = _chained_field()
    assert G * u == sp.Matrix([u1, u2, x2 * u1, u3, x4 * u1, u4]), f"chained field {(G * u).T}"


def test_error_dynamics_are_the_jacobians_of_the_chained_field_along_the_reference():
    # (4.11)-(4.14): e' = F(x) u - F(xd) ud, linearized at (xd, ud)
    G, u = _chained_field()
    xd = sp.Matrix([SIGNALS[f"xd{i}"] for i in range(1, 7)])
    ud = sp.Matrix([SIGNALS[f"ud{i}"] for i in range(1, 5)])
    at_reference = {**dict(zip(CHAINED_STATES, xd)), **dict(zip(u, ud))}
    field = G * u
    A_expected = field.jacobian(CHAINED_STATES).xreplace(at_reference)
    B_expected = field.jacobian(u).xreplace(at_reference)
    A, B = ApproximateLinearization.error_dynamics()
    assert sp.simplify(A - A_expected) == sp.zeros(6, 6), "A(t) is not dF/dx at the reference"
    assert sp.simplify(B - B_expected) == sp.zeros(6, 4), "B(t) is not F(xd)"


@given(
    st.lists(_chained_value, min_size=6, max_size=6),
    st.lists(_chained_value, min_size=6, max_size=6),
    st.lists(_chained_value, min_size=4, max_size=4).filter(lambda v: abs(v[0]) > 0.1),
)
def test_approximate_law_is_the_reference_input_minus_the_gain_matrix_times_the_error(x, xd, ud):
    # (4.16)-(4.18): u = ud - K(t) (x - xd)
    ctrl = ApproximateLinearization(poles=[-1, -1.5, -2, -2.5, -3, -3.5])
    values = {**ctrl.gain_values(), **dict(zip(CHAINED_STATES, x))}
    values.update({SIGNALS[f"xd{i + 1}"]: xd[i] for i in range(6)})
    values.update({SIGNALS[f"ud{i + 1}"]: ud[i] for i in range(4)})
    u, xi_dot = ctrl.law()
    K = np.array(ApproximateLinearization.gain_matrix().xreplace(values), dtype=float)
    expected = np.array(ud) - K @ (np.array(x) - np.array(xd))
    np.testing.assert_allclose(np.array(u.xreplace(values), dtype=float).ravel(), expected, atol=1e-12)
    assert xi_dot.shape == (0, 1), "the approximate linearization is a static law"


def test_every_controller_law_has_four_inputs_and_one_rate_per_compensator_state():
    # (4.20): a law is u = a(t, x, xi) and xi' = b(t, x, xi) in the chained state, compensator and signals
    from nonholonomic.control.controllers import Controller

    allowed_base = set(CHAINED_STATES) | set(SIGNALS.values())
    for ctrl in (ApproximateLinearization(), DynamicExtension(), PowerFormStabilizer()):
        assert isinstance(ctrl, Controller)
        u, xi_dot = ctrl.law()
        assert u.shape == (4, 1), f"{ctrl.name}: {u.shape} inputs"
        assert xi_dot.shape == (len(ctrl.compensator_states), 1), f"{ctrl.name}: {xi_dot.shape} rates"
        allowed = allowed_base | set(ctrl.compensator_symbols) | set(ctrl.gain_values()) | {ctrl.time}
        stray = (u.free_symbols | xi_dot.free_symbols) - allowed
        assert not stray, f"{ctrl.name}: the law depends on {stray}"


_DYNAMIC = DynamicExtension(poles=[-1, -2, -1.5, -2.5, -3, -0.5, -1, -1])


@cache
def _dynamic_extension_outputs():
    """(state, z, z', z'') of the closed loop of :data:`_DYNAMIC`, differentiated along its own field."""
    state = sp.Matrix([*CHAINED_STATES, *_DYNAMIC.compensator_symbols])
    G, _ = _chained_field()
    z = DynamicExtension.outputs()
    u, zeta_dot = _DYNAMIC.law()
    field = sp.Matrix([*(G * u), *zeta_dot])  # the closed loop on (x, zeta)
    z_dot = z.jacobian(state) * field
    return state, z, z_dot, z_dot.jacobian(state) * field


@given(
    st.lists(_chained_value, min_size=6, max_size=6),
    st.lists(_chained_value, min_size=2, max_size=2).filter(lambda z: abs(z[0]) > 0.1),
    st.lists(_chained_value, min_size=12, max_size=12),
)
def test_dynamic_extension_closes_the_loop_on_four_pd_controlled_double_integrators(x, zeta, zd):
    # (4.21)-(4.30): with the compensator (4.26) and inputs (4.29),
    # z'' = r = zd'' + kv (zd' - z') + kp (zd - z)
    ctrl = _DYNAMIC
    state, z, z_dot, z_ddot = _dynamic_extension_outputs()
    values = {**ctrl.gain_values(), **dict(zip(state, [*x, *zeta]))}
    names = (
        [f"zd{i}" for i in range(1, 5)]
        + [f"zd{i}_dot" for i in range(1, 5)]
        + [f"zd{i}_ddot" for i in range(1, 5)]
    )
    values.update({SIGNALS[name]: value for name, value in zip(names, zd)})
    numeric = lambda expr: np.array(expr.xreplace(values), dtype=float).ravel()  # noqa: E731
    z_now, z_rate, z_acc = numeric(z), numeric(z_dot), numeric(z_ddot)
    zd_now, zd_rate, zd_acc = np.array(zd[:4]), np.array(zd[4:8]), np.array(zd[8:])
    r = zd_acc + ctrl.kv * (zd_rate - z_rate) + ctrl.kp * (zd_now - z_now)
    np.testing.assert_allclose(z_acc, r, atol=1e-9)


def test_initial_compensator_starts_the_outputs_at_the_reference_rate():
    # (4.32): zeta(0) = (zd1'(0), zd4'(0)) makes z'(0) = zd'(0) when x(0) = xd(0)
    from nonholonomic.control.trajectories import SIGNAL_NAMES, sinusoid

    signals0 = sinusoid().signals(0.0)
    ctrl = DynamicExtension()
    zeta0 = ctrl.initial_compensator(signals0)
    by_name = dict(zip(SIGNAL_NAMES, signals0))
    x0 = [by_name[f"xd{i}"] for i in range(1, 7)]
    from nonholonomic.control.controllers.extension import output_derivatives

    _, z_dot, _ = output_derivatives()  # z' along the extended field: free of the inputs
    at_start = {**dict(zip(CHAINED_STATES, x0)), **dict(zip(ctrl.compensator_symbols, zeta0))}
    z_rate = np.array(z_dot.xreplace(at_start), dtype=float).ravel()
    expected = [by_name[f"zd{i}_dot"] for i in range(1, 5)]
    np.testing.assert_allclose(z_rate, expected, atol=1e-12)


def test_extended_system_is_the_chained_form_with_integrators_on_u1_and_u4():
    # (2.11), (4.26): u1 = zeta1, u4 = zeta2, zeta1' = r1, zeta2' = r4; u2, u3 stay inputs
    from nonholonomic.control.controllers.extension import extended_system

    state, inputs, field = extended_system()
    x1, x2, x3, x4, x5, x6 = CHAINED_STATES
    zeta1, zeta2 = state[6:]
    r1, u2, u3, r4 = inputs
    expected = sp.Matrix([zeta1, u2, x2 * zeta1, u3, x4 * zeta1, zeta2, r1, r4])  # (4.26), corrected
    assert tuple(state[:6]) == CHAINED_STATES, f"the extended state starts with {state[:6]}"
    assert sp.simplify(field - expected) == sp.zeros(8, 1), f"extended field {field.T} != {expected.T}"
    assert set(state[6:]) == set(DynamicExtension().compensator_symbols), "the compensator states differ"
