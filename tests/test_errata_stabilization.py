"""Errata of seed §4.4-4.5 (eq. (4.20)-(4.41)): registered, checked live, and the helpers they rest on."""

from __future__ import annotations

import re

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic import averaging
from nonholonomic.book.errata import chapter4_stabilization as c4
from nonholonomic.control.controllers import DynamicExtension, PowerFormStabilizer, extension
from nonholonomic.control.trajectories import sinusoid
from nonholonomic.sim.closed_loop import simulate_closed_loop

KEYS = tuple(e.key for e in nh.errata.table("chapter4_stabilization"))


def test_entries_are_registered_once_with_valid_fields():
    registered = {e.key: e for e in nh.errata.all_errata()}
    assert len(set(KEYS)) == len(KEYS) == 10
    for entry in nh.errata.table("chapter4_stabilization"):
        assert registered[entry.key] is entry
        assert entry.severity in nh.errata.SEVERITIES
        assert entry.seed and entry.correct and entry.explanation and entry.how_checked
        numbers = [tuple(map(int, n.split("."))) for n in re.findall(r"\((\d+\.\d+)\)", entry.equation)]
        sections = re.findall(r"§(\d+\.\d+\.\d+)", entry.equation)
        assert numbers or sections, entry.equation
        assert all((4, 20) <= n <= (4, 41) for n in numbers), entry.equation
        assert all(s.startswith(("4.4.", "4.5.")) for s in sections), entry.equation


def test_severities():
    severity = {e.key: e.severity for e in nh.errata.table("chapter4_stabilization")}
    assert severity["4.26-zeta-dot"] == severity["4.27-zeta1"] == severity["4.4.3-poles"] == "typo"
    assert severity["4.39-phase"] == severity["4.40-sigma"] == "wrong maths"
    assert severity["4.32-global"] == severity["4.39-global"] == severity["4.5.4-levels"] == "incomplete"


def test_the_run_of_all_checks_includes_these():
    keys = [e.key for e in nh.errata.all_errata()]
    assert set(KEYS) <= set(keys)


# ---------------------------------------------------------------------- the helpers, as properties
@settings(max_examples=25, deadline=None)
@given(a=st.floats(0.1, 3.0), omega=st.floats(0.2, 6.0))
def test_corrected_initialization_is_the_reference_state(a, omega):
    reference, parameters = sinusoid(), {"a": a, "omega": omega}
    xd0 = reference.chained_states(0.0, parameters=parameters)[0]
    correct = c4.seed_initialization(reference, parameters, printed=False)
    printed = c4.seed_initialization(reference, parameters, printed=True)
    assert np.allclose(correct[:6], xd0) and np.allclose(correct[6:], [1.0, 0.0])
    assert printed[1] == 0.0 and abs(xd0[1] - a * omega) < 1e-12  # y_d(0) = 0, y_d'(0) = a omega
    assert np.allclose(np.delete(printed, 1), np.delete(correct, 1))  # only x2 differs


@settings(max_examples=8, deadline=None)
@given(
    d=st.floats(-1.0, 1.0),
    v=st.floats(-0.5, 1.0),
    pole=st.floats(-3.0, -1.0),
)
def test_zeta1_follows_the_linear_error_law(d, v, pole):
    """zeta1 = x_d1' + e1' in the closed loop equals the closed-form prediction (away from 0)."""
    controller = DynamicExtension(poles=[pole] * 8)
    x0 = np.array([d, np.pi, 0.5, 0.0, 1.5, 0.1])
    times = np.linspace(0, 4, 81)
    predicted = extension.predicted_zeta1(times, d, v, controller.kp[0], controller.kv[0])
    run = simulate_closed_loop(
        controller,
        "chained",
        x0,
        4.0,
        reference=sinusoid(),
        initial_compensator=(1.0 + v, 0.0),
        timepts=times,
    )
    if predicted.min() > 0.05:
        assert run.completed
        assert np.max(np.abs(run.states[:, 6] - predicted)) < 1e-6
    elif predicted.min() < 0:  # zeta1 must cross zero: the run stops at the singular decoupling matrix
        assert run.status == "singular" and "zeta1" in run.message
    # in between (0 <= min zeta1 <= 0.05) the run may stop at the event margin or complete; either way
    k = len(run.time) - 1
    assert np.max(np.abs(run.states[:k, 6] - predicted[:k])) < 1e-6


@settings(max_examples=8, deadline=None)
@given(
    z1=st.floats(0.01, 0.06),
    z2=st.floats(-0.06, 0.06),
    c1=st.floats(0.5, 3.0),
    c2=st.floats(0.5, 3.0),
    variant=st.sampled_from(["seed", "corrected"]),
)
def test_averaged_drift_predicts_one_period(z1, z2, c1, c2, variant):
    measured, predicted = averaging.drift_over_one_period((z1, z2), variant, c1, c2)
    assert np.array_equal(predicted, averaging.averaged_drift((z1, z2), variant, c1, c2))
    assert np.allclose(measured, predicted, rtol=0.1, atol=2e-7)
    outward = float(np.dot(measured, [z1, z2])) > 0
    assert outward == (variant == "seed")


def test_orbit_start_is_on_the_periodic_orbit():
    """Started on the orbit, the fast states are on the orbit of the drifted z one period later."""
    for variant in ("seed", "corrected"):
        s0 = averaging.orbit_start((0.02, 0.01), variant)
        run = simulate_closed_loop(
            PowerFormStabilizer(variant=variant),
            "power",
            s0,
            2 * np.pi,
            timepts=[0, 2 * np.pi],
            rtol=1e-10,
            atol=1e-12,
        )
        drifted = averaging.orbit_start(run.states[-1, 4:], variant)
        moved = np.max(np.abs(run.states[-1, :4] - s0[:4]))  # z drifted, and the orbit with it
        assert moved > 1e-5
        assert np.max(np.abs(run.states[-1, :4] - drifted[:4])) < 0.2 * moved  # a lag of order the drift


@settings(max_examples=30, deadline=None)
@given(
    e0=st.floats(-3, 3),
    de0=st.floats(-3, 3),
    p1=st.floats(-5, -0.2),
    p2=st.floats(-5, -0.2),
    imaginary=st.floats(0, 3),
)
def test_pd_response_is_the_matrix_exponential(e0, de0, p1, p2, imaginary):
    from scipy.linalg import expm

    if imaginary > 0:  # a complex pair p1 +- i imaginary
        kv, kp = -2 * p1, p1**2 + imaginary**2
    else:
        kv, kp = -(p1 + p2), p1 * p2
    times = np.linspace(0, 4, 9)
    A = np.array([[0.0, 1.0], [-kp, -kv]])
    expected = np.array([expm(A * t) @ [e0, de0] for t in times])
    e, de = extension.pd_response(times, e0, de0, kp, kv)
    assert np.allclose(e, expected[:, 0], atol=1e-9) and np.allclose(de, expected[:, 1], atol=1e-9)
