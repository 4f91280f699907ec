"""The three controllers: gains from poles, closed-loop matrices, decoupling, saturation."""

from __future__ import annotations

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
from nonholonomic.control.controllers.base import SIGNALS, chain_gains_from_poles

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
