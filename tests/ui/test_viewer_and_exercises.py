"""The vehicle viewer plays and an exercise check answers, in a real JupyterLab (headless Chromium).

* Viewer: open 00.00, *Run → Run All Cells*, find the viewer (a VBox with a Play widget, a frame slider and a
  picture), press Play and assert that within a few seconds the frame counter advances and the picture is
  replaced (its ``src`` changes), with no error anywhere.
* Exercise: open 01.00, run its first code cell (the imports) and the stub of Exercise 01.00-3 as it is: the
  output says "not yet" and asks to replace the `...`.  Then type a wrong answer into the stub's editor and
  run it: the feedback names the expected value and why; type the right answer: the feedback says "correct".

Skipped (with the reason) when playwright or Debian's Chromium is missing, as the other UI tests.
Screenshots go to ``test-artifacts/ui/``.
"""

from __future__ import annotations

import re

from test_widgets_in_jupyterlab import (
    KERNEL_IDLE_JS,
    NOTEBOOK,
    OPEN_TIMEOUT_MS,
    _stem,
    assert_no_errors,
    run_all_cells,
)

VIEWER_NOTEBOOK = "00.00-Index.ipynb"
EXERCISE_NOTEBOOK = "01.00-Driftless-and-Underactuated-Systems.ipynb"
EXERCISE = "01.00-3"

# The viewer (nonholonomic.book.viewer.Viewer.widget): VBox([HBox([Play, IntSlider]), Label, Image]).
VIEWER = ".jp-OutputArea-output > .widget-vbox:has(.widget-play):has(img)"
PLAY_BUTTON = ".widget-play button"
PICTURE = "img"
CLOCK = ":scope > .widget-label"  # the readout line (the slider's description is a .widget-label too)
PLAY_TIMEOUT_MS = 10_000

PICTURE_SRC_JS = (
    "(viewer) => { const img = viewer.querySelector('img'); return img ? img.getAttribute('src') : null; }"
)

# The index and output text of the code cell whose source starts with `prefix`.
CELL_INDEX_JS = """
([path, prefix]) => {
  const app = window.jupyterapp;
  for (const w of app.shell.widgets('main')) {
    if (!(w.context && w.context.path === path)) continue;
    const cells = w.content.model.cells;
    for (let i = 0; i < cells.length; i++) {
      const cell = cells.get(i);
      if (cell.type === 'code' && cell.sharedModel.getSource().startsWith(prefix)) return i;
    }
  }
  return -1;
}
"""
CELL_OUTPUT_JS = """
([path, index]) => {
  const app = window.jupyterapp;
  for (const w of app.shell.widgets('main')) {
    if (!(w.context && w.context.path === path)) continue;
    const cell = w.content.model.cells.get(index);
    const texts = [];
    for (let j = 0; j < cell.outputs.length; j++) {
      const out = cell.outputs.get(j).toJSON();
      if (out.text) texts.push([].concat(out.text).join(''));
      if (out.data) {
        for (const mime of ['text/markdown', 'text/plain']) {
          if (out.data[mime]) { texts.push([].concat(out.data[mime]).join('')); break; }
        }
      }
      if (out.output_type === 'error') texts.push(`${out.ename}: ${out.evalue}`);
    }
    return {count: cell.executionCount, text: texts.join('\\n')};
  }
  return null;
}
"""


def _open(page, lab_server, notebook):
    page.goto(
        f"{lab_server.url}/lab/workspaces/ui-{_stem(notebook)}/tree/{notebook}", timeout=OPEN_TIMEOUT_MS
    )
    page.wait_for_function(KERNEL_IDLE_JS, arg=notebook, timeout=OPEN_TIMEOUT_MS)


def test_the_viewer_plays(lab_server, open_page, artifacts):
    prefix = artifacts / f"{_stem(VIEWER_NOTEBOOK)}-viewer"
    with open_page(prefix, cleanup=lambda: lab_server.shutdown_kernel_of(VIEWER_NOTEBOOK)) as page:
        page.goto(
            f"{lab_server.url}/lab/workspaces/ui-viewer/tree/{VIEWER_NOTEBOOK}", timeout=OPEN_TIMEOUT_MS
        )
        run_all_cells(page, VIEWER_NOTEBOOK)
        assert_no_errors(page, VIEWER_NOTEBOOK)
        viewer = page.locator(VIEWER).first
        assert page.locator(VIEWER).count() >= 1, (
            f"{VIEWER_NOTEBOOK}: no viewer (Play, slider, picture) is shown"
        )
        viewer.scroll_into_view_if_needed()
        clock_before = viewer.locator(CLOCK).first.inner_text()
        src_before = page.evaluate(PICTURE_SRC_JS, viewer.element_handle())
        assert re.match(r"frame 1/\d+", clock_before), (
            f"the viewer does not start at frame 1: {clock_before!r}"
        )
        viewer.screenshot(path=f"{prefix}-before.png")
        viewer.locator(PLAY_BUTTON).first.click()
        page.wait_for_function(
            "([viewer, before]) => { const img = viewer.querySelector('img');"
            " return !!img && img.getAttribute('src') !== before; }",
            arg=[viewer.element_handle(), src_before],
            timeout=PLAY_TIMEOUT_MS,
            polling=100,
        )
        page.wait_for_timeout(2_000)
        clock_after = viewer.locator(CLOCK).first.inner_text()
        viewer.screenshot(path=f"{prefix}-after.png")
        frame_before = int(re.match(r"frame (\d+)/", clock_before).group(1))
        match = re.match(r"frame (\d+)/", clock_after)
        assert match and int(match.group(1)) > frame_before + 1, (
            f"Play did not advance the frames: {clock_before!r} -> {clock_after!r}"
        )
        assert page.evaluate(PICTURE_SRC_JS, viewer.element_handle()) != src_before, (
            "the picture did not change"
        )
        assert_no_errors(page, VIEWER_NOTEBOOK)
        print(f"viewer: {clock_before!r} -> {clock_after!r}")


def _run_cell(page, notebook, index, timeout_ms=60_000):
    """Select code cell `index`, run it with Shift+Enter, wait for its new output."""
    before = page.evaluate(CELL_OUTPUT_JS, [notebook, index])
    cell = page.locator(f"{NOTEBOOK} .jp-Cell").nth(index)
    cell.scroll_into_view_if_needed()
    cell.locator(".cm-content").first.click()
    page.keyboard.press("Shift+Enter")
    page.wait_for_function(
        f"([path, index, count]) => {{ const out = ({CELL_OUTPUT_JS})([path, index]);"
        " return out && out.count != null && out.count !== count && out.text.length > 0; }",
        arg=[notebook, index, before["count"] if before else None],
        timeout=timeout_ms,
        polling=100,
    )
    return page.evaluate(CELL_OUTPUT_JS, [notebook, index])["text"]


def _type_into(page, notebook, index, source):
    cell = page.locator(f"{NOTEBOOK} .jp-Cell").nth(index)
    cell.scroll_into_view_if_needed()
    cell.locator(".cm-content").first.click()
    page.keyboard.press("Control+a")
    page.keyboard.press("Delete")
    page.keyboard.insert_text(source)


def test_an_exercise_check_prints_its_feedback(lab_server, open_page, artifacts):
    prefix = artifacts / f"{_stem(EXERCISE_NOTEBOOK)}-exercise"
    with open_page(prefix, cleanup=lambda: lab_server.shutdown_kernel_of(EXERCISE_NOTEBOOK)) as page:
        _open(page, lab_server, EXERCISE_NOTEBOOK)
        page.locator(NOTEBOOK).click(position={"x": 5, "y": 5})
        imports = page.evaluate(CELL_INDEX_JS, [EXERCISE_NOTEBOOK, "import "])
        stub = page.evaluate(CELL_INDEX_JS, [EXERCISE_NOTEBOOK, f"# Exercise {EXERCISE}: replace"])
        assert imports >= 0 and stub > imports, f"cells not found: imports {imports}, stub {stub}"
        page.locator(f"{NOTEBOOK} .jp-Cell").nth(imports).locator(".cm-content").first.click()
        page.keyboard.press("Shift+Enter")
        page.wait_for_function(KERNEL_IDLE_JS, arg=EXERCISE_NOTEBOOK, timeout=OPEN_TIMEOUT_MS)
        page.wait_for_function(
            f"([path, index]) => {{ const out = ({CELL_OUTPUT_JS})([path, index]);"
            " return out && out.count != null; }",
            arg=[EXERCISE_NOTEBOOK, imports],
            timeout=OPEN_TIMEOUT_MS,
            polling=100,
        )

        untouched = _run_cell(page, EXERCISE_NOTEBOOK, stub)
        assert "not yet" in untouched and "replace the `...`" in untouched, (
            f"the untouched stub of {EXERCISE} should ask for an answer; it printed {untouched!r}"
        )
        _type_into(page, EXERCISE_NOTEBOOK, stub, f'answer = 1.0\nnh.exercises.check("{EXERCISE}", answer)')
        wrong = _run_cell(page, EXERCISE_NOTEBOOK, stub)
        assert "not yet" in wrong and "instead of" in wrong and "cos" in wrong, (
            f"a wrong answer to {EXERCISE} should get specific feedback; it printed {wrong!r}"
        )
        _type_into(
            page,
            EXERCISE_NOTEBOOK,
            stub,
            f'answer = float(np.cos(1.4))\nnh.exercises.check("{EXERCISE}", answer)',
        )
        right = _run_cell(page, EXERCISE_NOTEBOOK, stub)
        page.locator(f"{NOTEBOOK} .jp-Cell").nth(stub).screenshot(path=f"{prefix}-correct.png")
        assert "correct" in right and "not yet" not in right, (
            f"the right answer to {EXERCISE} should be accepted; it printed {right!r}"
        )
        assert_no_errors(page, EXERCISE_NOTEBOOK)
        print(f"exercise {EXERCISE}: {untouched!r} | {wrong!r} | {right[:60]!r}")
