"""``import nonholonomic`` stays light, and the command line answers ``--help`` at once (issue 12)."""

from __future__ import annotations

import json
import subprocess
import sys
import time

HEAVY = ("matplotlib", "ipywidgets", "IPython", "numba", "sympy", "scipy")


def _python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True,
        stdin=subprocess.DEVNULL,
    )  # fmt: skip


def test_import_loads_no_plotting_widgets_or_ipython():
    done = _python(
        f"import json, sys, nonholonomic; print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))"
    )
    loaded = json.loads(done.stdout)
    assert loaded == [], f"import nonholonomic loaded {loaded}; submodules must be imported on first use"


def test_the_system_module_loads_no_plotting_or_widgets():
    code = (
        "import json, sys; import nonholonomic as nh; nh.models.unicycle().rhs([0, 0, 0], [1, 0]); "
        "print(json.dumps([m for m in ('matplotlib', 'ipywidgets', 'IPython') if m in sys.modules]))"
    )
    loaded = json.loads(_python(code).stdout)
    assert loaded == [], f"building and evaluating a model loaded {loaded}"


def test_help_answers_within_a_second():
    best = float("inf")
    for _ in range(3):  # the best of three: a busy machine may delay one start
        start = time.perf_counter()
        done = subprocess.run(
            [sys.executable, "-m", "nonholonomic", "--help"], capture_output=True, text=True, timeout=60,
            check=False, stdin=subprocess.DEVNULL,
        )  # fmt: skip
        best = min(best, time.perf_counter() - start)
        assert done.returncode == 0 and "reproduce" in done.stdout, f"--help failed: {done.stderr}"
    assert best < 1.0, f"python -m nonholonomic --help took {best:.2f} s (at best of 3); it must parse first"
