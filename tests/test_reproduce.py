"""The command for readers without Jupyter: python -m nonholonomic reproduce."""

from __future__ import annotations

import json
import subprocess
import sys

from nonholonomic.book.figures import FIGURES, figure_file_name


def test_reproduce_writes_every_figure_and_the_documented_summary(tmp_path):
    out = tmp_path / "out"
    done = subprocess.run(
        [sys.executable, "-m", "nonholonomic", "reproduce", "--out", str(out)],
        capture_output=True,
        stdin=subprocess.DEVNULL,  # xdist workers talk to the controller over stdin
        text=True,
        timeout=600,
        check=True,
    )
    lines = done.stdout.splitlines()
    assert any(line.startswith("[A]") for line in lines)
    assert any(line.startswith("[B]") for line in lines)
    assert any(line.startswith("[C]") for line in lines)
    assert any(line.startswith("[D]") for line in lines)
    for name in [figure_file_name(number) for number in FIGURES] + ["fig4_C_arrival.png", "fig_D_decay.png"]:
        path = out / name
        assert path.exists() and path.stat().st_size > 5000, f"figure {name} missing or empty"
    summary = json.loads((out / "summary.json").read_text())
    a, b, c = (summary["scenarios"][k] for k in "ABC")
    fast = summary["scenarios"]["C_faster_saturation"]
    assert a["times"] == [0, 1, 2, 5, 10, 20]
    assert c["times"] == [0, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 1500, 2000, 2500]
    for s in (a, b):
        assert len(s["chained_error"]) == len(s["times"]) == len(s["original_error"])
        assert s["chained_error"][-1] < 1e-6 * s["chained_error"][0]  # converged
        assert s["seed_as_printed_converged"] is True
        assert {"gains", "poles", "initial_state"} <= set(s["parameters"])
    assert len(b["output_error"]) == len(b["times"])
    # scenario C parks: the power-state norm ends at or below 10 % of its start, the position within 5 cm
    for entry in (c, fast):
        norms = entry["power_state_norm"]
        assert len(norms) == len(entry["times"]) == len(entry["original_error"])
        assert entry["parked"] is True and norms[-1] <= 0.1 * norms[0], norms
        assert entry["status"] == {"power": "completed", "original": "completed"}
        law = entry["tail_law"]
        assert abs(law["slope"] - law["predicted"]) < 0.05 * law["predicted"], law
    assert 1500 < c["arrival_time"] < 1750, c["arrival_time"]  # the seed's levels: about 1,620 s
    assert 400 < fast["arrival_time"] < 600, fast["arrival_time"]  # the faster levels: about 500 s
    assert fast["parameters"]["saturation"] == {"rho": 0.5, "z1": 0.5, "z2": 0.5, "eps": 0.001}
    assert c["seed_as_printed"]["smooth (4.39)"]["status"] == "diverged"
    assert c["seed_as_printed_converged"] is False
    assert c["local_decay_fit"]["better"] == "algebraic"
    assert 0.35 < c["local_decay_fit"]["algebraic_exponent"] < 0.65
    assert {"exponential_rate", "algebraic_exponent", "better"} <= set(c["decay_fit"])
    # scenario D: the homogeneous law from C's start, rho-exponential (the done-when)
    d = summary["scenarios"]["D"]
    assert d["parameters"]["initial_state"] == c["parameters"]["initial_state"]
    for key in ("homogeneous_norm", "power_state_norm", "original_error"):
        assert len(d[key]) == len(d["times"]), key
    assert d["status"] == {"power": "completed", "original": "completed"}
    rho = d["homogeneous_norm"]
    assert rho[-1] <= 1e-3 * rho[0] and d["reached_fraction"] is True, rho
    assert d["power_state_norm"][0] == c["power_state_norm"][0]  # the same norm, the same start
    fit = d["decay_fit"]
    assert {"exponential_rate", "exponential_r2", "algebraic_exponent", "algebraic_r2", "better"} <= set(fit)
    assert fit["better"] == "exponential" and fit["exponential_r2"] > 0.99, fit
    assert fit["exponential_rate"] > 0, fit
    race = d["time_to_0.1_percent"]
    c_time = race["C"] if race["C"] is not None else race["C_horizon"]
    assert race["D"] is not None and 10 * race["D"] <= c_time, race
    assert d["power_vs_original_max_difference"] < 1e-6
    # the robustness section: every controller of the book, measures against noise and saturation
    robustness = summary["robustness"]
    assert set(robustness) == {"A", "B", "C", "D", "sigma"}
    assert (out / "fig_robustness.png").stat().st_size > 5000
    for key, entry in robustness.items():
        levels, bounds = entry["noise_levels"], entry["ultimate_bound"]
        assert len(levels) >= 3 and len(bounds) == len(levels), key
        for name in ("time_to_epsilon", "decay_rate", "ise", "peak_input", "rms_input", "total_variation"):
            assert len(entry[name]) == len(levels), (key, name)
        # a bound is reported exactly where some run completed
        assert [b is None for b in bounds] == [f == 0 for f in entry["completed_fraction"]], key
        sat = entry["saturation"]
        assert all(p is None or p <= level for p, level in zip(sat["peak_input"], entry["saturation_levels"]))
    for key in ("A", "B", "C", "D"):  # the smooth and homogeneous laws ride out the noise
        entry = robustness[key]
        assert entry["completed_fraction"] == [1.0] * len(entry["noise_levels"]), key
        bounds = entry["ultimate_bound"]
        assert bounds[-1] > bounds[0] >= 0.9 * entry["nominal"]["ultimate_bound"], key
    # the discontinuous law does not: a noisy x1 reaches its singular set x1 = 0
    sigma = robustness["sigma"]
    assert sigma["nominal"]["completed_fraction"] == 1.0
    assert max(sigma["completed_fraction"]) < 1.0
    assert any("x1 = 0" in r for reasons in sigma["stop_reasons"] for r in reasons), sigma["stop_reasons"]
