"""The command line refuses bad arguments before simulating: one line on stderr, exit status 2 (issue 11)."""

from __future__ import annotations

import subprocess
import sys
import time

import matplotlib
import pytest

from nonholonomic.book.reproduce import prepare_output, save_figure
from nonholonomic.core.errors import ArgumentError, ArgumentTypeError

matplotlib.use("Agg")


def _run(*args: str):
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "nonholonomic", *args],
        capture_output=True,
        stdin=subprocess.DEVNULL,  # xdist workers talk to the controller over stdin
        text=True,
        timeout=120,
        check=False,
    )
    return done, time.perf_counter() - start


@pytest.mark.parametrize("kind", ["an existing file", "a path below a file"])
def test_bad_out_is_refused_in_one_line_before_simulating(tmp_path, kind):
    existing = tmp_path / "summary.txt"
    existing.write_text("not a folder")
    out = existing if kind == "an existing file" else existing / "figures"
    done, seconds = _run("reproduce", "--out", str(out))
    assert done.returncode == 2, f"expected exit status 2 for {kind}; got {done.returncode}: {done.stderr}"
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, f"expected one line; got {done.stderr!r}"
    assert "--out" in lines[0] and str(out) in lines[0], f"the error must name --out and the path: {lines[0]}"
    assert done.stdout == "", f"nothing may run before the check; printed {done.stdout!r}"
    assert seconds < 60, f"the refusal must come before any simulation; it took {seconds:.1f} s"
    assert existing.read_text() == "not a folder", "the existing file must be left alone"


def test_unknown_command_exits_2():
    done, _ = _run("reproduc")
    assert done.returncode == 2 and "Traceback" not in done.stderr


def test_prepare_output_creates_and_checks_the_folder(tmp_path):
    assert prepare_output(tmp_path / "a" / "b").is_dir()
    assert list((tmp_path / "a" / "b").iterdir()) == [], "the write test must leave no file behind"
    with pytest.raises(ArgumentTypeError, match="--out"):
        prepare_output(3)
    (tmp_path / "f").write_text("x")
    with pytest.raises(ArgumentError, match="existing file"):
        prepare_output(tmp_path / "f")


def test_a_figure_that_fails_to_write_is_recorded_and_the_run_goes_on(tmp_path):
    import matplotlib.pyplot as plt

    fig = plt.figure()
    failed: list[str] = []
    save_figure(fig, tmp_path / "missing" / "fig.png", failed)
    save_figure(fig, tmp_path / "fig.png", failed)
    plt.close(fig)
    assert len(failed) == 1 and failed[0].startswith("fig.png"), f"expected one failure; got {failed}"
    assert (tmp_path / "fig.png").stat().st_size > 0, "the second figure must still be written"
