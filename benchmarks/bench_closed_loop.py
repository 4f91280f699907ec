"""Speed of the closed-loop simulator against python-control on the same work.

Run:  .venv/bin/python benchmarks/bench_closed_loop.py [--repeats 5] [--json results.json]

Measures (medians of repeated runs in one process):

1. Scenario A (approximate linearization, seed §4.3.1) on the original AUV model, 20 s, rtol 1e-8,
   atol 1e-10:
   * ours: :func:`nonholonomic.closed_loop.simulate_closed_loop` (one compiled closed-loop function, DOP853);
   * python-control, idiomatic: the AUV as ``nh.models.auv().to_nlsys()`` and the controller as a static
     ``nlsys`` (q -> v, time-varying) joined with :func:`control.interconnect`, simulated with
     :func:`control.input_output_response` (its default RK45, same rtol/atol);
   * python-control, same right-hand side: one ``nlsys`` whose update function is our compiled closed loop
     (isolates python-control's own overhead), RK45 and DOP853.
   Results must agree to 1e-6 (max abs difference of the states at the output times).
2. A batch of 1,000 initial conditions of scenario A on the chained plant (one vectorized system) against a
   loop of single runs (the loop is timed on a sample of runs and scaled to 1,000).
3. One explorer update (simulate scenario A with the explorer's settings + redraw the figure to PNG), as in
   notebook 04.02.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import control
import numpy as np

import nonholonomic as nh
from nonholonomic.closed_loop import closed_loop, simulate_batch, simulate_closed_loop
from nonholonomic.scenarios import scenario_a

RTOL, ATOL, T_FINAL = 1e-8, 1e-10, 20.0


def median_time(fn, repeats: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


def python_control_interconnected(scenario):
    """The closed loop built the python-control way: plant and controller systems, interconnected."""
    transform = nh.forms.auv_chained()
    ctrl = scenario.controller
    ref = scenario.reference
    params = scenario.reference_parameters
    k1, k2, k3, k4, k5, k6 = ctrl.gains
    plant = nh.models.auv().to_nlsys("auv")

    def law(t, x, u, p):  # u: the measured state q; output: v
        q = np.asarray(u, dtype=float)
        xs = transform.to_chained(q)
        s = ref.signals(t, parameters=params)
        xd, ud = s[0:6], s[6:10]
        e = xs - xd
        ue = np.array(
            [-k1 * e[0], -k2 * e[1] - k3 / ud[0] * e[2], -k4 * e[3] - k5 / ud[0] * e[4], -k6 * e[5]]
        )
        return transform.inputs_from_chained(q, ud + ue)

    states = list(plant.state_labels)
    controller = control.nlsys(None, law, inputs=states, outputs=list(plant.input_labels), name="controller")
    closed = control.interconnect(
        [plant, controller],
        connections=[
            *[[f"controller.{s}", f"auv.{s}"] for s in states],
            *[[f"auv.{v}", f"controller.{v}"] for v in plant.input_labels],
        ],
        inplist=[],
        outlist=[f"auv.{s}" for s in states],
    )
    return closed


def python_control_same_rhs(scenario):
    """One nlsys whose update function is the library's compiled closed loop (same arithmetic)."""
    loop = closed_loop(scenario.controller, "original")
    gains = np.array([scenario.controller.gain_values()[s] for s in loop.gain_symbols])
    ref, params = scenario.reference, scenario.reference_parameters

    def update(t, x, u, p):
        return loop.derivative(loop.arguments(t, x, ref.signals(t, parameters=params), gains))

    return control.nlsys(update, None, states=6, inputs=0, outputs=6, name="closed loop")


def benchmark_single(repeats: int) -> dict:
    scenario = scenario_a(t_final=T_FINAL)
    q0 = scenario.initial_state_for("original")
    timepts = np.linspace(0.0, T_FINAL, 1001)
    closed_loop(scenario.controller, "original")  # compile outside the timing

    def ours(method: str):
        return simulate_closed_loop(
            scenario.controller,
            "original",
            q0,
            T_FINAL,
            reference=scenario.reference,
            reference_parameters=scenario.reference_parameters,
            timepts=timepts,
            rtol=RTOL,
            atol=ATOL,
            method=method,
        )

    ours_time, ours_run = median_time(lambda: ours("DOP853"), repeats)
    ours_rk45_time, _ = median_time(lambda: ours("RK45"), repeats)
    results = {"ours_DOP853_s": ours_time, "ours_RK45_s": ours_rk45_time}
    kwargs = {"rtol": RTOL, "atol": ATOL}
    inter = python_control_interconnected(scenario)
    same = python_control_same_rhs(scenario)
    for label, system, method in (
        ("python_control_interconnect_RK45", inter, "RK45"),
        ("python_control_same_rhs_RK45", same, "RK45"),
        ("python_control_same_rhs_DOP853", same, "DOP853"),
    ):
        elapsed, response = median_time(
            lambda system=system, method=method: control.input_output_response(
                system, timepts, 0, q0, solve_ivp_method=method, solve_ivp_kwargs=kwargs
            ),
            max(1, repeats // 2) if "interconnect" in label else repeats,
        )
        difference = float(np.abs(np.asarray(response.outputs).T - ours_run.states).max())
        results[label] = {
            "seconds": elapsed,
            "ratio_to_ours": elapsed / ours_time,
            "max_difference": difference,
        }
    return results


def benchmark_batch(repeats: int, count: int = 1000, sample: int = 20) -> dict:
    scenario = scenario_a(t_final=T_FINAL)
    rng = np.random.default_rng(0)
    X0 = np.asarray(scenario.initial_state) + 0.3 * rng.normal(size=(count, 6))
    kwargs = dict(
        reference=scenario.reference,
        reference_parameters=scenario.reference_parameters,
        timepts=np.linspace(0, T_FINAL, 201),
        rtol=RTOL,
        atol=ATOL,
    )
    batch_time, batch = median_time(
        lambda: simulate_batch(scenario.controller, "chained", X0, T_FINAL, **kwargs), max(1, repeats // 2)
    )
    singles = []
    for x0 in X0[:sample]:
        start = time.perf_counter()
        simulate_closed_loop(scenario.controller, "chained", x0, T_FINAL, **kwargs)
        singles.append(time.perf_counter() - start)
    loop_time = statistics.median(singles) * count
    return {
        "count": count,
        "batch_s": batch_time,
        "loop_s_estimated": loop_time,
        "loop_sample": sample,
        "ratio": loop_time / batch_time,
        "completed": int(np.sum(batch.status == "completed")),
    }


def benchmark_widget(repeats: int) -> dict:
    import ipywidgets as widgets
    import matplotlib

    matplotlib.use("Agg")

    def draw(fig, axes, pole, offset):
        s = scenario_a(poles=[pole] * 6, offset=tuple(offset * np.array([1, 0, 2, 0, 2, 0])), t_final=T_FINAL)
        run = s.run("chained", timepts=np.linspace(0, T_FINAL, 401), rtol=1e-6, atol=1e-8)
        e = np.linalg.norm(run.chained_error, axis=1)
        axes[0].semilogy(run.time, e, label="||x - x_d||")
        axes[0].set_xlabel("time [s]")
        axes[0].set_ylabel("chained error")
        axes[0].legend()

    explorer = nh.widgets.Explorer(
        draw,
        {
            "pole": widgets.FloatSlider(value=-2.0, min=-5.0, max=-0.5),
            "offset": widgets.FloatSlider(value=1.0, min=0.0, max=3.0),
        },
    )
    values = np.linspace(-4.5, -1.0, repeats + 1)
    times = []
    for v in values[1:]:
        start = time.perf_counter()
        explorer.set(pole=float(v))
        explorer.image()
        times.append(time.perf_counter() - start)
    return {"median_update_s": statistics.median(times), "updates": len(times)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", default=None, help="write the results to this file")
    args = parser.parse_args()
    results = {
        "single_run_scenario_A_original": benchmark_single(args.repeats),
        "batch_1000_scenario_A_chained": benchmark_batch(args.repeats),
        "widget_update": benchmark_widget(max(args.repeats, 5)),
    }
    single = results["single_run_scenario_A_original"]
    print(f"Scenario A on the AUV, 20 s, rtol={RTOL:g}, atol={ATOL:g} (median of {args.repeats})")
    print(f"  ours (DOP853)                      {single['ours_DOP853_s'] * 1e3:8.1f} ms")
    print(f"  ours (RK45)                        {single['ours_RK45_s'] * 1e3:8.1f} ms")
    for key in (
        "python_control_interconnect_RK45",
        "python_control_same_rhs_RK45",
        "python_control_same_rhs_DOP853",
    ):
        r = single[key]
        print(
            f"  {key:34s} {r['seconds'] * 1e3:8.1f} ms   ratio {r['ratio_to_ours']:6.1f}x   "
            f"max |diff| {r['max_difference']:.1e}"
        )
    b = results["batch_1000_scenario_A_chained"]
    print(
        f"Batch of {b['count']}: {b['batch_s']:.2f} s vs loop {b['loop_s_estimated']:.1f} s "
        f"(from {b['loop_sample']} runs): ratio {b['ratio']:.0f}x"
    )
    w = results["widget_update"]
    print(
        f"Explorer update (simulate + redraw): median {w['median_update_s'] * 1e3:.0f} ms over {w['updates']}"
    )
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
