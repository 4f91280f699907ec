"""The torpedo's 6-DOF dynamics: energy identities, actuators, steady states, the reference simulator."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import brentq

import nonholonomic as nh
from nonholonomic.core.errors import ArgumentError
from nonholonomic.dynamics import coriolis, damping, equations, mass, restoring
from nonholonomic.dynamics import rhs as compiled
from nonholonomic.dynamics.parameters import TorpedoParameters

DATA = Path(__file__).parent / "data"
P0 = TorpedoParameters()

velocities = st.lists(st.floats(-3.0, 3.0, allow_nan=False), min_size=6, max_size=6).map(np.array)
nonzero_velocities = velocities.filter(lambda nu: np.linalg.norm(nu) > 1e-3)


def reference(tag: str) -> np.ndarray:
    return np.loadtxt(DATA / f"torpedo_reference_dt{tag}.csv", delimiter=",")


@pytest.fixture(scope="module")
def auv():
    return nh.dynamics.torpedo()


@pytest.fixture(scope="module")
def steps_run(auv):
    ref = reference("0p02")
    return auv.simulate(nh.dynamics.reference_steps(), 120.0, timepts=ref[:, 0])


# ----------------------------------------------------------------------------- mass
def test_mass_matrices_symmetric_positive_definite(auv):
    for M in (auv.M_RB, auv.M_A, auv.M):
        assert np.allclose(M, M.T)
        assert np.linalg.eigvalsh(M).min() > 0


def test_rigid_body_mass_is_the_parallel_axis_shift():
    m, (ix, iy, iz) = P0.mass, P0.inertia
    r = np.array(P0.r_bg)
    S = mass.skew(r)
    M = mass.rigid_body_mass_matrix(P0)
    assert np.allclose(M[:3, :3], m * np.eye(3))
    assert np.allclose(M[:3, 3:], -m * S)
    assert np.allclose(M[3:, 3:], np.diag([ix, iy, iz]) - m * S @ S)
    assert math.isclose(m, 4 / 3 * math.pi * P0.rho * 0.8 * 0.095**2)


@given(st.floats(0.02, 0.98))
def test_lamb_factors_between_the_slender_body_and_the_sphere(ratio):
    k1, k2, kp = mass.lamb_k_factors(1.0, ratio)
    # a slender spheroid has k1 -> 0, k2 -> 1; the sphere k1 = k2 = 1/2, k' = 0
    assert 0 < k1 < 0.5 < k2 < 1
    assert 0 <= kp < 1
    k1b, k2b, kpb = mass.lamb_k_factors(1.0, min(ratio + 0.01, 0.99))
    assert k1b > k1 and k2b < k2 and kpb < kp  # monotone towards the sphere


def test_lamb_factors_limits():
    k1, k2, kp = mass.lamb_k_factors(1.0, 0.9999)
    assert abs(k1 - 0.5) < 1e-3 and abs(k2 - 0.5) < 1e-3 and kp < 1e-3
    k1, k2, _ = mass.lamb_k_factors(1.0, 0.001)
    assert k1 < 1e-4 and abs(k2 - 1) < 1e-4


# ----------------------------------------------------------------------------- Coriolis
def test_symbolic_coriolis_is_skew_for_a_general_symmetric_mass_matrix():
    entries = sp.symbols("m0:21", real=True)
    M = sp.zeros(6, 6)
    k = 0
    for i in range(6):
        for j in range(i, 6):
            M[i, j] = M[j, i] = entries[k]
            k += 1
    C = coriolis.kirchhoff_coriolis(M)
    nu = coriolis.velocity_symbols()
    assert sp.expand(C + C.T) == sp.zeros(6, 6)
    assert sp.expand((nu.T * C * nu)[0, 0]) == 0


@given(velocities)
def test_numeric_coriolis_equals_the_symbolic_derivation(nu):
    for M in (mass.rigid_body_mass_matrix(P0), mass.added_mass_matrix(P0)):
        symbolic = coriolis.kirchhoff_coriolis(sp.Matrix(M))
        values = dict(zip(coriolis.velocity_symbols(), nu))
        expected = np.array(symbolic.subs(values), dtype=float)
        assert np.allclose(coriolis.coriolis_matrix(M, nu), expected, atol=1e-12)


@given(velocities)
def test_coriolis_matrices_skew_and_workless(nu):
    C_RB = coriolis.coriolis_matrix(mass.rigid_body_mass_matrix(P0), nu)
    C_A = coriolis.coriolis_matrix(mass.added_mass_matrix(P0), nu)
    for C in (C_RB, C_A, coriolis.without_munk_terms(C_A)):
        assert np.allclose(C, -C.T)
        assert abs(nu @ C @ nu) < 1e-9 * (1 + nu @ nu)


@given(velocities)
def test_rigid_body_coriolis_is_newton_euler(nu):
    # m (w x v + w x (w x r_g)) and w x (I_o w) + m r_g x (w x v): the Newton-Euler equations in the CO
    v, w = nu[:3], nu[3:]
    m, r = P0.mass, np.array(P0.r_bg)
    I_o = mass.rigid_body_mass_matrix(P0)[3:, 3:]
    force = m * (np.cross(w, v) + np.cross(w, np.cross(w, r)))
    moment = np.cross(w, I_o @ w) + m * np.cross(r, np.cross(w, v))
    C = coriolis.coriolis_matrix(mass.rigid_body_mass_matrix(P0), nu)
    assert np.allclose(C @ nu, np.concatenate([force, moment]), atol=1e-9)


# ----------------------------------------------------------------------------- dissipation
@given(nonzero_velocities)
def test_damping_dissipates(nu):
    D = damping.linear_damping_matrix(nu, P0)
    assert nu @ D @ nu > 0
    hydro = damping.cross_flow_drag(nu, P0) + damping.lift_and_drag(nu, P0)
    assert nu @ hydro <= 1e-12  # cross-flow drag and the hull's lift and drag never add energy
    assert nu @ (hydro - D @ nu) < 0


@given(st.floats(-1.0, 1.0), st.floats(-1.4, 1.4), velocities)
def test_restoring_forces_are_the_gradient_of_the_potential(phi, theta, nu):
    # d/dt V(phi, theta) along eta' = J nu equals nu . g(eta)
    eta = np.array([0, 0, 0, phi, theta, 0.0])
    rates = equations.euler_kinematics(eta, nu)[3:5]
    h = 1e-6

    def V(f, t):
        return restoring.restoring_potential(f, t, P0)

    dV = (V(phi + h, theta) - V(phi - h, theta)) / (2 * h) * rates[0]
    dV += (V(phi, theta + h) - V(phi, theta - h)) / (2 * h) * rates[1]
    assert math.isclose(dV, nu @ restoring.restoring_forces(phi, theta, P0), rel_tol=1e-5, abs_tol=1e-6)


def test_unforced_motion_loses_energy(auv):
    rng = np.random.default_rng(7)
    M = auv.M
    for _ in range(3):
        nu0 = rng.normal(size=6) * np.array([1.0, 0.3, 0.3, 0.5, 0.3, 0.3])
        eta0 = np.array([0, 0, 0, rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), 0.0])
        run = auv.simulate(np.zeros(5), 20.0, eta0=eta0, nu0=nu0, timepts=np.linspace(0, 20, 201))
        E = 0.5 * np.einsum("ti,ij,tj->t", run.nu, M, run.nu) + np.array(
            [restoring.restoring_potential(f, t, P0) for f, t in run.eta[:, 3:5]]
        )
        assert np.all(np.diff(E) <= 1e-9 * E[0]), "the energy of unforced motion must not grow"
        assert E[-1] < 0.5 * E[0]


# ----------------------------------------------------------------------------- compiled versus numpy
states = st.tuples(
    st.lists(st.floats(-1.2, 1.2), min_size=17, max_size=17),
    st.floats(-1525, 1525),
    st.lists(st.floats(-0.5, 0.5), min_size=4, max_size=4),
    st.floats(-1525, 1525),
    st.booleans(),
    st.floats(0.0, 1.0),
    st.floats(-math.pi, math.pi),
)


@given(states)
def test_compiled_rhs_equals_the_matrix_form(case):
    y, rpm, commands, n_c, munk, speed, direction = case
    y = np.array(y)
    y[6] += 1.5
    y[16] = rpm
    controls = np.array([*commands, n_c])
    par = TorpedoParameters(munk_terms=munk).with_current(speed, direction)
    out = np.empty(17)
    compiled.rhs(0.0, y, compiled.parameter_vector(par, controls), out)
    expected = equations.state_derivative(y, controls, par)
    assert np.allclose(out, expected, rtol=1e-12, atol=1e-12)


# ----------------------------------------------------------------------------- actuators
def test_actuators_first_order_lag_and_limits(auv):
    T_d, T_n = P0.fin_time_constant, P0.propeller.time_constant
    cmd = np.array([0.1, -0.2, 0.05, 0.2, 1000.0])
    run = auv.simulate(cmd, 0.5, timepts=[0.0, T_d, 0.5])
    assert np.allclose(run.fins[1], cmd[:4] * (1 - math.exp(-1)), rtol=1e-6)
    assert math.isclose(run.rpm[1], 1000.0 * (1 - math.exp(-T_d / T_n)), rel_tol=1e-6)
    # a command beyond the limit (possible inside a closed loop) is saturated in the model
    y = np.zeros(17)
    dy = equations.state_derivative(y, [1.0, -1.0, 0, 0, 5000.0], P0)
    assert np.allclose(dy[12:14], [P0.fin_limit / T_d, -P0.fin_limit / T_d])
    assert math.isclose(dy[16], P0.propeller.n_max / T_n)
    out = np.empty(17)
    compiled.rhs(0.0, y, compiled.parameter_vector(P0, [1.0, -1.0, 0, 0, 5000.0]), out)
    assert np.allclose(out, dy)


def test_fin_signs_follow_the_reference():
    tau = nh.dynamics.fin_forces([2.0, 0, 0, 0, 0, 0], nh.dynamics.rudder_and_planes(0.1, 0.0, 0.0)[:4])
    assert tau[1] < 0 and tau[5] > 0 and abs(tau[3]) < 1e-12  # rudders: starboard turn, tail pushed to port
    tau = nh.dynamics.fin_forces([2.0, 0, 0, 0, 0, 0], nh.dynamics.rudder_and_planes(0.0, -0.1, 0.0)[:4])
    assert tau[2] > 0 and tau[4] > 0 and abs(tau[3]) < 1e-12  # negative stern planes: nose up
    tau = nh.dynamics.fin_forces([2.0, 0, 0, 0, 0, 0], [0.1, 0.1, 0.1, 0.1])
    assert tau[3] < 0 and np.allclose(tau[[1, 2, 4, 5]], 0, atol=1e-12)  # equal deflections: pure roll


# ----------------------------------------------------------------------------- steady states
def test_steady_surge_balances_thrust_and_drag(auv):
    def surge_force(u):
        nu = np.array([u, 0, 0, 0, 0, 0])
        return (
            nh.dynamics.propeller_forces(u, 1525.0, P0)[0]
            + damping.lift_and_drag(nu, P0)[0]
            - damping.linear_damping_matrix(nu, P0)[0, 0] * u
        )

    u_star = brentq(surge_force, 0.5, 5.0)
    run = auv.simulate([0, 0, 0, 0, 1525.0], 150.0, timepts=[0.0, 150.0])
    assert math.isclose(run.nu[-1, 0], u_star, rel_tol=1e-6)
    assert 2.4 < u_star < 2.7  # "2.5 m/s at 1525 rpm"
    # the propeller's torque heels the vehicle until the pendulum moment W z_g sin(phi) balances it
    K = nh.dynamics.propeller_forces(u_star, 1525.0, P0)[3]
    assert math.isclose(math.sin(run.eta[-1, 3]), K / (P0.weight * P0.r_bg[2]), rel_tol=1e-4)


def test_rudder_step_slips(auv):
    # the claim: a rudder step at 1525 rpm gives v ~ -0.19 m/s at ~2.5 m/s (sideslip ~ 4 deg)
    run = auv.simulate(
        nh.dynamics.rudder_and_planes(math.radians(5), 0.0, 1525.0), 100.0, timepts=[0, 90, 100]
    )
    u, v = run.nu[-1, 0], run.nu[-1, 1]
    assert np.allclose(run.nu[-1], run.nu[-2], atol=1e-6), "steady turn"
    assert -0.2 < v < -0.17 and 2.45 < u < 2.6
    assert 3.5 < -math.degrees(run.sideslip[-1]) < 4.5
    dy = auv.derivative(run.states[-1], run.inputs[-1])
    assert np.abs(dy[6:12]).max() < 1e-6


# ----------------------------------------------------------------------------- the reference simulator
@pytest.mark.parametrize("t", [10, 30, 60, 120])
def test_agrees_with_the_reference_simulator(steps_run, t):
    ref = reference("0p02")
    i = int(np.flatnonzero(ref[:, 0] == t)[0])
    distance = steps_run.distance[i]
    position_error = np.linalg.norm(steps_run.eta[i, :3] - ref[i, 1:4])
    assert position_error < 0.01 * distance, f"position differs by {position_error:.3g} m at {t} s"
    assert np.abs(steps_run.eta[i, 3:] - ref[i, 4:7]).max() < 0.03
    assert np.abs(steps_run.nu[i] - ref[i, 7:13]).max() < 0.01


def test_remaining_differences_are_the_reference_euler_error(auv):
    # ten times smaller Euler steps bring the reference ten times closer: its error is first order
    coarse, fine = reference("0p02"), reference("0p002")
    run = auv.simulate(nh.dynamics.reference_steps(), 120.0, timepts=coarse[:, 0])
    for i in (10, 30, 60, 120):
        e_coarse = np.linalg.norm(run.eta[i, :3] - coarse[i, 1:4])
        e_fine = np.linalg.norm(run.eta[i, :3] - fine[i, 1:4])
        assert 0.05 < e_fine / e_coarse < 0.2
        a_coarse = np.abs(run.eta[i, 3:] - coarse[i, 4:7]).max()
        a_fine = np.abs(run.eta[i, 3:] - fine[i, 4:7]).max()
        assert 0.05 < a_fine / a_coarse < 0.2


# ----------------------------------------------------------------------------- current
def test_drifts_with_the_current():
    vehicle = nh.dynamics.torpedo(current_speed=0.5, current_direction=math.radians(30))
    c = 0.5 * np.array([math.cos(math.radians(30)), math.sin(math.radians(30)), 0.0])
    run = vehicle.simulate(np.zeros(5), 30.0, nu0=[*c, 0, 0, 0], timepts=[0.0, 30.0])
    assert np.allclose(run.eta[-1, :3], 30 * c, atol=1e-8)
    assert np.allclose(run.relative_velocity[-1], 0, atol=1e-10)


def test_current_changes_the_ground_track_not_the_water_track(auv):
    drift = auv.with_current(0.3, math.pi / 2)
    still = auv.simulate([0, 0, 0, 0, 1525.0], 60.0, timepts=[0.0, 60.0])
    moved = drift.simulate([0, 0, 0, 0, 1525.0], 60.0, timepts=[0.0, 60.0], nu0=[0, 0.3, 0, 0, 0, 0])
    assert np.allclose(moved.relative_velocity[-1], still.nu[-1, :3], atol=1e-6)
    # a uniform, constant current is a Galilean change of frame: the same motion, carried along
    assert np.allclose(moved.eta[-1], still.eta[-1] + [0, 0.3 * 60, 0, 0, 0, 0], atol=1e-5)


def test_relative_velocity_of_a_run_is_the_current_velocity_of_each_sample():
    rng = np.random.default_rng(7)
    vehicle = nh.dynamics.torpedo(current_speed=0.4, current_direction=2.0)
    run = vehicle.simulate(np.zeros(5), 1.0, timepts=[0.0, 1.0])
    T = 50
    run.time = np.linspace(0.0, 1.0, T)
    run.states = np.zeros((T, 17))
    run.states[:, 3:6] = rng.uniform([-1.0, -1.4, -np.pi], [1.0, 1.4, np.pi], size=(T, 3))
    run.states[:, 6:12] = rng.uniform(-2, 2, size=(T, 6))
    one_by_one = np.array(
        [
            run.nu[i, :3] - equations.current_velocity(run.eta[i], run.nu[i], vehicle.parameters)[0][:3]
            for i in range(T)
        ]
    )
    assert np.allclose(run.relative_velocity, one_by_one, atol=1e-14)


# ----------------------------------------------------------------------------- bad input and stops
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"controls": [0, 0, 0, 0]}, "last axis has 5 entries"),
        ({"controls": [0, 0, 0, float("nan"), 1000]}, "finite"),
        ({"controls": [0, 0, 0, 0, 2000]}, "propeller's limit"),
        ({"controls": [0.5, 0, 0, 0, 1000]}, "fin limit"),
        ({"t_final": -1.0}, "t_final"),
        ({"timepts": [0.0, 20.0]}, "timepts"),
        ({"eta0": [0, 0, 0]}, "eta0"),
        ({"nu0": [0, 0, 0, 0, 0, float("inf")]}, "finite"),
        ({"eta0": [0, 0, 0, 0, math.pi / 2, 0]}, "singular"),
        ({"actuators0": [0, 0, 0, 0, -1600]}, "propeller's limit"),
    ],
)
def test_bad_input_is_refused(auv, kwargs, match):
    arguments = {"controls": [0, 0, 0, 0, 1000.0], "t_final": 10.0, **kwargs}
    with pytest.raises(ArgumentError, match=match):
        auv.simulate(arguments.pop("controls"), arguments.pop("t_final"), **arguments)


def test_bad_schedules_are_refused():
    with pytest.raises(ArgumentError, match="starting at 0"):
        nh.dynamics.ControlSchedule(np.array([1.0, 2.0]), np.zeros((2, 5)))
    with pytest.raises(ArgumentError, match="one row"):
        nh.dynamics.ControlSchedule(np.array([0.0, 2.0]), np.zeros((3, 5)))
    with pytest.raises(ArgumentError, match="strictly increasing"):
        nh.dynamics.ControlSchedule(np.array([0.0, 2.0, 1.0]), np.zeros((3, 5)))


def test_pitching_through_the_euler_singularity_stops_the_run(auv):
    run = auv.simulate(np.zeros(5), 5.0, eta0=[0, 0, 0, 0, 1.3, 0], nu0=[0, 0, 0, 0, 3.0, 0])
    assert run.status == "singular"
    assert "Euler-angle singularity" in run.message
    assert run.event_time < 1.0 and abs(math.cos(run.eta[-1, 4])) < 1.1e-3
