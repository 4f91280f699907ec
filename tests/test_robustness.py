"""The robustness laboratory: sampled-data runs against the continuous loop, seeds, measures, executors."""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic.book.scenarios import scenario_a, scenario_b
from nonholonomic.core.errors import ArgumentError, ArgumentTypeError
from nonholonomic.robustness import Perturbation, attraction_map, book_cases, monte_carlo, sweep
from nonholonomic.robustness.attraction import reference_start
from nonholonomic.robustness.metrics import decay_rate, time_to_epsilon, ultimate_bound
from nonholonomic.sim.closed_loop import simulate_batch, simulate_closed_loop
from nonholonomic.sim.result import Status


@pytest.fixture(scope="module")
def case_a():
    return book_cases(["A"])["A"].with_(t_final=10.0)


def _sampled(scenario, plant, t_final, period, **kw):
    return monte_carlo(
        scenario.controller,
        plant,
        scenario.initial_state_for(plant),
        t_final,
        reference=scenario.reference,
        reference_parameters=scenario.reference_parameters,
        initial_compensator=scenario.initial_compensator,
        perturbation=Perturbation(period=period),
        **kw,
    )


@pytest.mark.parametrize(("scenario", "plant"), [(scenario_a(), "chained"), (scenario_b(), "original")])
def test_unperturbed_sampled_loop_converges_to_the_continuous_loop_at_first_order(scenario, plant):
    t_final = 5.0
    gaps, error_gaps = [], []
    for h in (4e-3, 2e-3, 1e-3):
        sampled = _sampled(scenario, plant, t_final, h)
        assert sampled.status[0] == Status.COMPLETED, sampled.message[0]
        continuous = simulate_closed_loop(
            scenario.controller,
            plant,
            scenario.initial_state_for(plant),
            t_final,
            reference=scenario.reference,
            reference_parameters=scenario.reference_parameters,
            initial_compensator=scenario.initial_compensator,
            timepts=sampled.time,
        )
        gaps.append(np.max(np.abs(sampled.states[0] - continuous.states)))
        error_gaps.append(np.max(np.abs(sampled.chained_error[0] - continuous.chained_error)))
    assert gaps[-1] < 0.05, gaps
    for g in (gaps, error_gaps):  # states and errors (observed by the same kernel) converge at first order
        ratios = np.array(g[:-1]) / np.array(g[1:])
        assert np.all((ratios > 1.7) & (ratios < 2.3)), f"not first order in h: gaps {g}"


def test_nominal_floor_of_the_hold_shrinks_with_the_period(case_a):
    bounds = [
        case_a.run(case_a.perturbation(period=h)).metrics["ultimate_bound"][0] for h in (8e-3, 4e-3, 2e-3)
    ]
    ratios = np.array(bounds[:-1]) / np.array(bounds[1:])
    assert np.all((ratios > 1.6) & (ratios < 2.4)), bounds


def test_same_seed_same_runs_different_seed_different_runs(case_a):
    p = case_a.perturbation(noise=0.02, gain_spread=0.1)
    one, two = case_a.run(p, runs=3, seed=7), case_a.run(p, runs=3, seed=7)
    other = case_a.run(p, runs=3, seed=8)
    assert np.array_equal(one.states, two.states) and np.array_equal(one.inputs, two.inputs)
    assert np.array_equal(one.gains, two.gains)
    assert not np.allclose(one.states, other.states)
    assert not np.allclose(one.gains, other.gains)
    # the runs of one batch differ from each other (each has its own noise)
    assert not np.allclose(one.states[0], one.states[1])


@pytest.mark.parametrize("key", ["A", "B"])
def test_ultimate_bound_grows_with_the_noise(key):
    case = book_cases([key])[key].with_(t_final=10.0)
    s = sweep(case, "noise", [0.0, 0.01, 0.02, 0.04], runs=6, seed=3)
    assert all(b.completed.all() for b in s.batches)
    assert np.all(np.diff(s.ultimate_bound) > 0), s.ultimate_bound
    # far above the nominal floor the bound is roughly proportional to sigma (within Monte-Carlo spread)
    tv = s.metric("total_variation")
    assert np.all(np.diff(tv) > 0), "noise makes the held input chatter more"


def test_saturation_is_respected_even_with_gain_errors(case_a):
    for level in (0.5, 2.0):
        runs = case_a.run(case_a.perturbation(saturation=level, gain=1.5, noise=0.01), runs=2)
        assert np.all(runs.metrics["peak_input"] <= level)
        assert np.max(np.abs(runs.inputs)) == pytest.approx(level)  # the limit is reached
    free = case_a.run(case_a.perturbation())
    assert free.metrics["peak_input"][0] > 2.0  # the limits above bind


def test_a_tighter_saturation_worsens_the_tracker(case_a):
    s = sweep(case_a, "saturation", [1.0, 2.0, 5.0, np.inf], runs=1)
    assert np.all(np.diff(s.ultimate_bound) < 0), s.ultimate_bound


def test_delay_worsens_the_bound(case_a):
    s = sweep(case_a, "delay", [0, 1, 3], base=case_a.perturbation(period=0.01), runs=1)
    assert np.all(np.diff(s.ultimate_bound) > 0), s.ultimate_bound


def test_a_current_shifts_the_stationary_error_of_a_tracker(case_a):
    def tail_mean(c):
        runs = case_a.run(case_a.perturbation(current=(c, 0.0, 0.0)), error="position")
        tail = runs.time >= 0.75 * runs.time[-1]
        return runs.original_error[0, tail, :3].mean(axis=0), runs.metrics["ultimate_bound"][0]

    e0, b0 = tail_mean(0.0)
    ep, bp = tail_mean(0.1)
    em, _ = tail_mean(-0.1)
    shift_p, shift_m = ep - e0, em - e0
    assert np.linalg.norm(shift_p) > 5 * np.linalg.norm(e0) and bp > 5 * b0
    # to first order the shift is linear in the current: opposite currents, opposite shifts
    assert np.allclose(shift_p, -shift_m, rtol=0.2, atol=0.2 * np.linalg.norm(shift_p))


def test_attraction_map_of_the_approximate_linearization(case_a):
    m = attraction_map(
        case_a.with_(t_final=6.0), ("y", "psi"), ([0.0, 2.0, 8.0], [0.0, 0.6, 1.4]), tolerance=0.1
    )
    assert m.converged[0, 0], m.ultimate_bound
    assert 0.0 < m.fraction < 1.0, m.ultimate_bound
    assert np.all(m.ultimate_bound[~m.converged] > 0.1)


def test_attraction_map_does_not_run_starts_outside_the_chained_chart(case_a):
    """A yaw offset past cos(psi) = 0 would run the law on a mirrored pose: not run, not converged."""
    psi0 = float(reference_start(case_a)[5])
    beyond = np.pi / 2 - psi0 + 0.2  # the offset that puts psi 0.2 rad past pi/2
    m = nh.robustness.attraction_map(
        case_a.with_(t_final=2.0), ("y", "psi"), ([0.0], [0.0, beyond]), tolerance=1.0
    )
    assert m.converged.tolist() == [[True, False]], m.message
    assert m.status[0, 1] == "singular" and np.isinf(m.ultimate_bound[0, 1])
    assert "outside the chart" in m.message[0, 1] and "cos(psi) = -" in m.message[0, 1], m.message[0, 1]
    with pytest.raises(nh.errors.ArgumentError, match="initial_state must be inside the domain"):
        case_a.run(initial_state=reference_start(case_a) + np.array([0, 0, 0, 0, 0, beyond]))


def test_the_default_compensator_start_is_the_controllers_own():
    """Without initial_compensator a dynamic extension starts where the controller puts it (it used to fail:
    the rows' parameter vectors were not C-contiguous for the compiled signal kernel)."""
    b = scenario_b(t_final=2.0)
    options = {
        "reference": b.reference,
        "reference_parameters": b.reference_parameters,
        "perturbation": Perturbation(noise=0.01, period=0.05),
        "runs": 2,
        "seed": 4,
    }
    start = b.initial_state_for("chained")
    default = monte_carlo(b.controller, "chained", start, 2.0, **options)
    xi0 = b.initial_compensator
    given = monte_carlo(b.controller, "chained", start, 2.0, initial_compensator=xi0, **options)
    assert default.completed.all(), default.message
    assert np.array_equal(default.states, given.states)
    assert np.array_equal(default.states[:, 0, 6:], np.tile(b.initial_compensator, (2, 1)))


def test_perturbation_and_argument_errors(case_a):
    with pytest.raises(ArgumentError, match="noise"):
        Perturbation(noise=-0.1)
    with pytest.raises(ArgumentError, match="saturation"):
        Perturbation(saturation=0.0)
    with pytest.raises(ArgumentError, match="delay"):
        Perturbation(delay=1.5)
    s = scenario_a()
    with pytest.raises(ArgumentError, match="current"):
        monte_carlo(
            s.controller,
            "chained",
            s.initial_state_for("chained"),
            1.0,
            reference=s.reference,
            perturbation=Perturbation(current=(0.1, 0, 0)),
        )
    with pytest.raises(ArgumentTypeError, match="executor"):
        case_a.run(executor="pool")
    with pytest.raises(ArgumentError, match="initial_state"):
        case_a.run(initial_state=np.zeros(5))


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(0, 10), min_size=2, max_size=30), st.floats(0.1, 5))
def test_time_to_epsilon_is_the_last_entry_into_the_ball(values, eps):
    e = np.array(values)
    t = np.arange(e.size, dtype=float)
    got = time_to_epsilon(t, e[None, :], eps)[0]
    inside_from = [k for k in range(e.size) if np.all(e[k:] <= eps)]
    assert got == (t[inside_from[0]] if inside_from else np.inf)
    assert ultimate_bound(t, e[None, :], tail=1.0)[0] == e.max()


def test_decay_rate_of_an_exponential_plus_a_floor():
    t = np.linspace(0, 20, 401)
    e = 3 * np.exp(-0.8 * t) + 1e-6
    assert decay_rate(t, e[None, :])[0] == pytest.approx(0.8, rel=0.02)


# ---------------------------------------------------------------------------------------- executors
@pytest.fixture(scope="module")
def process_pool():
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        yield pool


def _batch_rows():
    s = scenario_a()
    x0 = np.array(s.initial_state_for("chained"))
    rows = np.repeat(x0[None, :], 5, axis=0)
    rows[:, 0] += np.linspace(-0.5, 0.5, 5)
    rows[3] = [0, np.pi, 0, 1e4, 1, 0]  # diverges: its own status, the others unaffected
    return s, rows


def _assert_same_batch(a, b):
    assert np.array_equal(a.states, b.states)
    assert np.array_equal(a.chained_error, b.chained_error, equal_nan=True)
    assert list(a.status) == list(b.status) and list(a.message) == list(b.message)


def _assert_same_runs(a, b):
    assert np.array_equal(a.states, b.states) and np.array_equal(a.inputs, b.inputs)
    assert list(a.status) == list(b.status)
    for name in a.metrics:
        assert np.array_equal(a.metrics[name], b.metrics[name], equal_nan=True)


def test_process_pool_gives_the_in_process_results_exactly(process_pool, case_a):
    s, rows = _batch_rows()
    kw = {
        "reference": s.reference,
        "divergence_bound": 1e3,
        "reference_parameters": {"a": np.linspace(0.8, 1.2, 5)},
    }
    here = simulate_batch(s.controller, "chained", rows, 3.0, **kw)
    there = simulate_batch(s.controller, "chained", rows, 3.0, executor=process_pool, chunks=3, **kw)
    assert {str(x) for x in here.status} == {"completed", "diverged"}
    _assert_same_batch(here, there)
    p = case_a.perturbation(noise=0.02, period=0.005)
    _assert_same_runs(case_a.run(p, runs=5, seed=2), case_a.run(p, runs=5, seed=2, executor=process_pool))


def test_dask_client_gives_the_in_process_results_exactly(case_a):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
    ) as cl:
        with distributed.Client(cl) as client:
            s, rows = _batch_rows()
            here = simulate_batch(
                s.controller, "chained", rows, 3.0, reference=s.reference, divergence_bound=1e3
            )
            there = simulate_batch(
                s.controller,
                "chained",
                rows,
                3.0,
                reference=s.reference,
                divergence_bound=1e3,
                executor=client,
                chunks=2,
            )
            _assert_same_batch(here, there)
            p = case_a.perturbation(noise=0.02, period=0.005)
            _assert_same_runs(case_a.run(p, runs=4, seed=1), case_a.run(p, runs=4, seed=1, executor=client))
