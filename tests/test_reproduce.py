"""The command for readers without Jupyter: python -m nonholonomic reproduce."""

from __future__ import annotations

import json
import subprocess
import sys

from nonholonomic.figures import FIGURES, figure_file_name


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
    for number in FIGURES:
        path = out / figure_file_name(number)
        assert path.exists() and path.stat().st_size > 5000, f"figure {number} missing or empty"
    summary = json.loads((out / "summary.json").read_text())
    a, b, c = (summary["scenarios"][k] for k in "ABC")
    assert a["times"] == [0, 1, 2, 5, 10, 20]
    assert c["times"] == [0, 1, 2, 5, 10, 20, 50, 100, 200]
    for s in (a, b):
        assert len(s["chained_error"]) == len(s["times"]) == len(s["original_error"])
        assert s["chained_error"][-1] < 1e-6 * s["chained_error"][0]  # converged
        assert s["seed_as_printed_converged"] is True
        assert {"gains", "poles", "initial_state"} <= set(s["parameters"])
    assert len(b["output_error"]) == len(b["times"])
    assert len(c["power_state_norm"]) == len(c["times"])
    assert c["power_state_norm"][-1] < c["power_state_norm"][2]  # decreasing after the transient
    assert c["seed_as_printed"]["smooth (4.39)"]["status"] == "diverged"
    assert c["seed_as_printed_converged"] is False
    assert c["local_decay_fit"]["better"] == "algebraic"
    assert 0.35 < c["local_decay_fit"]["algebraic_exponent"] < 0.65
    assert {"exponential_rate", "algebraic_exponent", "better"} <= set(c["decay_fit"])
