"""Build the static HTML edition of the book from the notebooks the test run executed (no execution here).

Usage:  .venv/bin/python scripts/build_html.py [--executed build/executed] [--out build/html] [--jobs 2]

The book is executed once per run: nbmake runs every notebook as a reader would (``make test``, or
``make html`` without the other tests) and the plugin in ``conftest.py`` keeps each execution in
``build/executed/`` with the hash of its source.  This script only converts them; it refuses to build when a
notebook has no execution, an execution of another version of the notebook, or an error in its outputs.

Writes ``index.html`` (the chapter list with one-line summaries, taken from the index notebook 00.00) and one page
per notebook with its outputs and figures and previous / index / next links.  Everything needed to read the pages
offline is copied next to them (MathJax from the ``jupyter-server-mathjax`` package); no network access is needed to
build.  The widget explorers are exported as the figure they showed when the notebook ran: live sliders need a
running kernel (``make lab``).  A cell whose source JupyterLab shows collapsed (``jupyter.source_hidden``: the
exercise solutions and the checks) is folded into a ``<details>`` the reader opens with a click (the template
``scripts/html_template/book``, JupyterLab's with that one change); the vehicle viewer shows its offline player.
``manifest.json`` records, per notebook, its page, the hash of the source
that was executed and the execution's duration.
"""

from __future__ import annotations

import argparse
import hashlib
import html
import json
import re
import shutil
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
TEMPLATES = Path(__file__).resolve().parent / "html_template"
WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
ROW = re.compile(r"^\|\s*\[([^\]]+)\]\(([^)]+\.ipynb)\)\s*\|\s*(.+?)\s*\|\s*$")

NAV_STYLE = """
<style>
.book-nav { font-family: sans-serif; display: flex; justify-content: space-between; padding: 0.6em 1em;
            background: #f3f5f8; border-bottom: 1px solid #d0d7de; font-size: 0.95em; }
.book-nav a { text-decoration: none; color: #0b5cad; }
.book-nav.bottom { border-top: 1px solid #d0d7de; border-bottom: none; margin-top: 2em; }
details.book-hidden-source > summary { cursor: pointer; color: #0b5cad; font-family: sans-serif;
                                       font-size: 0.9em; padding: 0.3em 0; }
details.book-solution > summary { padding-left: calc(var(--jp-cell-prompt-width, 64px) + 18px); }
</style>
"""


def ordered_notebooks() -> list[Path]:
    """The notebooks in reading order: 00.00 first, numbered chapters, then appendices (A.xx)."""
    paths = sorted(NOTEBOOKS.glob("*.ipynb"))
    return [p for p in paths if p.name[0].isdigit()] + [p for p in paths if not p.name[0].isdigit()]


def summaries() -> dict[str, tuple[str, str]]:
    """{notebook file: (title, one-line summary)} from the chapter table of 00.00-Index.ipynb."""
    index = json.loads((NOTEBOOKS / "00.00-Index.ipynb").read_text(encoding="utf-8"))
    text = "".join(index["cells"][0]["source"])
    out = {}
    for line in text.splitlines():
        match = ROW.match(line)
        if match:
            out[match.group(2)] = (match.group(1), match.group(3))
    return out


def title_of(nb: dict, fallback: str) -> str:
    for cell in nb["cells"]:
        if cell["cell_type"] == "markdown":
            for line in "".join(cell["source"]).splitlines():
                if line.startswith("# "):
                    return line[2:].strip()
    return fallback


def source_sha256(path: Path) -> str:
    """The hash of a committed notebook (the test run records it in each execution it keeps)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


class EditionError(RuntimeError):
    """The executions cannot make an edition of the book as it is now (missing, stale or failed)."""


def load_executions(executed: Path, notebooks: list[Path]) -> list[tuple[str, object, dict]]:
    """Read the execution of every notebook from ``executed``; refuse missing, stale or failed ones.

    Each execution must carry ``metadata["nonholonomic"]["source_sha256"]`` equal to the hash of the
    notebook in ``notebooks/`` now (the test run's plugin in ``conftest.py`` writes it), and no error
    output.  Returns ``[(file name, notebook node, run record), ...]`` in reading order.
    """
    import nbformat

    problems, loaded = [], []
    for path in notebooks:
        target = executed / path.name
        if not target.is_file():
            problems.append(f"{path.name}: no execution in {executed} (the notebook failed or was not run)")
            continue
        nb = nbformat.read(target, as_version=4)
        record = dict(nb.metadata.get("nonholonomic", {}))
        if record.get("source_sha256") != source_sha256(path):
            problems.append(f"{path.name}: the execution in {executed} is of another version of the notebook")
            continue
        errors = [
            output.get("ename", "error")
            for cell in nb.cells
            for output in cell.get("outputs", [])
            if output.get("output_type") == "error"
        ]
        if errors:
            problems.append(f"{path.name}: the execution holds errors ({', '.join(errors[:3])})")
            continue
        loaded.append((path.name, nb, record))
    if problems:
        raise EditionError(
            "the HTML edition is built from the executions of the test run (make test or make html);\n  "
            + "\n  ".join(problems)
        )
    return loaded


def static_outputs(nb) -> None:
    """Let static figures stand in for widget views (the explorer adds its figure as image/png)."""
    for cell in nb.cells:
        for output in cell.get("outputs", []):
            data = output.get("data", {})
            if WIDGET_MIME in data and "image/png" in data:
                del data[WIDGET_MIME]


def nav(prev: tuple[str, str] | None, nxt: tuple[str, str] | None, bottom: bool = False) -> str:
    left = f'<a href="{prev[0]}">← {html.escape(prev[1])}</a>' if prev else "<span></span>"
    right = f'<a href="{nxt[0]}">{html.escape(nxt[1])} →</a>' if nxt else "<span></span>"
    cls = "book-nav bottom" if bottom else "book-nav"
    return f'<nav class="{cls}">{left}<a href="index.html">index</a>{right}</nav>'


def export(nb, pages: list[tuple[str, str]], position: int, out: Path) -> str:
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(template_name="book", extra_template_basedirs=[str(TEMPLATES)])
    exporter.mathjax_url = "mathjax/MathJax.js?config=TeX-AMS-MML_HTMLorMML-full,Safe"
    static_outputs(nb)
    body, _ = exporter.from_notebook_node(nb)
    body = re.sub(
        r'href="([^"#:]+)\.ipynb(#[^"]*)?"', lambda m: f'href="{m.group(1)}.html{m.group(2) or ""}"', body
    )
    prev = pages[position - 1] if position > 0 else None
    nxt = pages[position + 1] if position + 1 < len(pages) else None
    body = body.replace("<body", NAV_STYLE + "<body", 1) if "<body" in body else NAV_STYLE + body
    body = re.sub(r"(<body[^>]*>)", lambda m: m.group(1) + nav(prev, nxt), body, count=1)
    return body.replace("</body>", nav(prev, nxt, bottom=True) + "</body>", 1)


def index_page(pages: list[tuple[str, str]], info: dict[str, tuple[str, str]]) -> str:
    rows = []
    for file, title in pages:
        source = file.replace(".html", ".ipynb")
        summary = info.get(source, ("", ""))[1]
        rows.append(
            f'<tr><td><a href="{file}">{html.escape(title)}</a></td><td>{html.escape(summary)}</td></tr>'
        )
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Nonholonomic systems: the book</title>
<style>body {{ font-family: sans-serif; max-width: 60em; margin: 2em auto; line-height: 1.5; color: #1b1f24; }}
table {{ border-collapse: collapse; width: 100%; }} td {{ border-bottom: 1px solid #d0d7de; padding: 0.4em; }}
a {{ color: #0b5cad; }} .note {{ background: #fff8e5; padding: 0.6em 1em; border-left: 4px solid #e69f00; }}</style>
</head><body>
<h1>Feedback Control and Nonlinear Controllability of Nonholonomic Systems</h1>
<p>The executed HTML edition of the book. Every page shows the run of its notebook that the test suite made,
from top to bottom with the settings a reader gets; each ends with the checks that assert its claims.</p>
<p class="note">The widget explorers are shown as the figure they drew when the notebook ran; the sliders are live
only in JupyterLab (<code>make lab</code>). The vehicle viewer plays in the page (its play button and slider). The
solutions of the exercises are folded: click "Solution" to open one. Formulas are typeset by a local copy of
MathJax; nothing is loaded from the network.</p>
<table>{"".join(rows)}</table>
</body></html>
"""


def build(out: Path, executed: Path, jobs: int = 2) -> list[Path]:
    """Convert the executions in ``executed`` to the edition in ``out``; return the pages written."""
    import jupyter_server_mathjax

    loaded = load_executions(executed, ordered_notebooks())
    out.mkdir(parents=True, exist_ok=True)
    mathjax = Path(jupyter_server_mathjax.__file__).parent / "static"
    if not (out / "mathjax").exists():
        shutil.copytree(mathjax, out / "mathjax")
    pages = [(name.replace(".ipynb", ".html"), title_of(nb, name)) for name, nb, _ in loaded]
    written, manifest = [], {}
    with ProcessPoolExecutor(max_workers=max(1, jobs)) as pool:  # nbconvert takes seconds per page
        bodies = list(pool.map(export, [nb for _, nb, _ in loaded], [pages] * len(loaded), range(len(loaded)),
                               [out] * len(loaded)))
    for position, (name, _, record) in enumerate(loaded):
        page = out / pages[position][0]
        page.write_text(bodies[position], encoding="utf-8")
        written.append(page)
        manifest[name] = {"page": page.name, **record}
        print(f"{name}: executed in {record.get('seconds', float('nan')):.1f} s -> {page}", flush=True)
    (out / "index.html").write_text(index_page(pages, summaries()), encoding="utf-8")
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1), encoding="utf-8")
    print(f"index: {out / 'index.html'}")
    return written


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "build" / "html"), help="where the pages go")
    parser.add_argument(
        "--executed", default=str(ROOT / "build" / "executed"), help="the notebooks the test run executed"
    )
    parser.add_argument("--jobs", type=int, default=2, help="pages converted in parallel")
    args = parser.parse_args()
    try:
        build(Path(args.out), Path(args.executed), args.jobs)
    except EditionError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
