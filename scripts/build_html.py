"""Build the static HTML edition of the book: execute every notebook in order and export it.

Usage:  .venv/bin/python scripts/build_html.py [--out build/html] [--test-mode] [--jobs 2]

Writes ``index.html`` (the chapter list with one-line summaries, taken from the index notebook 00.00) and one page
per notebook with its outputs and figures and previous / index / next links.  Everything needed to read the pages
offline is copied next to them (MathJax from the ``jupyter-server-mathjax`` package); no network access is needed to
build.  The widget explorers are exported as the figure they showed when the notebook ran: live sliders need a
running kernel (``make lab``).
"""

from __future__ import annotations

import argparse
import html
import json
import os
import re
import shutil
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
ROW = re.compile(r"^\|\s*\[([^\]]+)\]\(([^)]+\.ipynb)\)\s*\|\s*(.+?)\s*\|\s*$")

NAV_STYLE = """
<style>
.book-nav { font-family: sans-serif; display: flex; justify-content: space-between; padding: 0.6em 1em;
            background: #f3f5f8; border-bottom: 1px solid #d0d7de; font-size: 0.95em; }
.book-nav a { text-decoration: none; color: #0b5cad; }
.book-nav.bottom { border-top: 1px solid #d0d7de; border-bottom: none; margin-top: 2em; }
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


#: Seconds one notebook may take before its execution is abandoned (and tried once more).
NOTEBOOK_TIMEOUT = 300


def execute_in_this_process(path: str, output: str, test_mode: bool) -> None:
    """Execute one notebook with nbclient (in this process's main thread) and save it to ``output``."""
    import nbformat
    from nbclient import NotebookClient

    environment = dict(os.environ)
    environment.pop("MPLBACKEND", None)  # the kernels draw inline
    if test_mode:
        environment["NONHOLONOMIC_TEST_MODE"] = "1"
    else:
        environment.pop("NONHOLONOMIC_TEST_MODE", None)
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(
        nb,
        timeout=NOTEBOOK_TIMEOUT,
        startup_timeout=180,
        kernel_name="python3",
        resources={"metadata": {"path": str(NOTEBOOKS)}},
    )
    client.execute(env=environment)
    nbformat.write(nb, output)


def execute(path: str, test_mode: bool, scratch: Path) -> tuple[str, dict, float]:
    """Execute one notebook in a child process with a hard time limit; return (name, notebook, seconds).

    A child process per notebook keeps every kernel client in a main thread (nbclient's supported use)
    and lets a stuck kernel be killed: the notebook is then tried once more before the build fails.
    """
    import subprocess

    import nbformat

    output = scratch / Path(path).name
    command = [sys.executable, __file__, "--execute-one", path, str(output)]
    if test_mode:
        command.append("--test-mode")
    start = time.perf_counter()
    for attempt in (1, 2):
        try:
            subprocess.run(
                command,
                check=True,
                stdin=subprocess.DEVNULL,
                capture_output=True,
                text=True,
                timeout=NOTEBOOK_TIMEOUT + 60,
                start_new_session=True,
            )
            break
        except subprocess.TimeoutExpired:
            if attempt == 2:
                raise RuntimeError(f"{Path(path).name}: execution timed out twice") from None
        except subprocess.CalledProcessError as error:
            raise RuntimeError(f"{Path(path).name} failed to execute:\n{error.stderr[-4000:]}") from None
    return Path(path).name, nbformat.read(output, as_version=4), time.perf_counter() - start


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

    exporter = HTMLExporter(template_name="lab")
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


def index_page(pages: list[tuple[str, str]], info: dict[str, tuple[str, str]], test_mode: bool) -> str:
    rows = []
    for file, title in pages:
        source = file.replace(".html", ".ipynb")
        summary = info.get(source, ("", ""))[1]
        rows.append(
            f'<tr><td><a href="{file}">{html.escape(title)}</a></td><td>{html.escape(summary)}</td></tr>'
        )
    mode = " (built in test mode: shortened horizons)" if test_mode else ""
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Nonholonomic systems: the book</title>
<style>body {{ font-family: sans-serif; max-width: 60em; margin: 2em auto; line-height: 1.5; color: #1b1f24; }}
table {{ border-collapse: collapse; width: 100%; }} td {{ border-bottom: 1px solid #d0d7de; padding: 0.4em; }}
a {{ color: #0b5cad; }} .note {{ background: #fff8e5; padding: 0.6em 1em; border-left: 4px solid #e69f00; }}</style>
</head><body>
<h1>Feedback Control and Nonlinear Controllability of Nonholonomic Systems</h1>
<p>The executed HTML edition of the book{mode}. Every page was run from top to bottom when this edition was built;
each ends with the checks that assert its claims.</p>
<p class="note">The widget explorers are shown as the figure they drew when the notebook ran; the sliders are live
only in JupyterLab (<code>make lab</code>). Formulas are typeset by a local copy of MathJax.</p>
<table>{"".join(rows)}</table>
</body></html>
"""


def build(out: Path, test_mode: bool, jobs: int) -> list[Path]:
    import jupyter_server_mathjax

    out.mkdir(parents=True, exist_ok=True)
    mathjax = Path(jupyter_server_mathjax.__file__).parent / "static"
    if not (out / "mathjax").exists():
        shutil.copytree(mathjax, out / "mathjax")
    notebooks = ordered_notebooks()
    import tempfile

    with tempfile.TemporaryDirectory() as scratch, ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        paths = [str(p) for p in notebooks]
        executed = list(pool.map(execute, paths, [test_mode] * len(paths), [Path(scratch)] * len(paths)))
    pages = [(name.replace(".ipynb", ".html"), title_of(nb, name)) for name, nb, _ in executed]
    written = []
    for position, (name, nb, seconds) in enumerate(executed):
        page = out / pages[position][0]
        page.write_text(export(nb, pages, position, out), encoding="utf-8")
        written.append(page)
        print(f"{name}: executed in {seconds:.1f} s -> {page.relative_to(out.parent)}", flush=True)
    (out / "index.html").write_text(index_page(pages, summaries(), test_mode), encoding="utf-8")
    print(f"index: {out / 'index.html'}")
    return written


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "build" / "html"))
    parser.add_argument("--test-mode", action="store_true", help="shortened horizons (as in the test suite)")
    parser.add_argument("--jobs", type=int, default=2, help="notebooks executed in parallel")
    parser.add_argument("--execute-one", nargs=2, metavar=("NOTEBOOK", "OUTPUT"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.execute_one:
        execute_in_this_process(*args.execute_one, args.test_mode)
        return 0
    build(Path(args.out), args.test_mode, args.jobs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
