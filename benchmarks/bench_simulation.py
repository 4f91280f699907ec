"""How fast is the simulation core, against the best a user could do instead?  Ratios in one process.

Run:  .venv/bin/python benchmarks/bench_simulation.py [--repeats 7] [--batch 100000] [--json out.json]

The work: scenario A (approximate linearization, seed §4.3.1) on the original AUV, 20 s, DOP853,
rtol 1e-8, atol 1e-10, 1,001 output times.  The contenders (all medians of ``--repeats`` runs):

1. ``simulate_closed_loop`` (the library's default: generated kernels on the compiled DOP853).
2. The same closed loop **written by hand** with the ``math`` module (AUV kinematics, chained map, input map,
   law (4.17) and reference (4.7), no numpy on small arrays) on :func:`scipy.integrate.solve_ivp` (DOP853,
   same tolerances, ``t_eval``): the naive hand-written Python a user would write.
3. That hand-written right-hand side compiled with ``numba.njit`` and integrated by a numba-compiled DOP853
   with dense output (the library's stepper, :func:`nonholonomic.sim.dop853.integrate`, given the
   hand-written kernel instead of the generated one): the compiled limit of this machine.  Ratio 1 means
   the generated code is as good as hand-written code.
4. python-control's :func:`control.input_output_response` given the hand-written right-hand side as an
   ``nlsys`` (DOP853, same tolerances).
5. The library's scipy path (``solver="scipy"``), for reference.

Then: 100,000 initial conditions of scenario A on the chained plant (``simulate_batch``, all cores, 21 output
times; in lockstep groups, the default, and with every row alone, ``lanes=1``), and one explorer update
(simulate + redraw to PNG) as in notebook 04.02.  Every result is compared
with the scipy reference path (max |difference| of the states; the target is 1e-6).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import time

import control
import numba
import numpy as np
from scipy.integrate import solve_ivp

import nonholonomic as nh
from nonholonomic.book.scenarios import scenario_a
from nonholonomic.sim import dop853
from nonholonomic.sim.closed_loop import simulate_batch, simulate_closed_loop

RTOL, ATOL, T_FINAL = 1e-8, 1e-10, 20.0
A, OMEGA = 1.0, math.pi
K = (2.0, 4.0, 4.0, 4.0, 4.0, 2.0)  # the seed's gains (six poles at -2)


def handwritten_rhs(t, q, out):
    """Scenario A's closed loop on the original AUV, written by hand with the math module."""
    x, y, z, phi, theta, psi = q[0], q[1], q[2], q[3], q[4], q[5]
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp_ = math.cos(psi), math.sin(psi)
    r11, r21, r31 = cp * ct, sp_ * ct, -st
    r12, r22, r32 = cp * st * sf - sp_ * cf, sp_ * st * sf + cp * cf, ct * sf
    r13, r23, r33 = cp * st * cf + sp_ * sf, sp_ * st * cf - cp * sf, ct * cf
    trace1 = 1.0 + r11 + r22 + r33
    # chained coordinates (seed eq. (3.23))
    x2 = sp_ / cp
    x4 = -st / ct / cp
    x6 = (r32 - r23) / trace1
    # reference (4.7) and its chained signals
    s, c = math.sin(OMEGA * t), math.cos(OMEGA * t)
    e1, e2, e3 = x - t, x2 - A * OMEGA * c, y - A * s
    e4, e5, e6 = x4, z - 1.0, x6
    k1, k2, k3, k4, k5, k6 = K
    u1 = 1.0 - k1 * e1
    u2 = -A * OMEGA * OMEGA * s - k2 * e2 - k3 * e3
    u3 = -k4 * e4 - k5 * e5
    u4 = -k6 * e6
    # v = beta(q)^-1 u
    v = u1 / r11
    wy = -r11 * (r23 * u2 + r33 * u3)
    wz = r11 * (r22 * u2 + r32 * u3)
    wx = (trace1 * u4 - r12 * wy - r13 * wz) / (1.0 + r11)
    # AUV kinematics (3.11)
    out[0] = v * r11
    out[1] = v * r21
    out[2] = v * r31
    out[3] = wx + sf * st / ct * wy + cf * st / ct * wz
    out[4] = cf * wy - sf * wz
    out[5] = sf / ct * wy + cf / ct * wz


_compiled_rhs = numba.njit(handwritten_rhs)


@numba.njit("void(float64, float64[::1], float64[::1], float64[::1])", cache=True)
def handwritten_kernel(t, q, p, out):
    _compiled_rhs(t, q, out)


@numba.njit("void(float64, float64[::1], float64[::1], float64[::1])", cache=True)
def no_events(t, q, p, out):
    pass


def median_time(fn, repeats: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


def single_runs(repeats: int) -> dict:
    scenario = scenario_a(t_final=T_FINAL)
    q0 = scenario.initial_state_for("original")
    timepts = np.linspace(0.0, T_FINAL, 1001)
    options = dict(timepts=timepts, rtol=RTOL, atol=ATOL)
    options.update(reference=scenario.reference, reference_parameters=scenario.reference_parameters)

    def library(solver: str):
        return simulate_closed_loop(scenario.controller, "original", q0, T_FINAL, solver=solver, **options)

    reference = library("scipy")
    library("compiled")  # compile (or load) outside the timing

    def handwritten_scipy():
        def f(t, q):
            out = [0.0] * 6
            handwritten_rhs(t, q, out)
            return out

        sol = solve_ivp(f, (0, T_FINAL), q0, method="DOP853", t_eval=timepts, rtol=RTOL, atol=ATOL)
        return sol.y.T

    def handwritten_numba():
        y_out = np.empty((len(timepts), 6))
        y_stop = np.empty(6)
        dop853.integrate(
            handwritten_kernel, no_events, 0, np.ascontiguousarray(q0), np.zeros(0), 0.0, T_FINAL, timepts,
            RTOL, ATOL, np.inf, 0.0, np.ones(1), 1e-3, np.inf, 10**7, y_out, y_stop,
        )  # fmt: skip
        return y_out

    nl = control.nlsys(lambda t, x, u, p: handwritten_scipy_rhs(t, x), None, states=6, inputs=0, outputs=6)

    def python_control():
        response = control.input_output_response(
            nl, timepts, 0, q0, solve_ivp_method="DOP853", solve_ivp_kwargs={"rtol": RTOL, "atol": ATOL}
        )
        return np.asarray(response.states).T

    handwritten_numba()  # compile outside the timing
    rows = {}
    for label, fn, states in (
        ("library (compiled, default)", lambda: library("compiled"), lambda r: r.states),
        ("hand-written math on solve_ivp", handwritten_scipy, lambda r: r),
        ("hand-written numba + compiled DOP853", handwritten_numba, lambda r: r),
        ("python-control, hand-written rhs", python_control, lambda r: r),
        ("library, solver='scipy'", lambda: library("scipy"), lambda r: r.states),
    ):
        n = repeats if "python-control" not in label and "scipy" not in label else max(3, repeats // 2)
        seconds, result = median_time(fn, n)
        rows[label] = {
            "seconds": seconds,
            "max_difference_to_scipy_reference": float(np.max(np.abs(states(result) - reference.states))),
        }
    ours = rows["library (compiled, default)"]["seconds"]
    for row in rows.values():
        row["ratio_to_library"] = row["seconds"] / ours
    return rows


def handwritten_scipy_rhs(t, q):
    out = [0.0] * 6
    handwritten_rhs(t, q, out)
    return np.array(out)


def batch_run(count: int) -> dict:
    """The batch in lockstep groups (the default) and with every row alone (``lanes=1``), side by side.

    The row-alone batch is timed on a tenth of the rows and scaled (its time per row does not depend on the
    count).  Three rows of each are compared with the scipy reference path.
    """
    scenario = scenario_a(t_final=T_FINAL)
    rng = np.random.default_rng(0)
    X0 = np.asarray(scenario.initial_state) + 0.3 * rng.normal(size=(count, 6))
    options = dict(
        reference=scenario.reference, reference_parameters=scenario.reference_parameters,
        timepts=np.linspace(0, T_FINAL, 21), rtol=RTOL, atol=ATOL,
    )  # fmt: skip
    for lanes in (None, 1):  # compile outside the timing
        simulate_batch(scenario.controller, "chained", X0[:32], T_FINAL, lanes=lanes, **options)
    start = time.perf_counter()
    batch = simulate_batch(scenario.controller, "chained", X0, T_FINAL, **options)
    seconds = time.perf_counter() - start
    alone_count = max(count // 10, 1)
    start = time.perf_counter()
    alone = simulate_batch(scenario.controller, "chained", X0[:alone_count], T_FINAL, lanes=1, **options)
    alone_seconds = (time.perf_counter() - start) * count / alone_count
    check = [0, alone_count // 2, alone_count - 1]
    gap = gap_alone = 0.0
    for row in check:
        single = simulate_closed_loop(
            scenario.controller, "chained", X0[row], T_FINAL, solver="scipy", **options
        )
        gap = max(gap, float(np.max(np.abs(batch.states[row] - single.states))))
        gap_alone = max(gap_alone, float(np.max(np.abs(alone.states[row] - single.states))))
    return {
        "count": count,
        "seconds": seconds,
        "seconds_rows_alone (scaled)": alone_seconds,
        "completed": int(np.sum(batch.completed)),
        "threads": numba.get_num_threads(),
        "max_difference_to_scipy_reference (3 rows)": gap,
        "max_difference_rows_alone (3 rows)": gap_alone,
    }


def explorer_update(repeats: int) -> dict:
    """An explorer as notebook 04.02 builds one: sliders for the poles and the offset, the error on a log
    axis; ``draw`` builds the artists once and ``update`` re-simulates and sets their data."""
    import ipywidgets as widgets
    import matplotlib

    matplotlib.use("Agg")
    timepts = np.linspace(0, T_FINAL, 401)

    def simulate(pole, offset):
        s = scenario_a(poles=[pole] * 6, offset=tuple(offset * np.array([1, 0, 2, 0, 2, 0])), t_final=T_FINAL)
        run = s.run("chained", timepts=timepts)
        return np.linalg.norm(run.chained_error, axis=1)

    def draw(fig, axes, pole, offset):
        (line,) = axes[0].semilogy(timepts, simulate(pole, offset), label="||x - x_d||")
        axes[0].set_ylim(1e-10, 1e2)
        axes[0].set_xlabel("time [s]")
        axes[0].set_ylabel("chained error")
        axes[0].legend(loc="upper right")
        return line

    def update(line, pole, offset):
        line.set_ydata(simulate(pole, offset))

    explorer = nh.widgets.Explorer(
        draw,
        {
            "pole": widgets.FloatSlider(value=-2.0, min=-5.0, max=-0.5, step=0.05),
            "offset": widgets.FloatSlider(value=1.0, min=0.0, max=3.0, step=0.05),
        },
        update=update,
    )
    times, simulate_times = [], []
    for v in np.linspace(-4.5, -1.0, repeats + 1)[1:]:
        start = time.perf_counter()
        explorer.set(pole=float(round(v, 2)))
        explorer.image()
        times.append(time.perf_counter() - start)
        start = time.perf_counter()
        simulate(float(round(v, 2)), 1.0)
        simulate_times.append(time.perf_counter() - start)
    return {
        "median_update_seconds": statistics.median(times),
        "median_simulate_seconds": statistics.median(simulate_times),
        "updates": len(times),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--batch", type=int, default=100_000)
    parser.add_argument("--json", default=None, help="write the results to this file")
    args = parser.parse_args()
    machine = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    results = {
        "machine": machine,
        "date": time.strftime("%Y-%m-%d"),
        "single": single_runs(args.repeats),
        "batch": batch_run(args.batch),
        "explorer": explorer_update(max(args.repeats, 9)),
    }
    print(f"Scenario A on the AUV, 20 s, DOP853, rtol {RTOL:g}, atol {ATOL:g}, 1,001 output times")
    print(f"({machine}, {results['date']})")
    print("| path | time | ratio to the library | max difference to the scipy reference |")
    print("|---|---|---|---|")
    for label, row in results["single"].items():
        print(
            f"| {label} | {row['seconds'] * 1e3:.2f} ms | {row['ratio_to_library']:.2f} | "
            f"{row['max_difference_to_scipy_reference']:.1e} |"
        )
    b = results["batch"]
    print(
        f"batch: {b['count']:,} initial conditions on the chained plant in {b['seconds']:.2f} s "
        f"({b['threads']} threads, lockstep groups), {b['completed']:,} completed, "
        f"max difference {b['max_difference_to_scipy_reference (3 rows)']:.1e}; every row alone "
        f"{b['seconds_rows_alone (scaled)']:.2f} s (scaled from a tenth), max difference "
        f"{b['max_difference_rows_alone (3 rows)']:.1e}"
    )
    e = results["explorer"]
    print(
        f"explorer update (simulate + redraw to PNG): median {e['median_update_seconds'] * 1e3:.0f} ms "
        f"(of which simulating {e['median_simulate_seconds'] * 1e3:.1f} ms)"
    )
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
