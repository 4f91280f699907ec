"""The compiled simulation core: generated code, the compiled DOP853, events, batches, the disk cache."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic.control.controllers import ApproximateLinearization, DynamicExtension
from nonholonomic.control.trajectories import TIME, sinusoid
from nonholonomic.sim import Status
from nonholonomic.sim.closed_loop import simulate_batch, simulate_closed_loop
from nonholonomic.sim.codegen import kernel_source, module_source
from nonholonomic.sim.simulation import simulate


def relative_gap(a: np.ndarray, b: np.ndarray, scale: np.ndarray | None = None) -> float:
    """max |a - b| relative to the size of the signal (1 + max |scale|, by default ``b`` itself)."""
    assert a.shape == b.shape, (a.shape, b.shape)
    scale = b if scale is None else scale
    return float(np.max(np.abs(a - b)) / (1.0 + np.max(np.abs(scale))))


# ---------------------------------------------------------------------------------------------- codegen
_x, _y, _k = sp.symbols("x y k", real=True)
_EXPRESSIONS = [
    _x * _y / (1 + _k**2) ** 4,  # an integer power in a denominator (printed as a product)
    sp.sin(_x) ** 2 / (_y**2 + 1) ** 3 - sp.cos(_k * _x) ** -2,
    sp.Max(sp.Abs(_x) - _k**2, 0) * sp.sign(_y),
    (1 + _x**4) ** sp.Rational(1, 4) + sp.sqrt(1 + _y**2) - sp.atan(_x / (1 + _k**2)),
    sp.tan(_x / 3) * sp.sec(_y / 3) + sp.Rational(2, 3) * _x**3,
]


@settings(max_examples=60, deadline=None)
@given(
    st.floats(-3, 3, allow_nan=False),
    st.floats(-3, 3, allow_nan=False),
    st.floats(-2, 2, allow_nan=False),
)
def test_generated_code_evaluates_like_sympy(x, y, k):
    source = kernel_source("f", sp.Matrix(_EXPRESSIONS), time=None, states=[_x, _y], parameters=[_k])
    namespace: dict = {"math": math}
    exec(source, namespace)
    out = np.empty(len(_EXPRESSIONS))
    namespace["f"](0.0, np.array([x, y]), np.array([k]), out)
    expected = [float(e.subs({_x: x, _y: y, _k: k}).evalf()) for e in _EXPRESSIONS]
    np.testing.assert_allclose(out, expected, rtol=1e-12, atol=1e-12)


def test_generated_code_refuses_stray_symbols():
    with pytest.raises(ValueError, match="free symbols"):
        kernel_source("f", sp.Matrix([_x + _y]), time=None, states=[_x], parameters=[])
    assert "numba.njit" in module_source({"f": "def f(t, y, p, out):\n    pass"}, header="test")


@pytest.mark.parametrize(("scenario", "plant"), [("a", "chained"), ("b", "original"), ("c", "power")])
def test_lane_kernels_evaluate_like_the_row_kernel(scenario, plant):
    """Each column of a lane kernel's output is the row kernel's output, parameters shared or per row."""
    from nonholonomic.sim.closed_loop_kernels import compiled_closed_loop
    from nonholonomic.sim.plants import as_plant

    sc = getattr(nh.scenarios, f"scenario_{scenario}")()
    loop = compiled_closed_loop(sc.controller, as_plant(plant), sc.reference)
    rng = np.random.default_rng(7)
    lanes, n = 5, loop.n
    p = loop.parameter_vector(sc.controller, sc.reference, None)
    P_rows = p[None, :] * (1.0 + 0.1 * rng.normal(size=(lanes, p.size)))
    Y = 0.5 * rng.normal(size=(n, lanes)) + 0.2
    Y[4 % n] += 1.0  # away from cos(theta) = 0 on the original plant
    for t in (0.0, 1.3, 7.9):
        for P in (p[:, None], P_rows.T):
            OUT = np.empty((n, lanes))
            loop.rhs_lanes(t, np.ascontiguousarray(Y), np.ascontiguousarray(P), OUT)
            for lane in range(lanes):
                out = np.empty(n)
                column = np.ascontiguousarray(P[:, min(lane, P.shape[1] - 1)])
                loop.rhs(t, np.ascontiguousarray(Y[:, lane]), column, out)
                np.testing.assert_allclose(OUT[:, lane], out, rtol=1e-14, atol=1e-14)


# ------------------------------------------------------------------------------- parity with the scipy path
@pytest.mark.parametrize(
    ("scenario", "plant", "horizon"),
    [
        ("a", "chained", 20.0),
        ("a", "original", 20.0),
        ("b", "chained", 20.0),
        ("b", "original", 20.0),
        ("c", "power", 100.0),
        ("c", "chained", 100.0),
        ("c", "original", 100.0),
    ],
)
def test_compiled_closed_loop_matches_scipy(scenario, plant, horizon):
    sc = getattr(nh.scenarios, f"scenario_{scenario}")(t_final=horizon)
    fast = sc.run(plant)
    reference = sc.run(plant, solver="scipy")
    assert fast.parameters["solver"] == "compiled" and reference.parameters["solver"] == "scipy"
    assert fast.status == reference.status == Status.COMPLETED
    np.testing.assert_array_equal(fast.time, reference.time)
    assert relative_gap(fast.states, reference.states) < 1e-8
    assert relative_gap(fast.chained_inputs, reference.chained_inputs) < 1e-7
    # errors are small differences of large signals, measured against the size of the chained state; on
    # the original plant the two paths round the (differently arranged) right-hand side differently, the
    # step-size sequences part, and the results differ by the local error the tolerances allow (~rtol)
    assert relative_gap(fast.chained_error, reference.chained_error, reference.chained_states) < 3e-8
    if reference.original_states is not None:
        assert relative_gap(fast.original_states, reference.original_states) < 1e-8
        assert relative_gap(fast.original_inputs, reference.original_inputs) < 1e-7


@pytest.mark.parametrize(
    ("model", "q0", "v"),
    [
        ("unicycle", [0.0, 0.0, 0.3], [1.0, 0.5]),
        ("car", [0.0, 0.0, 0.1, 0.2], [1.0, 0.3]),
        ("auv", [0.0, 0.0, 0.0, 0.1, 0.2, 0.3], [1.0, 0.1, 0.05, 0.2]),
    ],
)
def test_compiled_open_loop_matches_scipy(model, q0, v):
    system = {"unicycle": nh.models.unicycle, "car": nh.models.kinematic_car, "auv": nh.models.auv}[model]()
    fast = simulate(system, q0, 10.0, v)
    reference = simulate(system, q0, 10.0, v, solver="scipy")
    assert fast.status == reference.status
    np.testing.assert_allclose(fast.time, reference.time, rtol=0, atol=1e-9)
    assert relative_gap(fast.states, reference.states) < 1e-8
    np.testing.assert_allclose(fast.inputs, reference.inputs)


def test_symbolic_inputs_are_compiled_and_match_scipy():
    u = sp.Matrix([1 + 0 * TIME, sp.sin(TIME)])
    fast = simulate(nh.models.unicycle(), [0, 0, 0], 10.0, u)
    reference = simulate(nh.models.unicycle(), [0, 0, 0], 10.0, u, solver="scipy")
    assert relative_gap(fast.states, reference.states) < 1e-10
    np.testing.assert_allclose(fast.inputs[:, 1], np.sin(fast.time), atol=1e-12)


def test_singularity_event_time_matches_scipy():
    car = nh.models.kinematic_car(1.0)
    fast = simulate(car, [0, 0, 0, 0.2], 10.0, [1.0, 0.8])
    reference = simulate(car, [0, 0, 0, 0.2], 10.0, [1.0, 0.8], solver="scipy")
    assert fast.status == reference.status == Status.SINGULAR
    assert abs(fast.event_time - reference.time[-1]) < 1e-9
    assert abs(abs(np.cos(fast.states[-1, 3])) - 1e-3) < 1e-9  # stopped on the margin, |cos phi| = 1e-3


# ------------------------------------------------------------------------------------- runs never hang
def test_a_nan_parameter_is_refused_naming_it():
    from nonholonomic.core.errors import ArgumentError

    with pytest.raises(ArgumentError, match=r"reference_parameters\['a'\]"):
        simulate_closed_loop(
            ApproximateLinearization(), "chained", [1, np.pi, 2, 0, 3, 0], 5.0,
            reference=sinusoid(), reference_parameters={"a": float("nan")},
        )  # fmt: skip


def test_a_non_finite_derivative_stops_the_run():
    speed = sp.Matrix([sp.sqrt(1 - TIME), sp.Integer(0)])  # a real input until t = 1, then NaN
    run = simulate(nh.models.unicycle(), [0, 0, 0], 2.0, speed)
    assert run.status == Status.NONFINITE and 0.99 < run.event_time <= 1.0
    assert "not finite" in run.message and "x = " in run.message
    assert np.all(np.isfinite(run.states)) and run.time[-1] == run.event_time


def test_step_limit_ends_a_run():
    run = nh.scenarios.scenario_a().run("chained", max_steps=20)
    assert run.status == Status.STEP_LIMIT and "20 steps" in run.message
    assert run.time[-1] < 20.0


def test_divergence_stop():
    sc = nh.scenarios.scenario_c(variant="seed", saturation=None, t_final=50.0)
    run = sc.run("power", divergence_bound=1e3)
    assert run.status == Status.DIVERGED and np.max(np.abs(run.states[-1])) == pytest.approx(1e3, rel=1e-6)


def test_law_singularity_stops_the_dynamic_extension():
    sc = nh.scenarios.scenario_b(offset=(3.0, 0, 2, 0, 2, 0), t_final=10.0)
    fast, reference = sc.run("chained"), sc.run("chained", solver="scipy")
    assert fast.status == reference.status == Status.SINGULAR and "zeta1" in fast.message
    assert abs(fast.event_time - reference.time[-1]) < 1e-7


# -------------------------------------------------------------------------------------------- batches
@pytest.mark.parametrize("lanes", [1, None])
def test_batch_rows_equal_single_runs_and_fail_alone(lanes):
    x0 = np.array([[1, np.pi, 2, 0, 3, 0], [0.5, np.pi, 0.1, 0.2, 1.5, 0.1], [1, np.pi, 2, 0, 3, 0]])
    batch = simulate_batch(
        ApproximateLinearization(), "chained", x0, 10.0, reference=sinusoid(),
        reference_parameters={"a": [1.0, 1.0, float("nan")]}, lanes=lanes,
    )  # fmt: skip
    assert [str(s) for s in batch.status] == ["completed", "completed", "non-finite"]
    for row in (0, 1):
        single = simulate_closed_loop(
            ApproximateLinearization(), "chained", x0[row], 10.0, reference=sinusoid()
        )
        if lanes == 1:  # alone: the single run's step sequence, equal to round-off
            np.testing.assert_allclose(batch.states[row], single.states, rtol=0, atol=1e-12)
            np.testing.assert_allclose(batch.chained_error[row], single.chained_error, rtol=0, atol=1e-12)
        else:  # in lockstep: as close to the exact solution as the single run is, or closer
            exact = simulate_closed_loop(
                ApproximateLinearization(), "chained", x0[row], 10.0, reference=sinusoid(), rtol=1e-13,
                atol=1e-14,
            )  # fmt: skip
            batch_error = np.max(np.abs(batch.states[row] - exact.states))
            single_error = np.max(np.abs(single.states - exact.states))
            assert batch_error < 1e-6, f"row {row}: lockstep batch is {batch_error:.2e} from the exact run"
            assert batch_error <= 10 * max(single_error, 1e-9), (batch_error, single_error)
        assert batch.row(row).status == Status.COMPLETED
    assert np.isnan(batch.event_time[0]) and batch.event_time[2] == 0.0
    assert "not finite" in batch.message[2]


def test_lockstep_rows_that_stop_early_are_the_single_runs():
    """A group in which some rows meet the law's singularity: those rows are integrated again alone."""
    sc = nh.scenarios.scenario_b(t_final=10.0)
    x0 = sc.initial_state_for("chained")
    offsets = np.linspace(0.0, 3.0, 40)  # x1 offsets >= e/2 meet zeta1 = 0 (04.03)
    X0 = np.tile(x0, (40, 1))
    X0[:, 0] += offsets
    batch = simulate_batch(
        sc.controller, "chained", X0, 10.0, reference=sc.reference,
        initial_compensator=sc.initial_compensator, timepts=np.linspace(0, 10.0, 11),
    )  # fmt: skip
    statuses = {str(s) for s in batch.status}
    assert statuses == {"completed", "singular"}, statuses
    for row in (0, 39):
        single = simulate_closed_loop(
            sc.controller, "chained", X0[row], 10.0, reference=sc.reference,
            initial_compensator=sc.initial_compensator, timepts=np.linspace(0, 10.0, 11),
        )  # fmt: skip
        assert batch.status[row] == single.status
        if single.status == Status.SINGULAR:
            assert batch.event_time[row] == single.event_time and batch.message[row] == single.message
            k = len(single.time)  # the single run ends at the event; the batch row stays frozen there
            np.testing.assert_array_equal(batch.states[row, :k], single.states)
            frozen = np.broadcast_to(single.states[-1], (11 - k, 8))
            np.testing.assert_array_equal(batch.states[row, k:], frozen)
        else:
            np.testing.assert_allclose(batch.states[row], single.states, rtol=0, atol=1e-6)


def test_batch_over_gains_and_parameters():
    ctrls = [DynamicExtension(poles=[p] * 8) for p in (-1.0, -2.0)]
    sc = nh.scenarios.scenario_b(t_final=8.0)
    x0 = sc.initial_state_for("original")
    alone, lockstep = (
        simulate_batch(
            ctrls, "original", x0, 8.0, reference=sc.reference, reference_parameters={"a": [1.0, 0.5]},
            initial_compensator=sc.initial_compensator, lanes=lanes,
        )
        for lanes in (1, None)
    )
    for row, (ctrl, a) in enumerate(zip(ctrls, (1.0, 0.5))):
        single = simulate_closed_loop(
            ctrl, "original", x0, 8.0, reference=sc.reference, reference_parameters={"a": a},
            initial_compensator=sc.initial_compensator,
        )  # fmt: skip
        np.testing.assert_allclose(alone.states[row], single.states, rtol=0, atol=1e-10)
        np.testing.assert_allclose(lockstep.states[row], single.states, rtol=0, atol=1e-6)


def test_batch_refuses_mixed_structures():
    from nonholonomic.control.controllers import PowerFormStabilizer

    with pytest.raises(ValueError, match="same structure"):
        simulate_batch(
            [PowerFormStabilizer(), PowerFormStabilizer(variant="corrected")], "power", np.ones(6), 1.0
        )


# ------------------------------------------------------------------------------------------ result type
def test_results_share_one_type_and_convert_to_python_control():
    import control

    run = nh.scenarios.scenario_a(t_final=2.0).run("original")
    assert isinstance(run, nh.sim.Result) and run.completed and run.event_time is None
    assert run.inputs.shape == (len(run.time), 4) and run.input_names == ("v", "wx", "wy", "wz")
    response = run.to_response()
    assert isinstance(response, control.TimeResponseData) and response.states.shape[0] == 6
    open_loop = simulate(nh.models.unicycle(), [0, 0, 0], 1.0, [1.0, 0.0])
    assert isinstance(open_loop, nh.sim.Result)
    batch = simulate_batch(ApproximateLinearization(), "chained", np.ones((2, 6)), 1.0, reference=sinusoid())
    assert isinstance(batch.row(1), nh.sim.Result)
    assert batch.to_response().ntraces == 2


def test_status_values_compare_as_strings():
    assert Status.COMPLETED == "completed" and f"{Status.REFERENCE_STOPPED}" == "reference stopped"


# ------------------------------------------------------------------------------------------- disk cache
def test_a_fresh_process_reuses_the_compiled_kernels(tmp_path):
    env = {**os.environ, "NONHOLONOMIC_CACHE_DIR": str(tmp_path)}
    first = textwrap.dedent(
        """
        import nonholonomic as nh
        assert nh.scenarios.scenario_a(t_final=1.0).run("chained").completed
        """
    )
    second = textwrap.dedent(
        """
        import nonholonomic.sim.closed_loop_kernels as k
        def refuse(*args):
            raise AssertionError("the kernels were generated again instead of loaded from the cache")
        k._generate = refuse
        import nonholonomic as nh
        assert nh.scenarios.scenario_a(t_final=1.0).run("chained").completed
        print("reused")
        """
    )
    subprocess.run([sys.executable, "-c", first], env=env, check=True, timeout=600)
    out = subprocess.run(
        [sys.executable, "-c", second], env=env, check=True, timeout=600, capture_output=True
    )
    assert b"reused" in out.stdout
    assert list(tmp_path.glob("kernels_*.py")) and list(tmp_path.glob("key-*.json"))
