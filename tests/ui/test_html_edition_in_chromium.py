"""The HTML edition in a real browser (headless Chromium), offline: the viewer's player plays and a solution
opens on a click.

The page is the builder's (``scripts/build_html.py``) for a small executed notebook: a vehicle viewer and an
exercise's solution.  Every request that is not ``file:`` or ``data:`` is refused and recorded; the test
asserts there is none.  Play must advance the frame readout and replace the picture; the solution must be
hidden until its summary is clicked.

Skipped (with the reason) when playwright or Debian's Chromium is missing, as the other UI tests.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import nbformat
import numpy as np

import nonholonomic.book.viewer as viewer

BUILDER = Path(__file__).resolve().parents[2] / "scripts" / "build_html.py"


def _page(tmp_path: Path) -> Path:
    spec = importlib.util.spec_from_file_location("build_html", BUILDER)
    builder = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(builder)
    t = np.linspace(0.0, 4.0, 41)
    q = np.column_stack([t, np.sin(t), 0.2 * t, 0.5 * t, 0.1 * np.ones_like(t), np.cos(t)])
    view = nbformat.v4.new_code_cell("nh.viewer.show(run)")
    bundle = viewer.show((t, q), every=2)._repr_mimebundle_()
    view.outputs = [nbformat.v4.new_output("display_data", data=bundle)]
    solution = nbformat.v4.new_code_cell("answer = 42  # THE SOLUTION")
    solution.metadata.update(tags=["solution"], jupyter={"source_hidden": True})
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("# A page"), view, solution])
    page = tmp_path / "page.html"
    page.write_text(builder.export(nb, [("page.html", "A page")], 0, tmp_path), encoding="utf-8")
    return page


def test_the_player_plays_offline_and_the_solution_opens_on_a_click(open_page, artifacts, tmp_path):
    page_file = _page(tmp_path)
    refused = []

    def offline(route):
        refused.append(route.request.url)
        route.abort()

    prefix = artifacts / "html-edition-player"
    with open_page(prefix) as page:
        page.route(lambda url: not url.startswith(("file:", "data:")), offline)
        page.goto(page_file.as_uri())
        player = page.locator(".nh-viewer").first
        player.scroll_into_view_if_needed()
        clock, picture = player.locator("[id$='-clock']"), player.locator("img")
        clock_before, src_before = clock.inner_text(), picture.get_attribute("src")
        assert clock_before.startswith("t = 0.00 s"), f"the player must start at t = 0: {clock_before!r}"
        player.locator("button").click()
        page.wait_for_function(
            "([img, before]) => img.getAttribute('src') !== before",
            arg=[picture.element_handle(), src_before],
            timeout=5_000,
        )
        page.wait_for_timeout(800)
        clock_after = clock.inner_text()
        player.screenshot(path=f"{prefix}.png")
        assert clock_after != clock_before and picture.get_attribute("src") != src_before, (
            f"Play must advance the frames and change the picture: {clock_before!r} -> {clock_after!r}"
        )
        solution = page.get_by_text("THE SOLUTION")
        assert not solution.is_visible(), "the solution must be hidden until its summary is clicked"
        page.get_by_text("Solution (click to show)").click()
        assert solution.is_visible(), "a click on the summary must show the solution"
        assert not refused, f"the page asked the network for {refused[:3]}"
