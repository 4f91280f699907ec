"""Committed notebooks: no outputs, the python3 kernel, the book's anatomy and working links."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))
NAME = re.compile(r"^(\d\d\.\d\d|A\.\d\d)-[A-Z0-9][A-Za-z0-9-]*\.ipynb$")
LINK = re.compile(r"\]\(([^)#\s]+\.ipynb)(#[^)]*)?\)")


def load(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


def test_there_are_notebooks():
    assert NOTEBOOKS, "no notebooks found"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_committed_clean(path):
    nb = load(path)
    assert NAME.match(path.name), f"{path.name} does not follow NN.MM-Title.ipynb"
    assert nb["metadata"].get("kernelspec", {}).get("name") == "python3", "kernel must be python3"
    for cell in nb["cells"]:
        if cell["cell_type"] == "code":
            assert cell.get("outputs") == [], f"{path.name} carries outputs: strip them before committing"
            assert cell.get("execution_count") is None, f"{path.name} carries execution counts"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_follows_the_anatomy(path):
    nb = load(path)
    cells = nb["cells"]
    first = "".join(cells[0]["source"])
    assert cells[0]["cell_type"] == "markdown" and first.lstrip().startswith("# "), "needs a title cell"
    if not path.name.startswith("00.00"):
        assert "00.00-Index.ipynb" in first, "the header links to the index notebook"
    code = [c for c in cells if c["cell_type"] == "code"]
    assert code, "a notebook without code"
    last = "".join(code[-1]["source"])
    assert "assert" in last, "the last code cell must assert the notebook's claims"
    position = cells.index(code[-1])
    heading = "".join(cells[position - 1]["source"]) if position else ""
    assert re.search(r"^#+\s*Checks", heading, re.M), "the checks cell follows a '## Checks' heading"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_links_between_notebooks_resolve(path):
    nb = load(path)
    for cell in nb["cells"]:
        if cell["cell_type"] != "markdown":
            continue
        for target, _anchor in LINK.findall("".join(cell["source"])):
            if "://" in target:
                continue
            assert (path.parent / target).exists(), f"{path.name} links to missing {target}"
