"""``python -m nonholonomic reproduce``: the seed's Chapter 4 without Jupyter.

Runs scenarios A, B and C (see :mod:`nonholonomic.scenarios`) on the chained and on the original AUV
plant, writes every figure 4.1-4.34 as ``fig4_NN.png`` and a ``summary.json`` of this shape::

    {"scenarios": {
      "A": {"times": [0, 1, 2, 5, 10, 20], "chained_error": [...], "original_error": [...],
            "parameters": {...}, "seed_as_printed_converged": true|false, ...},
      "B": {"times": [...], "output_error": [...], "chained_error": [...], "original_error": [...], ...},
      "C": {"times": [0, 1, 2, 5, 10, 20, 50, 100, 200], "power_state_norm": [...],
            "original_error": [...], "decay_fit": {...}, "seed_as_printed": {...}, ...}}}

* ``chained_error`` is ``||x - x_d||`` over the six chained states (from the run on the chained plant);
* ``original_error`` is ``||q - q_d||`` over (x, y, z, phi, theta, psi) with angle errors wrapped to
  (-pi, pi] (from the run on the original AUV plant; for C, q_d is the origin);
* ``output_error`` is ``||z - z_d||`` of the linearizing outputs (x1, x3, x5, x6);
* ``parameters`` holds the gains, poles and initial states used.

For A and B the seed's law with its printed gains *is* the library's (poles at -2 give k1 = k6 = 2,
k2..k5 = 4, k_v = k_p = 4), so ``seed_as_printed_converged`` reports whether that run converged.  For C
the book presents the corrected, saturated law; the seed's law as printed (smooth and saturated) is
reported beside it under ``seed_as_printed``.
"""

from __future__ import annotations

import argparse
import json
import time as _time
from pathlib import Path

import numpy as np

from .closed_loop import ClosedLoopResult
from .diagnostics import fit_decay
from .scenarios import Scenario, scenario_a, scenario_b, scenario_c

__all__ = ["main", "reproduce"]

CONVERGED = 1e-6  # a run has converged when its final error is below this fraction of the initial


def _converged(run: ClosedLoopResult, which: str = "chained_error") -> bool:
    norms = np.linalg.norm(getattr(run, which), axis=1)
    return bool(run.completed and norms[-1] < CONVERGED * max(norms[0], 1e-12) + 1e-9)


def _norms(run: ClosedLoopResult, which: str, times) -> list[float | None]:
    values = getattr(run, which)
    if values is None:
        return [None] * len(times)
    norms = np.linalg.norm(values, axis=1)
    return [float(np.interp(t, run.time, norms)) if t <= run.time[-1] + 1e-9 else None for t in times]


def _tracking_summary(scenario: Scenario, chained: ClosedLoopResult, original: ClosedLoopResult) -> dict:
    times = list(scenario.summary_times)
    out = {
        "title": scenario.title,
        "times": times,
        "chained_error": _norms(chained, "chained_error", times),
        "original_error": _norms(original, "original_error", times),
        "parameters": scenario.parameters(),
        "seed_as_printed_converged": _converged(chained),
        "status": {"chained": chained.status, "original": original.status},
        "chained_vs_original_max_difference": float(
            np.abs(chained.chained_states - original.chained_states).max()
        ),
    }
    if chained.output_error is not None:
        out["output_error"] = _norms(chained, "output_error", times)
    return out


def _local_decay() -> dict:
    """The smooth corrected law near the origin: the algebraic rate theory predicts (|z| ~ t^(-1/2))."""
    from .closed_loop import simulate_closed_loop
    from .controllers import PowerFormStabilizer

    start = 0.2 * np.asarray(scenario_c().initial_state)
    run = simulate_closed_loop(
        PowerFormStabilizer(variant="corrected"), "power", start, 1000.0, timepts=np.linspace(0, 1000, 2001)
    )
    z = np.linalg.norm(run.states[:, 4:], axis=1)
    fit = fit_decay(run.time, z, window=(500.0, 1000.0))
    return {
        "law": "smooth corrected (4.39), no saturation",
        "initial_state": start.tolist(),
        "status": run.status,
        "signal": "||(z1, z2)||",
        **fit.as_dict(),
        "theory": "algebraic, |z| ~ t^(-1/2) (averaged z' ~ -(c/4) |z|^2 z)",
    }


def _point_summary(book: Scenario, power: ClosedLoopResult, original: ClosedLoopResult, seeds: dict) -> dict:
    times = list(book.summary_times)
    norms = np.linalg.norm(power.states, axis=1)
    fit = fit_decay(power.time, norms, window=(book.t_final / 2, book.t_final))
    return {
        "title": book.title,
        "times": times,
        "power_state_norm": [float(np.interp(t, power.time, norms)) for t in times],
        "original_error": _norms(original, "original_error", times),
        "decay_fit": {
            **fit.as_dict(),
            "signal": "||power state||",
            "note": "within 200 s the saturations are active: the decrease is slow and nearly linear, "
            "not the asymptotic regime; see local_decay_fit",
        },
        "local_decay_fit": _local_decay(),
        "parameters": book.parameters(),
        "status": {"power": power.status, "original": original.status},
        "power_vs_original_max_difference": float(
            np.abs(power.chained_states - original.chained_states).max()
        ),
        "seed_as_printed_converged": False if not seeds else all(s["converged"] for s in seeds.values()),
        "seed_as_printed": seeds,
    }


def _seed_runs(times) -> dict:
    runs = {}
    for label, saturation in (
        ("smooth (4.39)", None),
        ("saturated (4.40)", scenario_c().controller.saturation),
    ):
        scenario = scenario_c(variant="seed", saturation=saturation)
        run = scenario.run("power")
        norms = np.linalg.norm(run.states, axis=1)
        runs[label] = {
            "status": run.status,
            "message": run.message,
            "power_state_norm": [
                float(np.interp(t, run.time, norms)) if t <= run.time[-1] else None for t in times
            ],
            "converged": bool(run.completed and norms[-1] < 1e-3 * norms[0]),
        }
    return runs


def reproduce(out: str | Path = "reproduce-output", *, quiet: bool = False) -> dict:
    """Run scenarios A, B, C, write the figures and ``summary.json`` into ``out``; return the summary."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .figures import FIGURES, figure_file_name, make_figure

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)

    def say(text: str) -> None:
        if not quiet:
            print(text, flush=True)

    summary: dict = {"scenarios": {}}
    originals: dict[str, ClosedLoopResult] = {}
    for key, scenario in (("A", scenario_a()), ("B", scenario_b())):
        start = _time.perf_counter()
        chained = scenario.run("chained")
        original = scenario.run("original")
        originals[key] = original
        summary["scenarios"][key] = _tracking_summary(scenario, chained, original)
        final = summary["scenarios"][key]["chained_error"][-1]
        say(
            f"[{key}] {scenario.title}: {chained.message}; final chained error {final:.2e} "
            f"({_time.perf_counter() - start:.1f} s)"
        )
    start = _time.perf_counter()
    book = scenario_c()
    power = book.run("power")
    original = book.run("original")
    originals["C"] = original
    seeds = _seed_runs(book.summary_times)
    summary["scenarios"]["C"] = _point_summary(book, power, original, seeds)
    norm_c = summary["scenarios"]["C"]["power_state_norm"]
    seed_status = ", ".join(f"{k}: {v['status']}" for k, v in seeds.items())
    say(
        f"[C] {book.title}: {power.message}; |power state| {norm_c[0]:.3g} -> {norm_c[-1]:.3g}; "
        f"seed as printed: {seed_status} "
        f"({_time.perf_counter() - start:.1f} s)"
    )
    start = _time.perf_counter()
    for number, spec in FIGURES.items():
        fig = make_figure(number, originals[spec.scenario])
        fig.savefig(out / figure_file_name(number), dpi=110)
        plt.close(fig)
    say(f"[figures] wrote {len(FIGURES)} figures to {out}/ ({_time.perf_counter() - start:.1f} s)")
    (out / "summary.json").write_text(json.dumps(summary, indent=2), encoding="utf-8")
    say(f"[summary] {out / 'summary.json'}")
    return summary


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point (``python -m nonholonomic``)."""
    parser = argparse.ArgumentParser(prog="python -m nonholonomic", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    rep = commands.add_parser(
        "reproduce", help="run scenarios A, B, C; write figures 4.1-4.34 and summary.json"
    )
    rep.add_argument("--out", default="reproduce-output", help="output folder (default: reproduce-output)")
    rep.add_argument("--quiet", action="store_true", help="no progress lines")
    args = parser.parse_args(argv)
    if args.command == "reproduce":
        reproduce(args.out, quiet=args.quiet)
    return 0
