"""The cost of compiling a closed loop, paid once: first compile, and reuse by a fresh process.

Run:  .venv/bin/python benchmarks/bench_jit.py

Each measurement runs in a new Python process with its own empty kernel cache (``NONHOLONOMIC_CACHE_DIR``),
after ``import nonholonomic`` and after the integrator itself is loaded (``nonholonomic.sim.dop853``, which
numba compiles once per installation):

* first compile: the first ``simulate_closed_loop`` of scenario A on the original AUV, split into the
  symbolic work (deriving the AUV's chained form and composing law, input map, plant and reference) and the
  rest (generating the scalar code, numba compiling it, writing the cache, and the run itself);
* reuse: the same first run in a second fresh process that finds the kernels in the cache.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import textwrap

PROBE = textwrap.dedent(
    """
    import json, time
    import nonholonomic as nh
    import nonholonomic.sim.dop853
    from nonholonomic.sim import ORIGINAL, cache, closed_loop_kernels as kernels
    timing = {}
    scenario = nh.scenarios.scenario_a()
    start = time.perf_counter()
    nh.forms.auv_chained()  # the AUV model and its chained form, derived with sympy
    timing["symbolic_model_s"] = time.perf_counter() - start
    generate, load = kernels._generate, cache._import
    def timed_generate(*args):
        start = time.perf_counter()
        out = generate(*args)
        timing["compose_and_generate_s"] = time.perf_counter() - start
        return out
    def timed_import(path):
        start = time.perf_counter()
        out = load(path)
        timing["numba_compile_or_load_s"] = time.perf_counter() - start
        return out
    kernels._generate, cache._import = timed_generate, timed_import
    start = time.perf_counter()
    kernels.compiled_closed_loop(scenario.controller, ORIGINAL, scenario.reference)
    timing["closed_loop_ready_s"] = time.perf_counter() - start
    start = time.perf_counter()
    assert scenario.run("original").completed
    timing["first_run_s"] = time.perf_counter() - start
    print(json.dumps(timing))
    """
)


def probe(cache: str) -> dict:
    env = {**os.environ, "NONHOLONOMIC_CACHE_DIR": cache}
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    with tempfile.TemporaryDirectory() as cache:
        first = probe(cache)
        again = probe(cache)
    print("scenario A's closed loop on the original AUV, each in a fresh process:")
    print(f"  the AUV model and its chained form (sympy, every process): {first['symbolic_model_s']:.2f} s")
    print("  first compile (empty cache):")
    compose = first["compose_and_generate_s"]
    print(f"    compose law, input map, plant, reference and generate code: {compose:.2f} s")
    print(f"    numba compile of the kernels: {first['numba_compile_or_load_s']:.2f} s")
    ready, run = first["closed_loop_ready_s"], first["first_run_s"]
    print(f"    closed loop ready: {ready:.2f} s; first run after that {run:.3f} s")
    print("  reuse (a second fresh process, same cache):")
    print(f"    closed loop ready (kernels loaded, nothing generated): {again['closed_loop_ready_s']:.3f} s")
    print(f"    first run after that: {again['first_run_s']:.3f} s")


if __name__ == "__main__":
    main()
