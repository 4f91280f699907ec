"""``python -m nonholonomic reproduce``: the seed's Chapter 4 without Jupyter.

Runs scenarios A, B and C (see :mod:`nonholonomic.book.scenarios`) on the chained and on the original AUV
plant, writes every figure 4.1-4.34 as ``fig4_NN.png``, the arrival of scenario C as
``fig4_C_arrival.png`` and a ``summary.json`` of this shape::

    {"scenarios": {
      "A": {"times": [0, 1, 2, 5, 10, 20], "chained_error": [...], "original_error": [...],
            "parameters": {...}, "seed_as_printed_converged": true|false, ...},
      "B": {"times": [...], "output_error": [...], "chained_error": [...], "original_error": [...], ...},
      "C": {"times": [0, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 1500, 2000, 2500],
            "power_state_norm": [...], "original_error": [...], "parked": true, "arrival_time": 1624.2,
            "tail_law": {...}, "decay_fit": {...}, "seed_as_printed": {...}, ...},
      "C_faster_saturation": {... the same keys for scenario C with FASTER_SATURATION ...},
      "D": {"times": [0, 1, 2, 5, 10, 20, 30, 40, 50, 60], "homogeneous_norm": [...],
            "power_state_norm": [...], "original_error": [...], "decay_fit": {...},
            "time_to_0.1_percent": {...}, ...}},
     "robustness": {"A": {"noise_levels": [...], "ultimate_bound": [...], "saturation_levels": [...],
                          ...}, "B": {...}, "C": {...}, "D": {...}}}

* ``chained_error`` is ``||x - x_d||`` over the six chained states (from the run on the chained plant);
* ``original_error`` is ``||q - q_d||`` over (x, y, z, phi, theta, psi) with angle errors wrapped to
  (-pi, pi] (from the run on the original AUV plant; for C, q_d is the origin);
* ``output_error`` is ``||z - z_d||`` of the linearizing outputs (x1, x3, x5, x6);
* ``parameters`` holds the gains, poles and initial states used;
* for C, ``parked`` says whether ``power_state_norm`` ends at or below 10 % of its start, ``arrival_time``
  is the time [s] from which the position stays within 5 cm of the target (None if it does not), and
  ``tail_law`` the slope of ``1/|z|^2`` after the arrival (the averaged unsaturated law predicts
  ``c / 2``).

Scenario C runs 2,500 s with the seed's saturation levels, which is long enough to park (the arrival is at
about 1,620 s); ``C_faster_saturation`` runs the same start with
:data:`~nonholonomic.book.scenarios.FASTER_SATURATION`, which arrives at about 500 s (its description says why
these levels and not larger ones).

Scenario D (beyond the seed) runs the homogeneous rho-exponential stabilizer
(:class:`~nonholonomic.control.controllers.HomogeneousStabilizer`) from scenario C's initial state for 60 s:
``homogeneous_norm`` is rho (:data:`~nonholonomic.control.controllers.homogeneous.POWER_NORM`),
``power_state_norm`` the Euclidean norm of the power state (as for C), ``decay_fit`` the fit of rho's
decay, and ``time_to_0.1_percent`` compares the times from which D's and C's power-state norms stay below
0.1 % of their starts (C's horizon if C never gets there).  ``fig_D_decay.png`` shows both on log axes.

``robustness`` (see :func:`robustness_section`) holds, for every controller of the book, seeded
Monte-Carlo measures of its sampled-data loop on the AUV under measurement noise and under actuator
saturation; ``fig_robustness.png`` draws their ultimate bounds.

For A and B the seed's law with its printed gains *is* the library's (poles at -2 give k1 = k6 = 2,
k2..k5 = 4, k_v = k_p = 4), so ``seed_as_printed_converged`` reports whether that run converged.  For C
the book presents the corrected, saturated law; the seed's law as printed (smooth and saturated) is
reported beside it under ``seed_as_printed``.
"""

from __future__ import annotations

import json
import os
import tempfile
import time as _time
from pathlib import Path

import numpy as np

from ..analysis.diagnostics import fit_decay
from ..cli import main  # the command line lives in cli.py (it parses before importing this module)
from ..core.errors import ArgumentError, ArgumentTypeError
from ..sim.closed_loop import ClosedLoopResult
from .scenarios import FASTER_SATURATION, Scenario, scenario_a, scenario_b, scenario_c, scenario_d

__all__ = ["main", "prepare_output", "reproduce", "robustness_section", "save_figure"]

CONVERGED = 1e-6  # a run has converged when its final error is below this fraction of the initial
PARKED = 0.1  # a point-stabilization run has parked when its power-state norm ends below this fraction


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
        "status": {"chained": str(chained.status), "original": str(original.status)},
        "chained_vs_original_max_difference": float(
            np.abs(chained.chained_states - original.chained_states).max()
        ),
    }
    if chained.output_error is not None:
        out["output_error"] = _norms(chained, "output_error", times)
    return out


def _local_decay() -> dict:
    """The smooth corrected law near the origin: the algebraic rate theory predicts (|z| ~ t^(-1/2))."""
    from ..control.controllers import PowerFormStabilizer
    from ..sim.closed_loop import simulate_closed_loop

    start = 0.2 * np.asarray(scenario_c().initial_state)
    run = simulate_closed_loop(
        PowerFormStabilizer(variant="corrected"), "power", start, 1000.0, timepts=np.linspace(0, 1000, 2001)
    )
    z = np.linalg.norm(run.states[:, 4:], axis=1)
    fit = fit_decay(run.time, z, window=(500.0, 1000.0))
    return {
        "law": "smooth corrected (4.39), no saturation",
        "initial_state": start.tolist(),
        "status": str(run.status),
        "signal": "||(z1, z2)||",
        **fit.as_dict(),
        "theory": "algebraic, |z| ~ t^(-1/2) (averaged z' ~ -(c/4) |z|^2 z)",
    }


def _point_summary(scenario: Scenario, power: ClosedLoopResult, original: ClosedLoopResult) -> dict:
    from .figures import arrival_time

    times = list(scenario.summary_times)
    norms = np.linalg.norm(power.states, axis=1)
    arrival = arrival_time(original)
    tail_start = arrival if arrival is not None else scenario.t_final / 2
    fit = fit_decay(power.time, norms, window=(tail_start, scenario.t_final))
    tail = power.time >= tail_start
    inverse_square = 1.0 / np.sum(power.states[tail, 4:6] ** 2, axis=1)
    c = float(scenario.controller.c2)
    return {
        "title": scenario.title,
        "times": times,
        "power_state_norm": [float(np.interp(t, power.time, norms)) for t in times],
        "original_error": _norms(original, "original_error", times),
        "parked": bool(power.completed and norms[-1] <= PARKED * norms[0]),
        "arrival_time": arrival,
        "tail_law": {
            "signal": "1/|z|^2 (power coordinates z1, z2)",
            "window": [float(tail_start), float(scenario.t_final)],
            "slope": float(np.polyfit(power.time[tail], inverse_square, 1)[0]),
            "predicted": c / 2,
            "meaning": "|z| ~ (c t / 2)^(-1/2): algebraic, the averaged unsaturated law",
        },
        "decay_fit": {
            **fit.as_dict(),
            "signal": "||power state||",
            "note": "after the arrival; the saturated phase before it decreases |z_j| at a constant rate",
        },
        "parameters": scenario.parameters(),
        "status": {"power": str(power.status), "original": str(original.status)},
        "power_vs_original_max_difference": float(
            np.abs(power.chained_states - original.chained_states).max()
        ),
    }


FRACTION_D = 1e-3  # scenario D: the level (of the start) its norms must reach


def _exponential_summary(
    scenario: Scenario, power: ClosedLoopResult, original: ClosedLoopResult, c_power: ClosedLoopResult
) -> dict:
    """Scenario D: rho and the power-state norm at the summary times, the decay fit, the race with C."""
    from ..analysis.diagnostics import time_to_fraction
    from ..control.controllers.homogeneous import POWER_NORM

    times = list(scenario.summary_times)
    rho = POWER_NORM(power.states)
    norms = np.linalg.norm(power.states, axis=1)
    c_norms = np.linalg.norm(c_power.states, axis=1)
    window = (scenario.t_final / 12, 5 * scenario.t_final / 6)
    fit = fit_decay(power.time, rho, window=window)
    d_time = time_to_fraction(power.time, norms, FRACTION_D)
    c_time = time_to_fraction(c_power.time, c_norms, FRACTION_D)
    c_bound = c_time if c_time is not None else float(c_power.time[-1])
    return {
        "title": scenario.title,
        "times": times,
        "homogeneous_norm": [float(np.interp(t, power.time, rho)) for t in times],
        "power_state_norm": [float(np.interp(t, power.time, norms)) for t in times],
        "original_error": _norms(original, "original_error", times),
        "homogeneous_norm_final_ratio": float(rho[-1] / rho[0]),
        "reached_fraction": bool(power.completed and rho[-1] <= FRACTION_D * rho[0]),
        "decay_fit": {
            **fit.as_dict(),
            "signal": "homogeneous norm rho (power coordinates, p = 4)",
            "averaged_rate": scenario.controller.averaged_rate() / 2,
        },
        "time_to_0.1_percent": {
            "signal": "||power state|| / its initial value",
            "D": d_time,
            "C": c_time,
            "C_horizon": float(c_power.time[-1]),
            "speedup": None if d_time is None else c_bound / max(d_time, 1e-12),
        },
        "parameters": scenario.parameters(),
        "status": {"power": str(power.status), "original": str(original.status)},
        "power_vs_original_max_difference": float(
            np.abs(power.chained_states - original.chained_states).max()
        ),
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
            "status": str(run.status),
            "message": run.message,
            "power_state_norm": [
                float(np.interp(t, run.time, norms)) if t <= run.time[-1] else None for t in times
            ],
            "converged": bool(run.completed and norms[-1] < 1e-3 * norms[0]),
        }
    return runs


def _levels(scenario: Scenario) -> str:
    sat = scenario.controller.saturation
    return f"({sat.rho:g}, {sat.z1:g}, {sat.z2:g})"


def reproduce(out: str | Path = "reproduce-output", *, quiet: bool = False) -> dict:
    """Run scenarios A, B, C, D, write the figures and ``summary.json`` into ``out``; return the summary.

    Parameters
    ----------
    out : str or path-like, default "reproduce-output"
        The output folder, created if needed and checked writable before anything is simulated.
    quiet : bool, default False
        Do not print a line per scenario.

    Returns
    -------
    dict
        The summary written to ``summary.json``.

    Examples
    --------
    A full reproduction takes minutes; a bad output folder is refused at once:

    >>> import tempfile, pathlib
    >>> existing = pathlib.Path(tempfile.mkdtemp()) / "a file"
    >>> _ = existing.write_text("not a folder")
    >>> reproduce(existing, quiet=True)
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: reproduce: --out must be a folder ...; got ... (an existing file)
    """
    import matplotlib

    matplotlib.use("Agg")

    out = prepare_output(out)
    job = _Reproduction(out, quiet)
    job.tracking()
    job.point_stabilization()
    job.exponential()
    job.robustness()
    # the summary first: a figure that fails to write never costs the numbers
    summary_path = out / "summary.json"
    summary_path.write_text(json.dumps(job.summary, indent=2), encoding="utf-8")
    failed = job.figures()
    job.say(f"[summary] {summary_path}")
    if failed:
        raise OSError(
            f"{len(failed)} figure(s) could not be written ({'; '.join(failed)}); {summary_path} was written"
        )
    return job.summary


class _Reproduction:
    """The steps of :func:`reproduce`: each runs one part, adds it to ``summary`` and says a line."""

    def __init__(self, out: Path, quiet: bool):
        self.out, self.quiet = out, quiet
        self.summary: dict = {"scenarios": {}}
        self.originals: dict[str, ClosedLoopResult] = {}  # the run on the AUV of each figure's scenario

    def say(self, text: str) -> None:
        """Print a line (unless quiet)."""
        if not self.quiet:
            print(text, flush=True)

    def tracking(self) -> None:
        """Scenarios A and B on the chained and the original plant."""
        for key, scenario in (("A", scenario_a()), ("B", scenario_b())):
            start = _time.perf_counter()
            chained = scenario.run("chained")
            original = scenario.run("original")
            self.originals[key] = original
            self.summary["scenarios"][key] = _tracking_summary(scenario, chained, original)
            final = self.summary["scenarios"][key]["chained_error"][-1]
            self.say(
                f"[{key}] {scenario.title}: {chained.message}; final chained error {final:.2e} "
                f"({_time.perf_counter() - start:.1f} s)"
            )

    def point_stabilization(self) -> None:
        """Scenario C (the book's levels and the faster ones) and the seed's laws as printed."""
        start = _time.perf_counter()
        self.book = book = scenario_c()
        self.power = book.run("power")
        self.originals["C"] = book.run("original")
        seeds = _seed_runs(book.summary_times)
        self.summary["scenarios"]["C"] = c_summary = _point_summary(book, self.power, self.originals["C"])
        c_summary["local_decay_fit"] = _local_decay()
        c_summary["seed_as_printed_converged"] = (
            False if not seeds else all(s["converged"] for s in seeds.values())
        )
        c_summary["seed_as_printed"] = seeds
        self.faster = faster = scenario_c(saturation=FASTER_SATURATION)
        self.faster_original = faster.run("original")
        self.summary["scenarios"]["C_faster_saturation"] = fast_summary = _point_summary(
            faster, faster.run("power"), self.faster_original
        )
        seed_status = ", ".join(f"{k}: {v['status']}" for k, v in seeds.items())
        for label, entry in (("C", c_summary), ("C, faster saturation", fast_summary)):
            norm = entry["power_state_norm"]
            arrival = "never" if entry["arrival_time"] is None else f"{entry['arrival_time']:.0f} s"
            self.say(
                f"[{label}] {book.t_final:g} s: |power state| {norm[0]:.3g} -> {norm[-1]:.3g} "
                f"({'parked' if entry['parked'] else 'NOT parked'}); within 5 cm from {arrival}"
            )
        self.say(f"[C] seed as printed: {seed_status} ({_time.perf_counter() - start:.1f} s)")

    def exponential(self) -> None:
        """Scenario D (the homogeneous law) from C's start, against C."""
        start = _time.perf_counter()
        exponential = scenario_d()
        self.d_power = exponential.run("power")
        d_original = exponential.run("original")
        self.summary["scenarios"]["D"] = d = _exponential_summary(
            exponential, self.d_power, d_original, self.power
        )
        race = d["time_to_0.1_percent"]
        self.say(
            f"[D] {exponential.t_final:g} s: rho {d['homogeneous_norm'][0]:.3g} -> "
            f"{d['homogeneous_norm'][-1]:.3g}, "
            f"rate {d['decay_fit']['exponential_rate']:.3f} 1/s; "
            f"||power state|| below 0.1 % from {race['D']:.1f} s (C: "
            f"{'never' if race['C'] is None else format(race['C'], '.0f') + ' s'} "
            f"in {race['C_horizon']:g} s) ({_time.perf_counter() - start:.1f} s)"
        )

    def robustness(self) -> None:
        """Every controller of the book under noise and saturation."""
        start = _time.perf_counter()
        self.sweeps = _robustness_sweeps()
        self.summary["robustness"] = robustness_section(self.sweeps)
        self.say(f"[robustness] {len(self.sweeps)} controllers under noise and saturation "
                 f"({_time.perf_counter() - start:.1f} s)")  # fmt: skip

    def figures(self) -> list[str]:
        """Write figures 4.1-4.34, C's arrival, D's decay and the robustness figure; those that failed."""
        import matplotlib.pyplot as plt

        from ..robustness.plots import plot_robustness
        from .figures import FIGURES, figure_file_name, make_arrival_figure, make_figure

        start = _time.perf_counter()
        failed: list[str] = []
        for number, spec in FIGURES.items():
            fig = make_figure(number, self.originals[spec.scenario])
            save_figure(fig, self.out / figure_file_name(number), failed)
            plt.close(fig)
        fig = make_arrival_figure(
            {
                f"seed's levels {_levels(self.book)}": self.originals["C"],
                f"faster levels {_levels(self.faster)}": self.faster_original,
            }
        )
        fig.suptitle(
            f"Scenario C on the AUV over {self.book.t_final:g} s, saturation bounds (delta_rho, delta_z1, "
            "delta_z2) as given: the arrival and the decay law"
        )
        save_figure(fig, self.out / "fig4_C_arrival.png", failed)
        plt.close(fig)
        save_figure(fig := _decay_figure(self.power, self.d_power), self.out / "fig_D_decay.png", failed)
        plt.close(fig)
        fig = plot_robustness(self.sweeps)
        save_figure(fig, self.out / "fig_robustness.png", failed)
        plt.close(fig)
        written = len(FIGURES) + 3 - len(failed)
        self.say(f"[figures] wrote {written} figures to {self.out}/ ({_time.perf_counter() - start:.1f} s)")
        return failed


def _decay_figure(c_power: ClosedLoopResult, d_power: ClosedLoopResult):
    """Scenario D beside scenario C on log axes (power-state norms, and D's rho)."""
    from ..control.controllers.homogeneous import POWER_NORM
    from .figures import make_decay_figure

    fig = make_decay_figure(
        {
            "C, smooth law (saturated), ||power state||": (
                c_power.time,
                np.linalg.norm(c_power.states, axis=1),
            ),
            "D, homogeneous law, ||power state||": (d_power.time, np.linalg.norm(d_power.states, axis=1)),
            "D, homogeneous law, rho": (d_power.time, POWER_NORM(d_power.states)),
        },
        level=FRACTION_D,
    )
    fig.suptitle("Scenario D (homogeneous, rho-exponential) beside scenario C (smooth), from the same start")
    return fig


#: Noise levels (m and rad) and actuator limits of the robustness section, and the runs per noise level.
ROBUSTNESS_NOISE = (0.001, 0.003, 0.01, 0.03)
ROBUSTNESS_SATURATION = (1.0, 2.0, 5.0, 20.0)
ROBUSTNESS_RUNS = 4


def _robustness_sweeps(keys=None) -> dict:
    """Per controller of the book: its nominal batch and its sweeps over noise and saturation."""
    from ..robustness import book_cases, sweep

    out = {}
    for key, case in book_cases(keys).items():
        nominal = case.run(runs=1, seed=0)
        noise = sweep(case, "noise", ROBUSTNESS_NOISE, runs=ROBUSTNESS_RUNS, seed=0, keep_runs=False)
        saturation = sweep(case, "saturation", ROBUSTNESS_SATURATION, runs=1, seed=0, keep_runs=False)
        out[key] = {"case": case, "nominal": nominal, "noise": noise, "saturation": saturation}
    return out


def robustness_section(sweeps: dict | None = None) -> dict:
    """The ``robustness`` section of ``summary.json``: one entry per controller of the book.

    Each entry holds the case (controller, plant, error measure, sample period, horizon), the measures of
    the noise-free sampled loop (``nominal``: the floor the zero-order hold sets), ``noise_levels`` with
    one value per level of every measure of :data:`~nonholonomic.robustness.METRICS` (means over
    ``runs`` seeded runs; ``ultimate_bound`` first among them), and the same against
    ``saturation_levels`` (one noise-free run per level) under ``saturation``.  None marks a measure that
    is undefined (no run completed, or a run never got within ``eps``).

    Parameters
    ----------
    sweeps : dict, optional
        Precomputed sweeps by controller key, each with ``"case"``, ``"noise"`` and ``"saturation"``
        entries (default: run the book's sweeps, which takes a while).

    Examples
    --------
    >>> section = robustness_section(_robustness_sweeps(["B"]))
    >>> b = section["B"]
    >>> len(b["noise_levels"]) == len(b["ultimate_bound"]) >= 3
    True
    >>> all(p <= level for p, level in zip(b["saturation"]["peak_input"], b["saturation_levels"]))
    True
    """
    sweeps = _robustness_sweeps() if sweeps is None else sweeps
    section = {}
    for key, entry in sweeps.items():
        case, noise, saturation = entry["case"], entry["noise"].as_dict(), entry["saturation"].as_dict()
        section[key] = {
            "controller": case.controller.name,
            "plant": case.plant,
            "error": case.error,
            "period": case.period,
            "t_final": case.t_final,
            "eps": case.eps,
            "runs": ROBUSTNESS_RUNS,
            "seed": 0,
            "nominal": entry["nominal"].summary(),
            "noise_levels": noise.pop("levels"),
            **{k: v for k, v in noise.items() if k not in ("parameter", "runs")},
            "saturation_levels": saturation.pop("levels"),
            "saturation": {k: v for k, v in saturation.items() if k not in ("parameter", "runs")},
        }
    return section


def prepare_output(out) -> Path:
    """The output folder, created if needed and checked writable *before* anything is simulated.

    Raises
    ------
    ArgumentError
        If ``out`` is an existing file, cannot be created, or is not writable (the message says why).

    Parameters
    ----------
    out : str or path-like
        The folder.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> prepare_output(folder / "out").is_dir()
    True
    >>> (folder / "file").write_text("x")
    1
    >>> prepare_output(folder / "file")
    Traceback (most recent call last):
    ...
    nonholonomic.core.errors.ArgumentError: reproduce: --out must be a folder ...; got ... (an existing file)
    """
    where = "reproduce"
    if not isinstance(out, (str, os.PathLike)) or not str(out):
        raise ArgumentTypeError(where, "--out", "a folder path", out)
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise ArgumentError(
            where, "--out", "a folder (or a path where one can be made)", f"{path}", detail="an existing file"
        )
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".write-test-"):
            pass
    except OSError as error:
        reason = error.strerror or type(error).__name__
        raise ArgumentError(
            where, "--out", "a folder that can be created and written", f"{path}", detail=reason
        ) from None
    return path


def save_figure(fig, path: Path, failed: list[str]) -> None:
    """Save ``fig`` to ``path``; on failure record ``"name: reason"`` in ``failed`` and carry on.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : path-like
        Where to write it (the format follows the suffix); written at 110 dpi.
    failed : list of str
        Collects ``"file name: reason"`` for each figure that could not be written.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import matplotlib.pyplot as plt
    >>> fig = plt.figure()
    >>> failed = []
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> save_figure(fig, folder / "fig.png", failed)
    >>> save_figure(fig, folder / "missing" / "fig.png", failed)
    >>> (folder / "fig.png").exists(), failed
    (True, ['fig.png: No such file or directory'])
    >>> plt.close(fig)
    """
    try:
        fig.savefig(path, dpi=110)
    except OSError as error:
        failed.append(f"{Path(path).name}: {error.strerror or error}")
