"""Fixtures for the browser tests: a throw-away JupyterLab server and a headless Debian Chromium.

The server runs on 127.0.0.1 with a free port, no token or password, its own temporary Jupyter
config, data and runtime directories, JupyterLab settings and workspaces, and a temporary copy
of ``notebooks/`` (autosave never touches the repository).  Its kernels run the notebooks exactly
as a reader's do (there is no test mode).  Announcements, update checks and the PyPI extension
manager are switched off, so neither the server nor the page goes to the network.

The browser is Debian's ``chromium`` driven by the Python ``playwright`` package; no browser is
ever downloaded (no ``playwright install``).  Without ``chromium`` or ``playwright`` the tests are
skipped with a reason that says what is missing, never passed.

Both fixtures are session-scoped, so under ``pytest -n 2`` each xdist worker that collects a UI
test starts its own server and browser (and a worker that runs none starts nothing).  The server
is shut down by its process group at the end, also when a test fails.
"""

from __future__ import annotations

import contextlib
import importlib.util
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
NOTEBOOKS = REPO / "notebooks"
ARTIFACTS = REPO / "test-artifacts" / "ui"

#: Debian's Chromium (package ``chromium``); ``CHROMIUM`` in the environment overrides it.
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
#: Headless, and nothing that talks to the network in the background.
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",  # containers often have a tiny /dev/shm
]
#: The ipywidgets front end; the explorers cannot render without it.
WIDGETS_LABEXTENSION = "@jupyter-widgets/jupyterlab-manager"
SERVER_START_TIMEOUT = 90.0


def require_browser() -> None:
    """Skip (with the reason) when playwright or Debian's Chromium is not available."""
    if importlib.util.find_spec("playwright") is None:
        pytest.skip(
            "UI tests skipped: the Python package 'playwright' is not installed "
            "(pip install -e '.[dev]' installs it)"
        )
    if not (os.path.isfile(CHROMIUM) and os.access(CHROMIUM, os.X_OK)):
        pytest.skip(
            f"UI tests skipped: Chromium not found at {CHROMIUM} "
            "(install Debian's package: apt-get install -y chromium; .ci/run does this when apt is available)"
        )


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _worker() -> str:
    return os.environ.get("PYTEST_XDIST_WORKER", "main")


@dataclass
class LabServer:
    """A running JupyterLab: its URL, the notebook copy it serves, its log and process."""

    url: str
    root: Path
    log: Path
    process: subprocess.Popen

    def api(self, method: str, path: str, timeout: float = 10.0):
        """Call the REST API (no token needed); returns the decoded JSON or None."""
        request = urllib.request.Request(self.url + path, method=method)
        with urllib.request.urlopen(request, timeout=timeout) as response:
            body = response.read()
        return json.loads(body) if body else None

    def log_tail(self, lines: int = 40) -> str:
        text = self.log.read_text(errors="replace").splitlines()
        return "\n".join(text[-lines:])

    def shutdown_kernel_of(self, notebook: str) -> None:
        """Delete the session (and kernel) of one notebook, to free the CPU for the next one."""
        for session in self.api("GET", "/api/sessions") or []:
            if session.get("path") == notebook:
                self.api("DELETE", f"/api/sessions/{session['id']}")


def _write_json(path: Path, data: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=1))


def _stop(process: subprocess.Popen) -> None:
    """Stop the server's process group: SIGTERM (it shuts its kernels down), then SIGKILL."""
    if process.poll() is not None:
        return
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGTERM)
    try:
        process.wait(timeout=15)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
        process.wait(timeout=10)


@pytest.fixture(scope="session")
def lab_server(tmp_path_factory) -> LabServer:
    """A JupyterLab server on a temporary copy of notebooks/, shut down at the end of the session."""
    require_browser()
    base = tmp_path_factory.mktemp("jupyterlab")
    root = base / "notebooks"
    shutil.copytree(NOTEBOOKS, root, ignore=shutil.ignore_patterns(".ipynb_checkpoints"))
    config, data, runtime = base / "config", base / "data", base / "runtime"
    settings, workspaces = base / "lab-settings", base / "lab-workspaces"
    for directory in (config, data, runtime, settings, workspaces):
        directory.mkdir()
    # No news/announcement pop-up; every notebook cell in the DOM (no windowed rendering), so the
    # prompts and outputs of cells below the fold can be inspected.
    _write_json(
        config / "labconfig" / "page_config.json",
        {"disabledExtensions": {"@jupyterlab/apputils-extension:announcements": True}},
    )
    _write_json(
        settings / "@jupyterlab" / "notebook-extension" / "tracker.jupyterlab-settings",
        {"windowingMode": "none"},
    )
    env = {key: value for key, value in os.environ.items() if not key.startswith(("JUPYTER", "JPY_"))}
    env.pop("MPLBACKEND", None)  # the kernels must use the inline backend to show figures
    env.update(
        JUPYTER_CONFIG_DIR=str(config),
        JUPYTER_DATA_DIR=str(data),  # sys.prefix/share/jupyter stays on the data path
        JUPYTER_RUNTIME_DIR=str(runtime),
        JUPYTERLAB_SETTINGS_DIR=str(settings),
        JUPYTERLAB_WORKSPACES_DIR=str(workspaces),
        JUPYTER_PLATFORM_DIRS="0",
    )
    port = _free_port()
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    log = ARTIFACTS / f"jupyterlab-{_worker()}.log"
    command = [
        sys.executable, "-m", "jupyter", "lab",
        "--no-browser",
        "--ip=127.0.0.1",
        f"--port={port}",
        "--ServerApp.port_retries=0",
        f"--ServerApp.root_dir={root}",
        "--IdentityProvider.token=",
        "--ServerApp.password=",
        "--ServerApp.disable_check_xsrf=True",  # REST calls (kernel shutdown) without a cookie dance
        "--LabApp.news_url=None",
        "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
        "--LabApp.extension_manager=readonly",
        "--LabApp.expose_app_in_browser=True",  # window.jupyterapp: read cell outputs from the model
    ]
    if hasattr(os, "getuid") and os.getuid() == 0:
        command.append("--allow-root")
    with log.open("w") as log_file:
        process = subprocess.Popen(
            command, cwd=root, env=env, stdout=log_file, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, start_new_session=True,
        )
    server = LabServer(url=f"http://127.0.0.1:{port}", root=root, log=log, process=process)
    try:
        deadline = time.monotonic() + SERVER_START_TIMEOUT
        while True:
            if process.poll() is not None:
                pytest.fail(f"JupyterLab exited with code {process.returncode}:\n{server.log_tail()}")
            try:
                server.api("GET", "/api/status", timeout=2)
                break
            except (urllib.error.URLError, ConnectionError, TimeoutError, json.JSONDecodeError):
                if time.monotonic() > deadline:
                    pytest.fail(f"JupyterLab did not answer /api/status in {SERVER_START_TIMEOUT:.0f} s:\n"
                                f"{server.log_tail()}")
                time.sleep(0.25)
        # The temporary JUPYTER_DATA_DIR must not hide the ipywidgets lab extension.
        with urllib.request.urlopen(server.url + "/lab", timeout=30) as response:
            page = response.read().decode(errors="replace")
        if WIDGETS_LABEXTENSION not in page:
            pytest.fail(f"JupyterLab did not load the lab extension {WIDGETS_LABEXTENSION} "
                        f"(is ipywidgets installed in {sys.prefix}?)")
        yield server
    finally:
        _stop(process)


@pytest.fixture(scope="session")
def browser_context(tmp_path_factory):
    """Headless Debian Chromium with a new, empty user-data directory."""
    require_browser()
    from playwright.sync_api import sync_playwright

    user_data = tmp_path_factory.mktemp("chromium-profile")
    playwright = sync_playwright().start()
    try:
        context = playwright.chromium.launch_persistent_context(
            str(user_data),
            executable_path=CHROMIUM,
            headless=True,
            args=CHROMIUM_ARGS,
            viewport={"width": 1400, "height": 1000},
            service_workers="block",
        )
        try:
            yield context
        finally:
            context.close()
    finally:
        playwright.stop()


@pytest.fixture
def open_page(browser_context):
    """``with open_page(prefix, cleanup=...) as page``: a new page, screenshotted to
    ``{prefix}-failure.png`` when the block fails, then closed (and ``cleanup()`` called, for example to
    stop the notebook's kernel)."""

    @contextlib.contextmanager
    def opened(prefix: Path, *, cleanup=None):
        page = browser_context.new_page()
        try:
            yield page
        except BaseException:
            with contextlib.suppress(Exception):
                page.screenshot(path=f"{prefix}-failure.png", full_page=True)
            raise
        finally:
            with contextlib.suppress(Exception):
                page.close()
            if cleanup is not None:
                with contextlib.suppress(Exception):
                    cleanup()

    return opened


@pytest.fixture(scope="session")
def artifacts() -> Path:
    """Where screenshots go (test-artifacts/ui, git-ignored)."""
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS
