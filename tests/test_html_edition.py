"""The HTML edition: built from the test run's own executions, a page per notebook, figures, no errors, links.

``make test`` runs these after the suite has executed every notebook (saved to ``build/executed/`` by the
plugin in ``conftest.py``) and ``scripts/build_html.py`` has converted them to ``build/html/``; the book is
not executed a second time.  ``NONHOLONOMIC_HTML`` points the checks at another built edition.  Without a
built edition the page checks are skipped with that reason; the builder's refusals are checked always.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
BUILDER = ROOT / "scripts" / "build_html.py"
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
EDITION = Path(os.environ.get("NONHOLONOMIC_HTML", ROOT / "build" / "html"))


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def edition() -> Path:
    if not (EDITION / "manifest.json").is_file():
        pytest.skip(
            f"no built HTML edition in {EDITION}: `make test` builds it from the notebooks the suite "
            "executed (or `make html`)"
        )
    return EDITION


def test_the_edition_is_the_executed_book_as_committed(edition):
    manifest = json.loads((edition / "manifest.json").read_text(encoding="utf-8"))
    assert sorted(manifest) == [p.name for p in NOTEBOOKS], (
        f"expected a page for each of the {len(NOTEBOOKS)} notebooks, the manifest lists {sorted(manifest)}"
    )
    for path in NOTEBOOKS:
        record = manifest[path.name]
        assert record.get("executed_by") == "nbmake", (
            f"{path.name}: expected the test run's execution (nbmake), found {record.get('executed_by')!r}"
        )
        assert record.get("source_sha256") == sha256(path), (
            f"{path.name}: the page shows an execution of another version of the notebook "
            "(edited after the run?); run make test again"
        )


def test_every_page_has_figures_no_errors_and_working_links(edition):
    index = (edition / "index.html").read_text(encoding="utf-8")
    assert "the sliders are live" in index, "the index page must say that the explorers render statically"
    assert (edition / "mathjax" / "MathJax.js").exists(), "expected a local MathJax (formulas offline)"
    for notebook in NOTEBOOKS:
        page = edition / notebook.name.replace(".ipynb", ".html")
        assert page.exists(), f"expected a page {page.name} for {notebook.name}, found none"
        assert f'href="{page.name}"' in index, f"expected the index page to link {page.name}; it does not"
        text = page.read_text(encoding="utf-8")
        assert re.search(r'<img[^>]+src="data:image/png;base64,', text), (
            f"expected at least one figure (PNG) on {page.name}, found none"
        )
        failed = "application/vnd.jupyter.error" in text or "Traceback (most recent call last)" in text
        assert not failed, f"expected no error output on {page.name}, found a traceback"
        assert 'href="index.html"' in text, f"expected a link back to the index on {page.name}"
        for config in re.findall(r'src="mathjax/MathJax\.js\?config=([^"]+)"', text):
            for name in config.split(","):
                assert (edition / "mathjax" / "config" / f"{name}.js").exists(), (
                    f"{page.name} asks for MathJax config {name}, which the local copy does not have"
                )
        links = [h for h in re.findall(r'href="([^"]+)"', text) if "://" not in h]
        stale = [h for h in links if h.split("#")[0].endswith(".ipynb")]
        assert not stale, f"expected links between pages to point to .html; {page.name} links {stale[:3]}"
        targets = [h.split("#")[0] for h in links]
        broken = [h for h in targets if h.endswith(".html") and not (edition / h).exists()]
        assert not broken, f"expected every page link on {page.name} to resolve; missing {broken[:3]}"


def _run_builder(executed: Path, out: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(BUILDER), "--executed", str(executed), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
        stdin=subprocess.DEVNULL,  # xdist workers talk to the controller over stdin
    )


def test_the_builder_converts_and_never_executes(tmp_path):
    """Missing, stale and failed executions are refused by name; the builder starts no kernel."""
    executed = tmp_path / "executed"
    executed.mkdir()
    first, second, third = NOTEBOOKS[:3]
    # first: a faithful (unexecuted, but hashed) copy; second: another version; third: missing
    nb = nbformat.read(first, as_version=4)
    nb.metadata["nonholonomic"] = {"source_sha256": sha256(first), "seconds": 0.0, "executed_by": "nbmake"}
    nbformat.write(nb, executed / first.name)
    nb2 = nbformat.read(second, as_version=4)
    nb2.metadata["nonholonomic"] = {"source_sha256": "0" * 64, "seconds": 0.0, "executed_by": "nbmake"}
    nbformat.write(nb2, executed / second.name)
    result = _run_builder(executed, tmp_path / "html")
    assert result.returncode == 1, f"expected the build to be refused, it returned {result.returncode}"
    refusal = result.stderr
    assert f"{second.name}: the execution" in refusal and "another version" in refusal, refusal
    assert f"{third.name}: no execution" in refusal, refusal
    assert f"{first.name}:" not in refusal, f"{first.name} was refused although it matches: {refusal}"
    assert not (tmp_path / "html" / "index.html").exists(), "a refused build must write no index page"


# ---------------------------------------------------------------------------- what a page shows
#: The notebooks whose page must carry the vehicle viewer's offline player (issue 10: 00.00, 03.01, 04.02,
#: 04.03, 04.04 and the chapter-5 notebooks).
VIEWER_PAGES = ("00.00", "03.01", "04.02", "04.03", "04.04", "05.02", "05.03", "05.04")
PLAYER = re.compile(r'<div class="nh-viewer" id="(nh-viewer-[0-9a-f]+)"')
NETWORK = re.compile(r'(?:src=|import\()["\']?(?:https?:)?//[^"\' )]+')
SOLUTION = re.compile(r'<details class="book-hidden-source book-solution">(.*?)</details>', re.S)


def _builder():
    import importlib.util

    spec = importlib.util.spec_from_file_location("build_html", BUILDER)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _markdown_output(text: str):
    return nbformat.v4.new_output("execute_result", data={"text/markdown": text, "text/plain": text},
                                  execution_count=1)


def test_a_page_folds_the_solution_keeps_the_checks_output_and_plays_the_viewer_offline():
    """The builder's page of a small executed notebook: the viewer's widget view gives way to its offline
    player; a solution (source and its "correct", which restates the answer) sits in a closed <details>,
    the checks' source too while their output stays in view; the stub is shown open."""
    import numpy as np

    import nonholonomic.book.viewer as viewer

    t = np.linspace(0.0, 2.0, 21)
    q = np.column_stack([t, 0.3 * t, 0.1 * t, 0.2 * t, 0.05 * np.ones_like(t), 0.4 * t])
    bundle = viewer.show((t, q), every=5)._repr_mimebundle_()
    nb = nbformat.v4.new_notebook()
    view = nbformat.v4.new_code_cell("nh.viewer.show(run)")
    view.outputs = [nbformat.v4.new_output("display_data", data=bundle)]
    stub = nbformat.v4.new_code_cell('answer = ...\nnh.exercises.check("99.99-1", answer)  # STUB')
    stub.metadata["tags"] = ["exercise"]
    stub.outputs = [_markdown_output("not yet: replace the `...`")]
    solution = nbformat.v4.new_code_cell('answer = 42  # SOLUTION SOURCE\nnh.exercises.check("99.99-1", 42)')
    solution.metadata.update(tags=["solution"], jupyter={"source_hidden": True})
    solution.outputs = [_markdown_output("99.99-1: correct, the answer is 42 (SOLUTION OUTPUT)")]
    checks = nbformat.v4.new_code_cell("assert True, 'CHECKS SOURCE'")
    checks.metadata.update(tags=["checks"], jupyter={"source_hidden": True})
    checks.outputs = [nbformat.v4.new_output("stream", name="stdout", text="CHECKS OUTPUT: claims hold\n")]
    nb.cells = [nbformat.v4.new_markdown_cell("# A page"), view, stub, solution, checks]
    nb.metadata["widgets"] = {"application/vnd.jupyter.widget-state+json": {"state": {}, "version_major": 2,
                                                                            "version_minor": 0}}

    page = _builder().export(nb, [("a.html", "A page")], 0, None)

    assert "application/vnd.jupyter.widget-view+json" not in page and "jupyter-widgets" not in page, (
        "the page must not need the widget manager (from unpkg.com) for the viewer"
    )
    assert not NETWORK.findall(page) and "unpkg" not in page and "cdnjs" not in page, (
        f"the page must load nothing from the network; it loads {NETWORK.findall(page)[:3]}"
    )
    players = PLAYER.findall(page)
    assert len(players) == 1, f"expected the viewer's offline player on the page; found {len(players)}"
    player = page[page.index(players[0]) - 30:]
    player = player[: player.index("</script>")]
    assert re.search(r"var frames = \[\"/9j/", player) and "-play" in player and "-slider" in player, (
        "expected the player's JPEG frames, play button and slider"
    )
    assert not re.search(r"https?:|//cdn", player), "the player must load nothing from the network"
    folded = SOLUTION.findall(page)
    assert len(folded) == 1 and "SOLUTION SOURCE" in folded[0] and "SOLUTION OUTPUT" in folded[0], (
        "expected the solution's source and output inside one closed <details>"
    )
    assert "<details open" not in page, "nothing may be unfolded by default"
    outside = SOLUTION.sub("", page)
    assert "SOLUTION" not in outside, "the solution must not show outside its <details>"
    assert "STUB" in outside and "not yet" in outside, "the stub and its feedback are shown"
    fold = r"<details class=\"book-hidden-source\"><summary>The checks' code.*?</details>"
    checks_fold = re.search(fold, page, re.S)
    assert checks_fold and "CHECKS SOURCE" in checks_fold.group(0), "the checks' source is folded"
    assert "CHECKS OUTPUT" in page.replace(checks_fold.group(0), ""), "the checks' output stays in view"


def test_the_viewer_plays_offline_and_solutions_are_folded_on_every_page(edition):
    """On the built edition: no page loads a script from the network, the pages of the notebooks with a
    vehicle viewer carry its offline player, and every exercise's solution is folded (none shows outside
    its <details>)."""
    for notebook in NOTEBOOKS:
        text = (edition / notebook.name.replace(".ipynb", ".html")).read_text(encoding="utf-8")
        assert not NETWORK.findall(text), f"{notebook.name}: the page loads {NETWORK.findall(text)[:3]}"
        if notebook.name[:5] in VIEWER_PAGES:
            assert PLAYER.search(text) and "var frames = [" in text, (
                f"expected the vehicle viewer's offline player on the page of {notebook.name}; found none"
            )
        cells = nbformat.read(notebook, as_version=4).cells
        solutions = [c for c in cells if "solution" in c.metadata.get("tags", [])]
        folded = SOLUTION.findall(text)
        assert len(folded) == len(solutions), (
            f"{notebook.name}: expected {len(solutions)} folded solutions, found {len(folded)}"
        )
        outside = SOLUTION.sub("", text)
        # a solution cell opens with "# Exercise NN.MM-k: a solution (...)"; its comment must not show outside
        leaked = [c.source.split(" (")[0] for c in solutions if c.source.split(" (")[0] in outside]
        assert not leaked, f"{notebook.name}: solutions shown outside their <details>: {leaked}"
