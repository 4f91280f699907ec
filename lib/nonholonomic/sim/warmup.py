"""Compile (or load) the integrator's machine code once: ``python -m nonholonomic.sim.warmup``.

numba caches the compiled DOP853 on disk the first time it is imported after an install or an edit, which
takes a while (tens of seconds on a slow machine).  ``make test`` and ``make lab`` run this first, so that
the test workers and the notebooks' kernels, which start together, find the cache ready instead of
compiling the same code side by side.
"""

from __future__ import annotations

import time


def main() -> None:
    start = time.perf_counter()
    from . import dop853, dop853_batch, dop853_lanes  # noqa: F401 - importing compiles or loads the cached code

    print(f"nonholonomic: compiled integrator ready in {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main()
