"""Repository-wide pytest setup: the notebooks run as a reader runs them, and their executions are kept.

There is one mode.  nbmake executes every notebook in its own ``python3`` kernel with the settings a reader
gets (no test switch, full horizons and sweeps).  This plugin saves each notebook that nbmake executed
without error, outputs and figures included, to ``build/executed/`` (``NONHOLONOMIC_EXECUTED`` overrides
the folder) together with a record of the run.  ``scripts/build_html.py`` converts those very executions
into the HTML edition, so the book is executed once per run (``make test``; ``make html`` does the same
without the other tests).

Each saved notebook carries ``metadata["nonholonomic"]``: ``{"source_sha256": ..., "seconds": ...,
"executed_by": "nbmake"}``; the hash of the committed source lets the HTML build and its checks refuse
pages that were not executed from the notebooks as they are now.
"""

from __future__ import annotations

import hashlib
import os
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # figures made by the test process itself (the kernels draw inline)

ROOT = Path(__file__).resolve().parent
#: Where the executed notebooks go (the HTML edition is built from there).
EXECUTED = Path(os.environ.get("NONHOLONOMIC_EXECUTED", ROOT / "build" / "executed"))


def source_sha256(path: Path) -> str:
    """The hash that ties an executed notebook (and its HTML page) to its committed source."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _poll_kernel_channels_in_slices() -> None:
    """Make nbclient's waits for kernel messages robust to a missed wake-up (a workaround, test process only).

    ``jupyter_client``'s ``AsyncZMQSocketChannel.get_msg(timeout)`` waits with one ``socket.poll(timeout)``.
    pyzmq's asyncio poll wakes on the socket's edge-triggered descriptor; when that wake-up is missed (seen
    about once in 20-30 notebooks, more often on a loaded machine), the poll returns only when its timeout
    fires, finds the message ready then and goes on: the kernel had answered, but nbclient waited the whole
    cell timeout (300 s) before it saw the reply, between two cells or after the last one.  Polling in slices
    of at most one second bounds that delay to a second; timeouts and results are unchanged.
    """
    import time
    from queue import Empty

    try:
        from jupyter_client.channels import AsyncZMQSocketChannel
    except ImportError:  # pragma: no cover - no Jupyter: no notebooks to run
        return
    if getattr(AsyncZMQSocketChannel.get_msg, "_in_slices", False):
        return

    async def get_msg(self, timeout=None):
        assert self.socket is not None
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            remaining = 1.0 if deadline is None else max(0.0, deadline - time.monotonic())
            if await self.socket.poll(int(1000 * min(1.0, remaining))):
                return await self._recv()
            if deadline is not None and time.monotonic() >= deadline:
                raise Empty

    get_msg._in_slices = True
    AsyncZMQSocketChannel.get_msg = get_msg


def pytest_configure(config):
    _poll_kernel_channels_in_slices()
    # Kernels inherit this process's environment: an Agg backend there would leave every figure out
    # of the executed notebooks (ipykernel picks the inline backend only when MPLBACKEND is unset).
    if os.environ.get("MPLBACKEND", "").lower() == "agg":
        del os.environ["MPLBACKEND"]
    if not getattr(config.option, "nbmake", False):
        return
    try:
        from nbmake import pytest_items
    except ImportError:  # nbmake not installed: nothing to keep
        return
    if getattr(pytest_items.NotebookRun, "_keeps_executions", False):
        return

    original = pytest_items.NotebookRun

    class KeepingNotebookRun(original):
        """nbmake's runner, saving each notebook it executed without error to :data:`EXECUTED`."""

        _keeps_executions = True

        def execute(self):
            import nbformat

            target = EXECUTED / Path(self.filename).name
            target.unlink(missing_ok=True)  # a failed run leaves no earlier execution behind
            sha256 = source_sha256(self.filename)  # the source as nbmake reads it now
            start = time.perf_counter()
            result = super().execute()
            if result.error is None:
                nb = result.nb
                nb.metadata["nonholonomic"] = {
                    "source_sha256": sha256,
                    "seconds": round(time.perf_counter() - start, 1),
                    "executed_by": "nbmake",
                }
                EXECUTED.mkdir(parents=True, exist_ok=True)
                partial = target.with_suffix(".partial")
                nbformat.write(nb, str(partial))
                partial.replace(target)  # never a half-written notebook for the HTML build
            return result

    pytest_items.NotebookRun = KeepingNotebookRun


#: Measured run times (seconds, nbmake, 2-core machine, 2026-12-16) of the notebooks that take longest; the
#: rest count as short.  Only the order of the run depends on them.
_LONG_NOTEBOOKS = {
    "05.03": 70, "04.04": 56, "05.04": 53, "04.02": 51, "03.02": 50, "05.02": 49, "04.03": 46, "03.03": 44,
    "05.01": 43, "A.01": 41, "04.01": 38, "02.03": 33, "02.02": 22, "03.01": 20, "02.01": 14,
}  # fmt: skip


def _expected_seconds(item) -> float:
    path = str(getattr(item, "path", item.fspath))
    if "/tests/ui/" in path:
        return 1000.0  # a browser run of a whole notebook: start these first
    if path.endswith(".ipynb"):
        return float(_LONG_NOTEBOOKS.get(Path(path).name.split("-")[0], 10))
    return 0.0


def pytest_collection_modifyitems(session, config, items):
    """Longest first (browser tests, then notebooks by their measured time).

    ``make test`` runs ``pytest -n 2 --dist worksteal``: the first worker starts on the long items, the
    second on the short ones and then takes pending items from the first one's queue, so both finish
    together instead of one waiting for a long notebook collected last.
    """
    items.sort(key=_expected_seconds, reverse=True)  # stable: the rest keep their order
