"""The explorers work in a real JupyterLab: run a notebook from the menu, move a slider, see a new figure.

For each notebook in :data:`NOTEBOOKS` the test opens it in headless Chromium, runs
*Run → Run All Cells* from the menu bar, waits until the kernel is idle and every code cell has
an execution count (no ``[*]`` prompt left), and asserts that no cell shows an error.  Then, for
every explorer in the notebook (an ipywidgets VBox whose controls include a slider and whose
output widget shows an image), it focuses the slider's handle, presses an arrow key three times
and asserts that the figure in the explorer's output is replaced within 2 s and that the slider's
readout changed.  Screenshots of each explorer before and after go to ``test-artifacts/ui/``.

Point the test at other notebooks with ``NONHOLONOMIC_UI_NOTEBOOKS`` (comma-separated file
names in ``notebooks/``), e.g.
``NONHOLONOMIC_UI_NOTEBOOKS=02.02-Chow-Theorem-and-Lie-Brackets.ipynb pytest tests/ui -o addopts=""``.
"""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

import pytest

NOTEBOOK_DIR = Path(__file__).resolve().parents[2] / "notebooks"

#: The notebooks whose explorers are driven in the browser, run in full (there is no test mode): one
#: with a geometry explorer (a dropdown and a slider) and one whose explorer simulates a closed loop
#: per move.  nbmake executes every notebook in the same run; only these need a browser.
NOTEBOOKS = [
    "02.02-Chow-Theorem-and-Lie-Brackets.ipynb",
    "04.02-Approximate-Linearization-Tracking.ipynb",
]
if os.environ.get("NONHOLONOMIC_UI_NOTEBOOKS"):
    NOTEBOOKS = [name.strip() for name in os.environ["NONHOLONOMIC_UI_NOTEBOOKS"].split(",") if name.strip()]

OPEN_TIMEOUT_MS = 90_000  # page load and kernel start
RUN_ALL_TIMEOUT_MS = 300_000  # nbmake's limit per cell; a whole notebook takes far less, even when shared
REDRAW_TIMEOUT_MS = 2_000  # the bound for a slider move to show a new figure (quiet machine)
#: How long to wait for the redraw at all.  The suite runs notebooks on every core beside this test, and a
#: wall-clock bound means nothing on a saturated machine: there a slow redraw fails only if it never comes;
#: the update's own speed is measured in benchmarks/bench_simulation.py (explorer update).
REDRAW_LOADED_TIMEOUT_MS = 15_000
QUIET_MS = 2_000  # an explorer is settled when its figure has not changed for this long
SETTLE_TIMEOUT_MS = 60_000
KEY_PRESSES = 3

# DOM selectors (JupyterLab 4, ipywidgets 8).
MENU_RUN = ".lm-MenuBar-itemLabel:text-is('Run')"
MENU_RUN_ALL = ".lm-Menu-itemLabel:text-is('Run All Cells')"
NOTEBOOK = ".jp-NotebookPanel:not(.lm-mod-hidden) .jp-Notebook"
INPUT_PROMPT = ".jp-CodeCell .jp-InputPrompt"
ERROR_OUTPUT = ".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.error']"
STDERR_OUTPUT = ".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.stderr']"
# An explorer: a top-level VBox in a cell output with a slider among its controls and an image in
# its output widget (nonholonomic.book.widgets.Explorer: [title], HBox(controls), Output).
EXPLORER = (
    ".jp-OutputArea-output > .widget-vbox"
    ":has(.widget-slider .noUi-handle):has(> .widget-output .jp-RenderedImage img)"
)
SLIDER_HANDLE = ".widget-slider .noUi-handle"  # noUiSlider handle: tabindex=0, role=slider
SLIDER_READOUT = ".widget-slider .widget-readout"
FIGURE = ".widget-output .jp-RenderedImage img"
WIDGET_ERROR = "text=Error displaying widget"

# JavaScript run in the page; `path` is the notebook's path relative to the server root.
_PANEL_JS = """
(path) => {
  const app = window.jupyterapp;
  if (!app) return null;
  for (const w of app.shell.widgets('main')) {
    if (w.context && w.context.path === path) return w;
  }
  return null;
}
"""
KERNEL_IDLE_JS = f"""
(path) => {{
  const panel = ({_PANEL_JS})(path);
  const kernel = panel && panel.sessionContext.session && panel.sessionContext.session.kernel;
  return !!kernel && kernel.status === 'idle';
}}
"""
RUN_ALL_DONE_JS = f"""
(path) => {{
  const panel = ({_PANEL_JS})(path);
  if (!panel) return false;
  const kernel = panel.sessionContext.session && panel.sessionContext.session.kernel;
  if (!kernel || kernel.status !== 'idle') return false;
  const prompts = [...panel.node.querySelectorAll('{INPUT_PROMPT}')].map(p => p.textContent);
  if (prompts.some(p => p.includes('[*]'))) return false;
  const cells = panel.content.model.cells;
  let pending = false;
  for (let i = 0; i < cells.length; i++) {{
    const cell = cells.get(i);
    if (cell.type !== 'code') continue;
    for (let j = 0; j < cell.outputs.length; j++) {{
      if (cell.outputs.get(j).type === 'error') return true;  // Run All stops at an error
    }}
    if (cell.sharedModel.getSource().trim() && cell.executionCount == null) pending = true;
  }}
  return !pending;
}}
"""
CELL_ERRORS_JS = f"""
(path) => {{
  const panel = ({_PANEL_JS})(path);
  const cells = panel.content.model.cells;
  const errors = [];
  for (let i = 0; i < cells.length; i++) {{
    const cell = cells.get(i);
    if (cell.type !== 'code') continue;
    for (let j = 0; j < cell.outputs.length; j++) {{
      const out = cell.outputs.get(j).toJSON();
      if (out.output_type === 'error') errors.push(`cell ${{i}}: ${{out.ename}}: ${{out.evalue}}`);
    }}
  }}
  return errors;
}}
"""
# True once the kernel is idle and the explorer's figure has not changed for `quiet` ms.  After
# Run All the front end still sends slider values back to the kernel (rounded to the slider's
# step), and each of those redraws the figure: a change must not be credited to the key presses.
FIGURE_SETTLED_JS = f"""
([explorer, path, quiet]) => {{
  const panel = ({_PANEL_JS})(path);
  const kernel = panel && panel.sessionContext.session && panel.sessionContext.session.kernel;
  const img = explorer.querySelector('{FIGURE}');
  const src = img ? img.getAttribute('src') : null;
  const now = performance.now();
  if (!kernel || kernel.status !== 'idle' || explorer.__uiSrc !== src) {{
    explorer.__uiSrc = src;
    explorer.__uiSince = now;
    return false;
  }}
  return now - explorer.__uiSince >= quiet;
}}
"""
FIGURE_CHANGED_JS = f"""
([explorer, before]) => {{
  const img = explorer.querySelector('{FIGURE}');
  return !!img && img.getAttribute('src') !== before;
}}
"""


def _stem(notebook: str) -> str:
    return re.sub(r"\W+", "_", notebook.removesuffix(".ipynb"))


def run_all_cells(page, notebook: str) -> None:
    """Wait for the kernel, run Run -> Run All Cells from the menu bar, wait until all have run."""
    try:
        page.wait_for_function(KERNEL_IDLE_JS, arg=notebook, timeout=OPEN_TIMEOUT_MS)
    except Exception as error:
        dialog = page.locator(".jp-Dialog")
        detail = f" (a dialog is open: {dialog.first.inner_text()!r})" if dialog.count() else ""
        raise AssertionError(f"{notebook}: the kernel did not become idle{detail}") from error
    page.locator(NOTEBOOK).click(position={"x": 5, "y": 5})  # make the notebook the current widget
    page.click(MENU_RUN)
    page.click(MENU_RUN_ALL)
    page.wait_for_function(RUN_ALL_DONE_JS, arg=notebook, timeout=RUN_ALL_TIMEOUT_MS, polling=250)


def assert_no_errors(page, notebook: str) -> None:
    """No cell output is an error: in the model (output_type 'error') nor in the DOM."""
    errors = page.evaluate(CELL_ERRORS_JS, notebook)
    assert not errors, f"{notebook}: cells raised:\n" + "\n".join(errors)
    # JupyterLab 4 renders errors with the stderr mime type; a traceback on stderr is an error too.
    assert page.locator(ERROR_OUTPUT).count() == 0, f"{notebook}: an error output is shown"
    for text in page.locator(STDERR_OUTPUT).all_inner_texts():
        assert "Traceback" not in text and not re.search(r"^\w+(Error|Exception):", text, re.M), (
            f"{notebook}: a traceback is shown on stderr:\n{text[-1500:]}"
        )
    assert page.locator(WIDGET_ERROR).count() == 0, f"{notebook}: a widget failed to display"


def _at_max(handle) -> bool:
    """Whether the slider handle sits at its maximum (then the test moves it left)."""
    try:
        now, top = (float(handle.get_attribute(name)) for name in ("aria-valuenow", "aria-valuemax"))
    except (TypeError, ValueError):
        return False
    return now >= top - 1e-9 * max(1.0, abs(top))


def wait_until_settled(page, explorer, notebook: str) -> None:
    """Wait until the kernel is idle and the explorer's figure stays the same for QUIET_MS."""
    page.wait_for_function(FIGURE_SETTLED_JS, arg=[explorer.element_handle(), notebook, QUIET_MS],
                           timeout=SETTLE_TIMEOUT_MS, polling=100)


def move_slider_and_check_redraw(page, explorer, notebook: str, shot_prefix) -> dict:
    """Focus the explorer's first slider, press an arrow key; the figure must change within 2 s."""
    explorer.scroll_into_view_if_needed()
    wait_until_settled(page, explorer, notebook)
    handle = explorer.locator(SLIDER_HANDLE).first
    readout = explorer.locator(SLIDER_READOUT).first
    figure = explorer.locator(FIGURE).first
    value_before = readout.inner_text()
    src_before = figure.get_attribute("src")
    explorer.screenshot(path=f"{shot_prefix}-before.png")
    key = "ArrowLeft" if _at_max(handle) else "ArrowRight"
    handle.focus()
    started = time.monotonic()
    for _ in range(KEY_PRESSES):
        page.keyboard.press(key)
    try:
        page.wait_for_function(FIGURE_CHANGED_JS, arg=[explorer.element_handle(), src_before],
                               timeout=REDRAW_LOADED_TIMEOUT_MS, polling=50)
    except Exception as error:
        explorer.screenshot(path=f"{shot_prefix}-after.png")
        raise AssertionError(f"the figure did not change within {REDRAW_LOADED_TIMEOUT_MS / 1000:.0f} s of "
                             f"{KEY_PRESSES}x {key} on the slider (readout {value_before!r} -> "
                             f"{readout.inner_text()!r})") from error
    redraw = time.monotonic() - started
    load = os.getloadavg()[0] / (os.cpu_count() or 1)
    assert redraw <= REDRAW_TIMEOUT_MS / 1000 or load >= 0.75, (
        f"{notebook}: the figure took {redraw:.1f} s to change on a quiet machine "
        f"({load:.2f} load per core); the bound is {REDRAW_TIMEOUT_MS / 1000:.0f} s"
    )
    wait_until_settled(page, explorer, notebook)  # the later key presses' redraws land too
    explorer.screenshot(path=f"{shot_prefix}-after.png")
    value_after = readout.inner_text()
    assert value_after != value_before, f"the slider's readout did not change ({value_before!r})"
    return {"key": key, "readout": (value_before, value_after), "redraw_s": round(redraw, 2)}


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=[_stem(n) for n in NOTEBOOKS])
def test_explorers_redraw_in_jupyterlab(notebook, lab_server, open_page, artifacts):
    source = NOTEBOOK_DIR / notebook
    if not source.is_file():
        pytest.fail(f"{notebook} is not in notebooks/ (update NOTEBOOKS in {__name__})")
    prefix = artifacts / _stem(notebook)
    with open_page(prefix, cleanup=lambda: lab_server.shutdown_kernel_of(notebook)) as page:
        # A workspace per notebook, so no tab of an earlier test is restored next to it.
        page.goto(f"{lab_server.url}/lab/workspaces/ui-{_stem(notebook)}/tree/{notebook}",
                  timeout=OPEN_TIMEOUT_MS)
        run_all_cells(page, notebook)
        assert_no_errors(page, notebook)
        explorers = page.locator(EXPLORER)
        assert explorers.count() > 0, f"{notebook}: no explorer with a slider and a figure is displayed"
        results = [
            move_slider_and_check_redraw(page, explorers.nth(k), notebook, f"{prefix}-explorer{k + 1}")
            for k in range(explorers.count())
        ]
        assert_no_errors(page, notebook)  # the redraws raised nothing either
        print(f"{notebook}: {results}")
