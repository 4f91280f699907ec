"""Kinematic controllers on the dynamic torpedo: the generated outer law, the inner loop, measured slip."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic.core.errors import ArgumentError, ArgumentTypeError
from nonholonomic.dynamics import rhs as compiled
from nonholonomic.dynamics.inner_loop import inner_commands, inner_parameter_vector
from nonholonomic.dynamics.kinematic_control import simulate_kinematic_control, torpedo_reference
from nonholonomic.dynamics.kinematic_loop import OBSERVATION_NAMES, compiled_kinematic_loop
from nonholonomic.dynamics.parameters import TorpedoParameters
from nonholonomic.robustness import Perturbation

P0 = TorpedoParameters()
REF = torpedo_reference(1.5, 3.0, 60.0)


def law_a():
    return nh.scenarios.scenario_a(poles=[-0.5] * 6).controller


def law_b():
    return nh.scenarios.scenario_b(poles=[-0.5] * 8).controller


def start(V):
    return {
        "eta0": [0.0, 2.0, 0.0, 0.0, 0.0, 0.0],
        "nu0": [V, 0, 0, 0, 0, 0],
        "actuators0": [0, 0, 0, 0, 600 * V],
    }


CASES = {
    "A": (law_a, REF),
    "B": (law_b, REF),
    "C": (lambda: nh.scenarios.scenario_c().controller, None),
    "D": (lambda: nh.scenarios.scenario_d().controller, None),
}


@pytest.mark.parametrize("case", CASES)
def test_outer_law_commands_what_the_kinematic_loop_applies(case):
    # the generated command kernel, at the kinematic closed loop's own states, gives its inputs v
    make, reference = CASES[case]
    law = make()
    params = {"V": 1.5, "a": 3.0} if reference is not None else None
    q0 = [0.0, 2.0, 0.0, 0.0, 0.0, 0.0] if reference is not None else [-3.0, 2.0, 1.0, 0.0, 0.0, 0.3]
    kin = nh.closed_loop.simulate_closed_loop(
        law,
        "original",
        q0,
        10.0,
        reference=reference,
        reference_parameters=params,
        timepts=np.linspace(0, 10, 11),
    )
    loop = compiled_kinematic_loop(law, reference)
    outer = [*law.gain_values().values()]
    if reference is not None:
        values = {"V": 1.5, "a": 3.0, "lam": 60.0, "depth": 0.0}
        outer += [values[n] for n in loop.reference_parameter_names]
    p = np.concatenate([compiled.parameter_vector(P0), inner_parameter_vector(P0), outer])
    out = np.empty(len(OBSERVATION_NAMES))
    for i, t in enumerate(kin.time):
        y = np.zeros(loop.n)
        y[:6] = kin.states[i, :6]
        y[17 : 17 + loop.n_compensator] = kin.states[i, 6:]
        loop.observe(t, y, p, out)
        assert np.allclose(out[:4], kin.inputs[i], rtol=1e-9, atol=1e-9)
        if reference is not None:
            assert np.allclose(out[10:16], kin.reference_original_states[i], atol=1e-9)


commands = st.tuples(
    st.lists(st.floats(-0.6, 0.6), min_size=17, max_size=17),
    st.floats(-0.5, 3.0),
    st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4),
    st.lists(st.floats(-3.0, 3.0), min_size=4, max_size=4),
)


@given(commands)
def test_inner_loop_never_commands_beyond_the_limits(case):
    y, u, c, z = case
    y = np.array(y)
    y[6] = u
    y[16] = 600 * u
    p = np.concatenate([compiled.parameter_vector(P0), inner_parameter_vector(P0)])
    k = inner_commands(y, p, compiled.N_PARAMETERS, *c, *z)
    assert np.all(np.abs(k[:4]) <= P0.fin_limit * (1 + 1e-12))
    assert abs(k[4]) <= P0.propeller.n_max
    assert all(math.isfinite(v) for v in k)


def test_inner_loop_holds_a_commanded_straight_run():
    # the law for the origin is not used here: a constant command through a schedule-free run
    law = law_a()
    run = simulate_kinematic_control(law, 60.0, reference=REF, reference_parameters={"a": 0.0}, **start(1.5))
    assert run.status == "completed"
    assert abs(run.nu[-1, 0] - 1.5) < 0.02
    assert np.abs(run.nu[-1, 3:]).max() < 1e-3
    assert np.linalg.norm(run.eta[-1, :3] - run.reference_pose[-1, :3]) < 0.1


def test_tracking_holds_at_low_speed_while_the_vehicle_slips():
    run = simulate_kinematic_control(
        law_a(), 90.0, reference=REF, reference_parameters={"V": 1.5}, **start(1.5)
    )
    kin = nh.closed_loop.simulate_closed_loop(
        law_a(), "original", start(1.5)["eta0"], 90.0, reference=REF, reference_parameters={"V": 1.5},
        timepts=run.time,
    )  # fmt: skip
    m = run.metrics(kin, after=30.0)
    assert m["final error to reference (m)"] < 1.0
    assert m["max distance to kinematic run (m)"] < 1.0
    assert m["max |sideslip| (deg)"] > 3.0  # the constraint the kinematic model assumes is violated
    assert m["steering saturated (% of time)"] < 5.0


def test_tracking_breaks_when_the_path_asks_for_more_than_the_fins_give():
    run = simulate_kinematic_control(
        law_a(), 90.0, reference=REF, reference_parameters={"V": 2.5, "a": 15.0}, **start(2.5)
    )
    m = run.metrics(after=30.0)
    assert m["steering saturated (% of time)"] > 50.0
    assert m["final error to reference (m)"] > 10.0


def test_bad_arguments():
    with pytest.raises(ArgumentError, match="vehicle"):
        simulate_kinematic_control(law_a(), 1.0, reference=REF, vehicle="remus")
    with pytest.raises(ArgumentError, match="reference_parameters"):
        simulate_kinematic_control(law_a(), 1.0, reference=REF, reference_parameters={"b": 1.0})
    with pytest.raises(ArgumentError, match="propeller's limit"):
        simulate_kinematic_control(law_a(), 1.0, reference=REF, actuators0=[0, 0, 0, 0, 9000])
    with pytest.raises(ArgumentError, match="t_final"):
        simulate_kinematic_control(law_a(), 0.0, reference=REF)


# --------------------------------------------------------------------------- the sampled outer loop
def _gap(run, continuous):
    "Largest pose difference of a sampled run to the continuous one at the sampled run's times."
    cont = np.column_stack([np.interp(run.time, continuous.time, continuous.eta[:, j]) for j in range(6)])
    return float(np.abs(run.eta - cont).max())


@pytest.mark.parametrize("law", [law_a, law_b], ids=["A", "B (compensator)"])
def test_sampling_without_noise_converges_to_the_continuous_loop(law):
    continuous = simulate_kinematic_control(law(), 40.0, reference=REF, **start(1.5))
    gaps = []
    for h in (0.1, 0.02, 0.005):
        run = simulate_kinematic_control(
            law(), 40.0, reference=REF, perturbation=Perturbation(period=h), **start(1.5)
        )
        assert run.status == "completed", run.message
        assert np.allclose(run.time, np.arange(run.time.size) * 0.1)  # the samples nearest every 0.1 s
        gaps.append(_gap(run, continuous))
    # holding the commands is a first-order perturbation of the loop: a quarter of the period, about a quarter
    # of the gap
    assert gaps[2] < 1e-3, gaps
    assert 2.0 < gaps[0] / gaps[1] < 8.0 and 2.0 < gaps[1] / gaps[2] < 8.0, gaps


def test_measurement_noise_grows_the_ultimate_bound_and_is_reproducible():
    def tail_error(sigma, seed=5):
        run = simulate_kinematic_control(
            law_a(), 60.0, reference=REF, perturbation=Perturbation(noise=sigma, period=0.05), seed=seed,
            **start(1.5),
        )  # fmt: skip
        assert run.status == "completed", run.message
        return run, run.metrics(after=30.0)["rms error to reference (m)"]

    runs = {sigma: tail_error(sigma) for sigma in (0.0, 0.05, 0.15)}
    bounds = [runs[s][1] for s in (0.0, 0.05, 0.15)]
    assert bounds[0] < bounds[1] < bounds[2], bounds
    again, _ = tail_error(0.05)
    assert np.array_equal(again.states, runs[0.05][0].states)  # the same seed: bit for bit
    assert np.array_equal(again.observations, runs[0.05][0].observations)
    other, _ = tail_error(0.05, seed=6)
    assert not np.allclose(other.states, again.states)  # another seed, another noise sequence
    # the held command is what the inner loop received: constant between samples, recorded per sample
    held = runs[0.15][0].kinematic_commands
    assert np.isfinite(held).all() and np.ptp(held[:, 0]) > 0


def test_delay_and_the_perturbations_current():
    base = dict(reference=REF, **start(1.5))
    delayed = simulate_kinematic_control(
        law_a(), 40.0, perturbation=Perturbation(period=0.05, delay=4), **base
    )
    prompt = simulate_kinematic_control(law_a(), 40.0, perturbation=Perturbation(period=0.05), **base)
    assert delayed.status == "completed" and not np.allclose(delayed.eta, prompt.eta)
    # the perturbation's NED current is the vehicle's current
    east = simulate_kinematic_control(
        law_a(), 40.0, perturbation=Perturbation(period=0.05, current=(0.0, 0.2, 0.0)), **base
    )
    vehicle = nh.dynamics.torpedo().with_current(0.2, math.pi / 2)
    sampled = Perturbation(period=0.05)
    carried = simulate_kinematic_control(law_a(), 40.0, vehicle=vehicle, perturbation=sampled, **base)
    assert np.allclose(east.eta, carried.eta, atol=1e-8)
    assert not np.allclose(east.eta, prompt.eta, atol=1e-3)


def test_sampled_bad_arguments():
    with pytest.raises(ArgumentTypeError, match="perturbation must be a Perturbation"):
        simulate_kinematic_control(law_a(), 1.0, reference=REF, perturbation={"noise": 0.1})
    with pytest.raises(ArgumentError, match="timepts"):
        simulate_kinematic_control(law_a(), 1.0, reference=REF, perturbation=Perturbation(period=0.3),
                                   timepts=[0.0, 0.5])  # fmt: skip
    with pytest.raises(ArgumentError, match="perturbation"):
        simulate_kinematic_control(
            law_a(), 1.0, reference=REF, perturbation=Perturbation(period=0.5, delay=2)
        )
    with pytest.raises(ArgumentError, match="seed"):
        simulate_kinematic_control(law_a(), 1.0, reference=REF, perturbation=Perturbation(), seed=-1)
