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
