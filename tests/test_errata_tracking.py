"""Errata of seed §4.2-§4.3.1 ((4.1)-(4.19)): registered, checked live, and what the seed gets right."""

from __future__ import annotations

import re

import numpy as np
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic import forms
from nonholonomic.book.errata import chapter4_tracking as c4
from nonholonomic.control.controllers import ApproximateLinearization
from nonholonomic.control.controllers.base import SIGNALS
from nonholonomic.control.trajectories import sinusoid
from nonholonomic.core.numeric import compile_matrix

KEYS = tuple(e.key for e in nh.errata.table("chapter4_tracking"))
T = forms.auv_chained()
K_SYMBOLS = sp.symbols("k1:7", real=True)
UD1, XD2, XD4 = SIGNALS["ud1"], SIGNALS["xd2"], SIGNALS["xd4"]


def test_entries_are_registered_once_with_valid_fields():
    registered = {e.key: e for e in nh.errata.all_errata()}
    assert len(set(KEYS)) == len(KEYS) == 7
    for entry in nh.errata.table("chapter4_tracking"):
        assert registered[entry.key] is entry
        assert entry.severity in nh.errata.SEVERITIES
        assert entry.seed and entry.correct and entry.explanation and entry.how_checked
        if entry.equation.startswith("§"):
            assert entry.equation == "§4.3.1"
        else:
            numbers = [tuple(map(int, n.split("."))) for n in re.findall(r"\d+\.\d+", entry.equation)]
            assert numbers and all((4, 1) <= n <= (4, 19) for n in numbers), entry.equation


def test_severities():
    severity = {e.key: e.severity for e in nh.errata.table("chapter4_tracking")}
    assert severity["4.1-source"] == severity["4.18-label"] == severity["4.3.1-initial"] == "typo"
    assert severity["4.4-phi-x6"] == severity["4.5-speed-sign"] == "incomplete"
    assert severity["4.4-phi-cot"] == severity["4.19-signs"] == "wrong maths"


# ---------------------------------------------------------------------- the roll of (4.4)
chained_points = st.tuples(
    st.floats(-2.0, 2.0).filter(lambda v: abs(v) > 0.1),
    st.floats(-2.0, 2.0).filter(lambda v: abs(v) > 0.1),
    st.floats(-3.0, 3.0),
)


@given(chained_points)
def test_seed_psi_theta_are_right_and_both_phi_fixes_give_the_library_roll(point):
    x2, x4, x6 = point
    x = np.array([[0.3, x2, -0.4, x4, 1.0, x6]])
    q = T.from_chained(x, wrap=False)
    to_reference = compile_matrix(
        sp.Matrix([c4._on_reference(c4.THETA), c4._on_reference(c4.PSI)]), T.chained_states
    )
    theta, psi = to_reference(x)[:, :, 0].T  # theta_d, psi_d as (4.4) prints them
    np.testing.assert_allclose([theta[0], psi[0]], q[0, [4, 5]], atol=1e-12)  # (4.4) theta_d, psi_d
    fixed = c4.seed_phi(theta, psi, cot_fixed=True) + 2 * np.arctan(x6)
    np.testing.assert_allclose(fixed, q[:, 3], atol=1e-10)


def test_seed_phi_is_singular_on_its_own_planar_reference():
    """On (4.7) theta_d = 0 at all times: the seed's cot theta / sin psi is infinite, the library's roll 0."""
    ref = sinusoid(a=1.0, omega=np.pi)
    q = ref.original_states(np.linspace(0.1, 1.9, 7))
    assert np.all(q[:, 4] == 0.0) and np.allclose(q[:, 3], 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        argument = 1 / np.tan(q[:, 4]) / np.sin(q[:, 5])
    assert not np.any(np.isfinite(argument))


# ---------------------------------------------------------------------- the inputs of (4.5)-(4.6)
def test_seed_rotation_entries_46_are_right():
    phi, theta, psi = T.states[3:]
    c, s = sp.cos, sp.sin
    printed = {
        (1, 1): c(theta) * c(psi),
        (1, 2): s(theta) * s(phi) * c(psi) - c(phi) * s(psi),
        (1, 3): s(theta) * c(phi) * c(psi) + s(phi) * s(psi),
        (2, 1): c(theta) * s(psi),
        (2, 2): s(theta) * s(phi) * s(psi) + c(phi) * c(psi),
        (2, 3): s(theta) * c(phi) * s(psi) - s(phi) * c(psi),
        (3, 1): -s(theta),
        (3, 2): s(phi) * c(theta),
        (3, 3): c(phi) * c(theta),
    }
    for (i, j), entry in printed.items():
        assert sp.expand(entry - T.rotation[i - 1, j - 1]) == 0, (i, j)


def seed_inverse_45(q: np.ndarray, u: np.ndarray) -> np.ndarray:
    """(4.5) as printed, with the second expression for v_d1, using the r_dij of (4.6)."""
    R = compile_matrix(T.rotation, T.states)(q)
    r = lambda i, j: R[:, i - 1, j - 1]  # noqa: E731
    v1 = u[:, 0] / r(1, 1)
    v3 = -r(1, 1) * (r(2, 3) * u[:, 1] + r(3, 3) * u[:, 2])
    v4 = r(1, 1) * (r(2, 2) * u[:, 1] + r(3, 2) * u[:, 2])
    v2 = ((1 + r(1, 1) + r(2, 2) + r(3, 3)) * u[:, 3] - r(1, 2) * v3 - r(1, 3) * v4) / (1 + r(1, 1))
    return np.column_stack([v1, v2, v3, v4])


@given(st.integers(0, 2**31 - 1))
def test_seed_inverse_45_is_right(seed):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-3, 3, (8, 6))
    u = rng.uniform(-2, 2, (8, 4))
    q = T.from_chained(x)
    np.testing.assert_allclose(seed_inverse_45(q, u), T.inputs_from_chained(q, u), rtol=1e-10, atol=1e-10)


@given(st.floats(0.05, 3.0), st.floats(-3.0, 3.0), st.floats(-3.0, 3.0))
def test_square_root_speed_is_right_for_forward_references(u1, x2, x4):
    x = np.array([0.0, x2, 0.0, x4, 0.0, 0.2])
    q = T.from_chained(x)
    v = T.inputs_from_chained(q, np.array([u1, 0.1, -0.2, 0.3]))[0]
    assert np.isclose(c4.seed_speed(u1, x2 * u1, x4 * u1), v, rtol=1e-12)
    assert np.isclose(c4.seed_speed(-u1, -x2 * u1, -x4 * u1), -T.inputs_from_chained(q, [-u1, 0, 0, 0])[0])


# ---------------------------------------------------------------------- (4.13)-(4.19)
def error_system():
    e = sp.Matrix(sp.symbols("e1:7", real=True))
    ue = sp.Matrix(sp.symbols("w1:5", real=True))
    ud = sp.Matrix([SIGNALS[f"ud{i}"] for i in range(1, 5)])
    u = ud + ue
    x2, x4 = XD2 + e[1], XD4 + e[3]
    edot = sp.Matrix([ue[0], ue[1], x2 * u[0] - XD2 * ud[0], ue[2], x4 * u[0] - XD4 * ud[0], ue[3]])  # (4.13)
    return e, ue, edot


def test_library_error_dynamics_is_the_linearization_of_413():
    e, ue, edot = error_system()
    at_zero = dict.fromkeys([*e, *ue], 0)
    A, B = ApproximateLinearization.error_dynamics()
    assert (edot.jacobian(e).xreplace(at_zero) - A).is_zero_matrix
    assert (edot.jacobian(ue).xreplace(at_zero) - B).is_zero_matrix


def test_dividing_k3_k5_by_ud1_removes_ud1_from_the_characteristic_polynomial():
    s = sp.Symbol("s")
    polynomial = ApproximateLinearization.characteristic_polynomial(s)
    assert UD1 not in polynomial.free_symbols and XD2 not in polynomial.free_symbols
    A, B = ApproximateLinearization.error_dynamics()
    K = ApproximateLinearization.gain_matrix()
    K = K.xreplace({K[1, 2]: K_SYMBOLS[2], K[2, 4]: K_SYMBOLS[4]})  # k3, k5 not divided by u_d1
    undivided = sp.factor((s * sp.eye(6) - (A - B * K)).det())
    assert UD1 in undivided.free_symbols


def test_the_closed_loop_matrix_is_the_jacobian_of_the_nonlinear_error_equations():
    """A - B K (the corrected (4.19)) linearizes the nonlinear error equations (4.13) under the law (4.17)."""
    k1, k2, k3, k4, k5, k6 = K_SYMBOLS
    e = sp.Matrix(sp.symbols("e1:7", real=True))
    ue = sp.Matrix([-k1 * e[0], -k2 * e[1] - k3 / UD1 * e[2], -k4 * e[3] - k5 / UD1 * e[4], -k6 * e[5]])
    u1, x2, x4 = UD1 + ue[0], XD2 + e[1], XD4 + e[3]
    edot = sp.Matrix([ue[0], ue[1], x2 * u1 - XD2 * UD1, ue[2], x4 * u1 - XD4 * UD1, ue[3]])
    jacobian = edot.jacobian(e).xreplace(dict.fromkeys(e, 0))
    assert (jacobian - ApproximateLinearization.closed_loop_matrix()).applyfunc(sp.simplify).is_zero_matrix
    assert not (jacobian - c4.seed_closed_loop_matrix()).is_zero_matrix


@given(st.floats(0.2, 3.0), st.booleans(), st.floats(-3, 3), st.floats(-3, 3))
def test_seed_419_has_eigenvalues_plus_k1_plus_k6_and_the_library_the_poles(ud1, backwards, xd2, xd4):
    ud1 = -ud1 if backwards else ud1
    ctrl = ApproximateLinearization(poles=[-1.0, -2.0, -3.0, -0.5, -4.0, -1.5])
    values = {UD1: ud1, XD2: xd2, XD4: xd4, **dict(zip(K_SYMBOLS, ctrl.gains))}
    seed = np.array(c4.seed_closed_loop_matrix().xreplace(values), dtype=float)
    library = np.array(ApproximateLinearization.closed_loop_matrix().xreplace(values), dtype=float)
    seed_eigs = np.sort(np.linalg.eigvals(seed).real)
    library_eigs = np.sort(np.linalg.eigvals(library).real)
    np.testing.assert_allclose(library_eigs, np.sort(ctrl.poles.real), atol=1e-8)
    assert np.isclose(seed_eigs[-1], ctrl.gains[5]) and np.any(np.isclose(seed_eigs, ctrl.gains[0]))


@given(
    st.one_of(st.just(0.0), st.floats(1e-3, 3), st.floats(-3, -1e-3)),  # zero, or clearly not
    st.floats(-3, 3),
    st.floats(-3, 3),
)
def test_kalman_rank_415_is_6_exactly_when_ud1_is_nonzero(ud1, xd2, xd4):
    A, B = ApproximateLinearization.error_dynamics()
    values = {UD1: ud1, XD2: xd2, XD4: xd4}
    An, Bn = (np.array(M.xreplace(values), dtype=float) for M in (A, B))
    rank = nh.controllability.kalman_rank(An, Bn)
    assert rank == (6 if ud1 != 0 else 4)
    assert nh.controllability.kalman_rank(An * 0, Bn) == 4


def test_seed_gains_of_431_are_the_pole_placed_ones():
    np.testing.assert_allclose(ApproximateLinearization(poles=[-2] * 6).gains, [2, 4, 4, 4, 4, 2])
    np.testing.assert_allclose(ApproximateLinearization(gains=[2, 4, 4, 4, 4, 2]).poles, -2.0, atol=1e-6)
