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
    from nonholonomic.sim import closed_loop_kernels as kernels
    timing = {}
    original = kernels._generate
    def timed(*args):
        start = time.perf_counter()
        nh.forms.auv_chained()
        timing["auv_chained_s"] = time.perf_counter() - start
        start = time.perf_counter()
        out = original(*args)
        timing["compose_and_generate_s"] = time.perf_counter() - start
        return out
    kernels._generate = timed
    scenario = nh.scenarios.scenario_a()
    start = time.perf_counter()
    run = scenario.run("original")
    timing["first_run_s"] = time.perf_counter() - start
    assert run.completed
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
    symbolic = first["auv_chained_s"] + first["compose_and_generate_s"]
    print(f"first compile of scenario A's closed loop (original plant): {first['first_run_s']:.2f} s")
    print(f"  symbolic derivation and code generation: {symbolic:.2f} s "
          f"(of which the AUV's chained form {first['auv_chained_s']:.2f} s)")
    print(f"  numba compile, cache write and the run: {first['first_run_s'] - symbolic:.2f} s")
    print(f"reuse in a fresh process (kernels from the disk cache, no symbolic work): {again['first_run_s']:.3f} s")


if __name__ == "__main__":
    main()
