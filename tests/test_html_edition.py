"""The executed HTML edition: every notebook becomes a page with figures, no errors, and links."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_html_edition_builds_offline_with_a_page_per_notebook(tmp_path):
    out = tmp_path / "html"
    subprocess.run(
        [
            sys.executable,
            str(ROOT / "scripts" / "build_html.py"),
            "--out",
            str(out),
            "--test-mode",
            "--jobs",
            "2",
        ],
        check=True,
        timeout=1500,
        capture_output=True,
        stdin=subprocess.DEVNULL,  # xdist workers talk to the controller over stdin
        text=True,
    )
    notebooks = sorted((ROOT / "notebooks").glob("*.ipynb"))
    index = (out / "index.html").read_text(encoding="utf-8")
    assert "the sliders are live" in index  # the index says widgets render statically
    assert (out / "mathjax" / "MathJax.js").exists()  # formulas render without network access
    for notebook in notebooks:
        page = out / notebook.name.replace(".ipynb", ".html")
        assert page.exists(), f"no page for {notebook.name}"
        assert f'href="{page.name}"' in index, f"{page.name} is not on the index page"
        text = page.read_text(encoding="utf-8")
        assert re.search(r'<img[^>]+src="data:image/png;base64,', text), f"{page.name} has no figure"
        assert "application/vnd.jupyter.error" not in text and "Traceback (most recent call last)" not in text
        assert 'href="index.html"' in text
        for config in re.findall(r'src="mathjax/MathJax\.js\?config=([^"]+)"', text):
            for name in config.split(","):
                assert (out / "mathjax" / "config" / f"{name}.js").exists(), f"MathJax config {name} missing"
        links = [h for h in re.findall(r'href="([^"]+)"', text) if "://" not in h]
        stale = [h for h in links if h.split("#")[0].endswith(".ipynb")]
        assert not stale, f"{page.name} links to .ipynb files: {stale[:3]}"
