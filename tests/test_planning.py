"""nh.planning: steering lands on qf within 1e-6 for every method, the flatsys adapter, path following."""

from __future__ import annotations

import warnings
from math import factorial

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic.planning import (
    METHODS,
    HelixPath,
    PathFollower,
    flat_system,
    sinusoid_gain,
    steer,
    steer_flat,
)

RTOL, ATOL = 1e-10, 1e-12

CASES = {
    # system factory, q0, qf, T
    "car parallel parking": (lambda: nh.models.kinematic_car(1.0), [0, 0, 0, 0], [0, 1.0, 0, 0], 12.0),
    "unicycle": (nh.models.unicycle, [0, 0, 0], [1.0, 1.0, 0.5], 10.0),
    "auv sway": (nh.models.auv, np.zeros(6), [0, 1.0, 0, 0, 0, 0], 20.0),
    "chained (3,)": (lambda: nh.forms.chained_form((3,)), [0, 0, 0, 0], [1.0, 0.5, -0.2, 0.3], 5.0),
}


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("case", sorted(CASES))
def test_the_plan_lands_and_the_integrated_system_lands_within_1e6(case, method):
    make, q0, qf, T = CASES[case]
    system = make()
    plan = steer(system, q0, qf, T, method=method)
    assert plan.landing_error() < 1e-9, (
        f"{case}, {method}: the plan itself misses qf by {plan.landing_error():.3g}"
    )
    run = nh.simulation.simulate(system, q0, T, plan.input_expression(), rtol=RTOL, atol=ATOL)
    assert run.status == "completed", run.message
    miss = np.max(np.abs(run.states[-1] - np.asarray(qf, dtype=float)))
    assert miss < 1e-6, f"{case}, {method}: integrating the system misses qf by {miss:.3g}"


def permuted(system, order, name):
    """The same system with its states in another order (a user's own DriftlessSystem)."""
    return nh.DriftlessSystem(
        [system.states[i] for i in order],
        [f.extract(list(order), [0]) for f in system.fields],
        inputs=system.inputs,
        parameters=system.parameters,
        name=name,
        state_ranges=system.state_ranges,
    )


def _user_unicycle():
    """A unicycle written by hand with states (theta, x, y) and inputs mixed (a feedback is needed)."""
    import sympy as sp

    th, x, y = sp.symbols("theta x y", real=True)
    return nh.DriftlessSystem(
        (th, x, y), [sp.Matrix([1, sp.cos(th), sp.sin(th)]), sp.Matrix([1, 0, 0])], name="user unicycle"
    )


CONVERTED = {
    # systems chained_transform converts, beyond the models' own state order
    "trailer": (lambda: nh.models.car_with_trailer(), np.zeros(5), [0, 1.0, 0, 0, 0], 15.0),
    "trailer, states (theta1, x, theta, phi, y)": (
        lambda: permuted(nh.models.car_with_trailer(), (4, 0, 2, 3, 1), "trailer permuted"),
        np.zeros(5),
        [0, 0, 0, 0, 1.0],
        15.0,
    ),
    "user unicycle (theta, x, y), mixed inputs": (_user_unicycle, [0.2, 0, 0], [0.2, 0.0, 1.0], 10.0),
}


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("case", sorted(CONVERTED))
def test_converted_systems_in_any_state_order_land_within_1e6(case, method):
    """Plan.simulate integrates the original system segment by segment: no integrator step straddles the
    jumps of the piecewise inputs (in one go, the trailer's piecewise plan missed by up to 1e-6)."""
    make, q0, qf, T = CONVERTED[case]
    system = make()
    plan = steer(system, q0, qf, T, method=method)
    run = plan.simulate()
    assert run.completed and run.time[0] == 0.0 and run.time[-1] == T, run.message
    assert np.all(np.diff(run.time) > 0), "the joins between segments appear once"
    miss = np.max(np.abs(run.states[-1] - np.asarray(qf, dtype=float)))
    assert miss < 1e-6, f"{case}, {method}: integrating the system misses qf by {miss:.3g}"
    planned = plan.states(run.time)
    assert np.max(np.abs(run.states - planned)) < 1e-6, f"{case}, {method}: the run leaves the planned path"
    assert plan.inputs(run.time).shape == (len(run.time), system.m), "inputs(t) has shape (len(t), m)"


def test_plan_simulate_open_loop_replays_inputs_of_time():
    make, q0, qf, T = CONVERTED["trailer, states (theta1, x, theta, phi, y)"]
    plan = steer(make(), q0, qf, T, method="piecewise")
    run = plan.simulate(open_loop=True)
    miss = np.max(np.abs(run.states[-1] - np.asarray(qf)))
    assert run.completed and miss < 1e-6, f"open loop v(t): misses qf by {miss:.3g} ({run.message})"
    inside = ~np.isin(run.time, plan.breakpoints)  # at a join v(t) jumps: the run keeps the segment's end
    assert np.allclose(run.inputs[inside], plan.inputs(run.time[inside]), atol=1e-9), "the run used v(t)"
    assert len(run.time) == 8 * 50 + 1, f"8 segments of 51 samples, joins once: {len(run.time)}"
    with pytest.raises(nh.errors.ArgumentError, match="points_per_segment"):
        plan.simulate(points_per_segment=1)


@pytest.mark.parametrize("method", METHODS)
def test_open_loop_inputs_of_time_land_within_1e6(method):
    """plan.inputs(t) depends on time only: integrate the car with it (scipy, a callable)."""
    car = nh.models.kinematic_car(1.0)
    q0, qf, T = np.zeros(4), np.array([0.5, 1.0, 0.0, 0.0]), 10.0
    plan = steer(car, q0, qf, T, method=method)
    run = nh.simulation.simulate(car, q0, T, plan.input_function(), rtol=RTOL, atol=ATOL, solver="scipy")
    miss = np.max(np.abs(run.states[-1] - qf))
    assert miss < 1e-6, f"{method}: open-loop inputs of time miss qf by {miss:.3g}"
    t = np.linspace(0, T, 7)
    assert plan.inputs(t).shape == (7, car.m), "inputs(t) has shape (len(t), m)"
    assert plan.states(t).shape == (7, car.n), "states(t) has shape (len(t), n)"
    assert np.allclose(plan.states([0.0])[0], q0), "the plan starts at q0"


@settings(max_examples=25, deadline=None)
@given(
    st.lists(st.floats(-2, 2), min_size=6, max_size=6),
    st.lists(st.floats(-2, 2), min_size=6, max_size=6),
    st.sampled_from(METHODS),
)
def test_hypothesis_chained_forms_land_exactly(x0, xf, method):
    chained = nh.forms.chained_form((2, 2, 1))
    plan = steer(chained, x0, xf, 4.0, method=method)
    error = np.max(np.abs(plan.chained_states([4.0])[0] - np.asarray(xf)))
    assert error < 1e-8 * (1 + np.max(np.abs(xf))), f"{method}: misses xf by {error:.3g}"
    u = plan.chained_inputs(np.linspace(0, 4.0, 50))
    assert np.all(np.isfinite(u)), "finite inputs"


@pytest.mark.parametrize("method", ["piecewise", "polynomial"])
def test_a_tiny_change_of_x1_gets_the_default_excursion(method):
    """x1 moving by 3.4e-8 while a chain must move by 1 (found by hypothesis): without an excursion the
    generator input is too small to steer the chains, so the default excursion takes x1 out and back."""
    chained = nh.forms.chained_form((2, 2, 1))
    xf = np.array([3.398270687816864e-08, 0.0, 0.0, 0.0, 1.0, 0.0])
    plan = steer(chained, np.zeros(6), xf, 4.0, method=method)
    error = np.max(np.abs(plan.chained_states([4.0])[0] - xf))
    assert error < 1e-8, f"{method}: misses xf by {error:.3g}"
    peak = np.max(np.abs(plan.chained_inputs(np.linspace(0, 4.0, 200))))
    assert peak < 10.0, f"{method}: the excursion keeps the inputs moderate; peak {peak:.3g}"
    with pytest.raises(nh.errors.ArgumentError, match="try another excursion"):
        steer(chained, np.zeros(6), xf, 4.0, method="piecewise", excursion=0.0)  # an explicit 0 is kept


def test_the_plan_reports_its_cost():
    plan = steer(nh.models.kinematic_car(1.0), np.zeros(4), [0, 1.0, 0, 0], 12.0, method="sinusoids")
    summary = plan.summary()
    assert set(summary) == {"method", "duration", "l2_norm", "peak_input", "landing_error"}, summary
    assert summary["duration"] == 12.0, summary
    t, w = plan._quadrature()
    v = plan.inputs(t)
    assert np.isclose(summary["l2_norm"], np.sqrt(np.sum(w * np.sum(v**2, axis=1)))), "L2 norm by quadrature"
    fine = np.abs(plan.inputs(np.linspace(0, 12.0, 20001))).max()
    assert abs(summary["peak_input"] - fine) < 1e-3 * fine, f"peak {summary['peak_input']} vs {fine}"


def test_murray_sastry_gain():
    for k, a, omega in ((1, 1.0, 2.0), (2, 0.5, 3.0), (3, 2.0, 1.0)):
        expected = (a / (2 * omega)) ** k * (2 * np.pi / omega) / factorial(k)
        assert np.isclose(sinusoid_gain(k, a, omega), expected, rtol=1e-12), f"k = {k}"


def test_sinusoids_return_the_levels_above_each_step():
    """Step k of the sinusoid method brings x1 and the levels above k back (Murray-Sastry)."""
    chained = nh.forms.chained_form((4,))
    plan = steer(chained, np.zeros(5), [0, 0, 0, 0, 1.0], 6.0, method="sinusoids")
    assert len(plan.segments) == 1, "only the step for level 3 is needed"
    segment = plan.segments[0]
    end = np.array([s(segment.duration) for s in segment.states])
    assert np.max(np.abs(end[:4])) < 1e-12, f"x1 and the levels above return: {end[:4]}"


def test_errors():
    car = nh.models.kinematic_car(1.0)
    with pytest.raises(nh.errors.ArgumentError, match="method"):
        steer(car, np.zeros(4), np.ones(4) * 0.1, 5.0, method="bang-bang")
    with pytest.raises(nh.SingularConfigurationError, match=r"cos\(theta\)"):
        steer(car, np.zeros(4), [0, 0, np.pi / 2, 0], 5.0)
    with pytest.raises(nh.errors.ArgumentError, match="inputs"):
        steer(nh.DriftlessSystem(*_three_inputs()), np.zeros(3), np.ones(3), 1.0)


def _three_inputs():
    import sympy as sp

    a, b, c = sp.symbols("a b c", real=True)
    return (a, b, c), [[1, 0, 0], [0, 1, 0], [0, 0, 1]]


# ---------------------------------------------------------------------------- python-control flatsys
def test_flatsys_point_to_point_with_bases():
    import control.flatsys as fs

    flat = flat_system(nh.forms.chained_form((3,)))
    x0, xf = np.zeros(4), np.array([2.0, 0.0, 0.0, 1.0])
    for basis in (fs.PolyFamily(8), fs.BezierFamily(8, 2.0)):
        traj = fs.point_to_point(flat, 2.0, x0, [1.0, 0.0], xf, [1.0, 0.0], basis=basis)
        x, u = traj.eval([0.0, 2.0])
        assert np.allclose(x[:, 0], x0) and np.allclose(x[:, -1], xf), f"{type(basis).__name__}: {x[:, -1]}"


def test_flatsys_with_cost_and_constraints():
    import control.flatsys as fs
    from scipy.optimize import LinearConstraint

    flat = flat_system(nh.forms.chained_form((3,)))
    x0, xf, T = np.zeros(4), np.array([3.0, 0.0, 0.0, 1.0]), 3.0
    timepts = np.linspace(0, T, 20)
    bound = LinearConstraint(np.hstack([np.zeros((1, 4)), [[0.0, 1.0]]]), -2.0, 2.0)  # |u2| <= 2
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = fs.point_to_point(
            flat,
            timepts,
            x0,
            [1.0, 0.0],
            xf,
            [1.0, 0.0],
            basis=fs.PolyFamily(10, T),
            integral_cost=lambda x, u: float(u @ u),
            trajectory_constraints=[(LinearConstraint, bound.A, bound.lb, bound.ub)],
        )
    assert traj.success, traj.message
    x, u = traj.eval(timepts)
    assert np.allclose(x[:, -1], xf, atol=1e-6), f"lands on xf: {x[:, -1]}"
    assert np.max(np.abs(u[1])) <= 2.0 + 1e-6, (
        f"|u2| <= 2 at the collocation points; got {np.abs(u[1]).max()}"
    )
    free = fs.point_to_point(flat, T, x0, [1.0, 0.0], xf, [1.0, 0.0], basis=fs.PolyFamily(10, T))
    assert np.abs(free.eval(timepts)[1][1]).max() > 2.0, (
        "without cost and bound the same basis exceeds the bound"
    )
    run = nh.simulation.simulate(
        nh.forms.chained_form((3,)),
        x0,
        T,
        lambda t, x: traj.eval([t])[1][:, 0],
        rtol=RTOL,
        atol=ATOL,
        solver="scipy",
    )
    assert np.max(np.abs(run.states[-1] - xf)) < 1e-6, f"integrated: {run.states[-1]}"


def test_flat_system_of_a_power_form_round_trips():
    flat = flat_system(nh.forms.power_form((2, 2, 1)))
    rng = np.random.default_rng(0)
    for _ in range(5):
        p, u = rng.normal(size=6), rng.normal(size=4)
        u[0] = 1.0 + abs(u[0])
        x, v = flat.reverse(flat.forward(p, u))
        assert np.allclose(x, p) and np.allclose(v, u), "reverse(forward(x, u)) = (x, u)"


def test_flatsys_point_to_point_on_a_power_form():
    """A power form's adapter: python-control's point_to_point lands, and so does the integrated form."""
    import control.flatsys as fs

    power = nh.forms.power_form((2, 2, 1))
    flat = flat_system(power)
    x0, xf, T = np.zeros(6), np.array([2.0, 0.3, -0.2, 0.1, 0.05, 0.2]), 2.0
    u0 = [1.0, 0.0, 0.0, 0.0]
    traj = fs.point_to_point(flat, T, x0, u0, xf, u0, basis=fs.PolyFamily(10, T))
    x, _ = traj.eval([0.0, T])
    assert np.allclose(x[:, 0], x0, atol=1e-9) and np.allclose(x[:, -1], xf, atol=1e-9), f"ends {x[:, -1]}"
    run = nh.simulation.simulate(
        power, x0, T, lambda t, z: traj.eval([t])[1][:, 0], rtol=RTOL, atol=ATOL, solver="scipy"
    )
    assert np.max(np.abs(run.states[-1] - xf)) < 1e-6, f"integrated power form: {run.states[-1]}"


def test_steer_flat_lands_the_car():
    car = nh.models.kinematic_car(1.0)
    q0, qf, T = np.zeros(4), np.array([4.0, 1.0, 0.0, 0.0]), 4.0
    plan = steer_flat(car, q0, qf, T)
    assert plan.method == "flatness" and plan.landing_error() < 1e-9, plan.landing_error()
    run = nh.simulation.simulate(car, q0, T, plan.input_function(), rtol=RTOL, atol=ATOL, solver="scipy")
    assert np.max(np.abs(run.states[-1] - qf)) < 1e-6, f"integrated: {run.states[-1]}"
    with pytest.raises(nh.errors.ArgumentError, match="u1 != 0"):
        steer_flat(car, q0, [0, 1.0, 0, 0], T)


# ---------------------------------------------------------------------------- path following
def test_path_following_converges_to_the_helix():
    helix = HelixPath(radius=1.0, wavenumber=0.5)
    follower = PathFollower(helix, speed=0.5)
    run = follower.simulate([0, 1.5, 0.5, 0, 0, 0], 40.0, timepts=np.linspace(0, 40, 81))
    assert run.status == "completed", run.message
    distance = helix.distance(run.states[:, :3])
    assert distance[0] > 0.5 and distance[-1] < 1e-6, f"distance {distance[0]:.3g} -> {distance[-1]:.3g}"
    assert np.all(np.diff(distance[::10]) < 0), "the distance decreases"
    lam = run.states[:, 6]
    assert np.max(np.abs(lam[-10:] - helix.closest_parameter(run.states[-10:, :3]))) < 1e-5, "lambda abeam"
    speed = np.linalg.norm(np.gradient(run.states[:, :3], run.time, axis=0), axis=1)
    assert np.allclose(speed[5:-5], 0.5, atol=1e-3), "the vehicle keeps its surge speed"
    assert np.max(np.abs(run.states[:, 3])) < 1e-9, "the roll stays at zero"
    faster = follower.simulate([0, 1.5, 0.5, 0, 0, 0], 40.0, V=1.0)
    assert helix.distance(faster.states[-1, :3]) < 1e-6, "a new speed without recompiling"


def test_the_helix_as_a_reference_for_tracking():
    helix = HelixPath(radius=1.0, wavenumber=0.5)
    reference = helix.reference(0.5)
    t = np.linspace(0, 10, 11)
    q = reference.original_states(t)
    assert np.max(helix.distance(q[:, :3])) < 1e-12, "the reference lies on the path"
    speed = np.linalg.norm(np.gradient(q[:, :3], t, axis=0), axis=1)
    assert np.allclose(speed[1:-1], 0.5, rtol=2e-2), f"travelled at 0.5 m/s: {speed}"
