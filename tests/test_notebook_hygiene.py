"""Committed notebooks: no outputs, the python3 kernel, the book's anatomy and working links, one mode."""

from __future__ import annotations

import ast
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
    text = "\n".join("".join(c["source"]) for c in cells[:position] if c["cell_type"] == "markdown")
    assert re.search(r"^##\s+Summary", text, re.M), "the notebook ends with a '## Summary' of what it shows"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_checks_cell_is_tagged_collapsed_and_explains_every_failure(path):
    cells = load(path)["cells"]
    checks = [c for c in cells if c["cell_type"] == "code"][-1]
    metadata = checks.get("metadata", {})
    assert "checks" in metadata.get("tags", []), f"{path.name}: the last code cell must be tagged 'checks'"
    assert metadata.get("jupyter", {}).get("source_hidden") is True, (
        f"{path.name}: the checks cell's source must be collapsed (jupyter.source_hidden = true)"
    )
    source = "".join(checks["source"])
    tree = ast.parse(source)
    bare = [node.lineno for node in ast.walk(tree) if isinstance(node, ast.Assert) and node.msg is None]
    assert not bare, f"{path.name}: every assert in the checks cell needs a message; lines {bare} have none"
    guards = [
        node for node in ast.walk(tree)
        if isinstance(node, ast.Call) and ast.unparse(node.func).endswith("require_defaults")
    ]
    if guards:
        first = tree.body[0]
        assert isinstance(first, ast.Expr) and first.value is guards[0], (
            f"{path.name}: nh.book.require_defaults(globals(), ...) must open the checks cell"
        )


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_there_is_one_mode(path):
    """The tested book is the read book: no notebook reads a test switch."""
    code = "\n".join("".join(c["source"]) for c in load(path)["cells"] if c["cell_type"] == "code")
    for switch in ("test_mode", "NONHOLONOMIC_TEST_MODE", "nh.config"):
        assert switch not in code, f"{path.name} reads a test switch ({switch}); there is one mode"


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


CHAPTERS = [p for p in NOTEBOOKS if re.match(r"^\d\d\.\d\d-", p.name) and not p.name.startswith("00.")]


def tags(cell: dict) -> list:
    return cell.get("metadata", {}).get("tags", [])


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_chapter_notebook_ends_with_exercises_and_hidden_solutions(path):
    """Every chapter notebook has 2-4 exercises: a stub cell tagged 'exercise' followed by a cell tagged
    'solution' whose source is collapsed, all of them before the '## Checks' heading."""
    cells = load(path)["cells"]
    stubs = [i for i, c in enumerate(cells) if "exercise" in tags(c)]
    assert 2 <= len(stubs) <= 4, f"{path.name}: expected 2-4 cells tagged 'exercise', found {len(stubs)}"
    solutions = [i for i, c in enumerate(cells) if "solution" in tags(c)]
    assert len(solutions) == len(stubs), (
        f"{path.name}: {len(stubs)} exercise cells but {len(solutions)} solution cells"
    )
    checks = cells.index([c for c in cells if c["cell_type"] == "code"][-1])
    for i in stubs:
        after = cells[i + 1] if i + 1 < len(cells) else {}
        assert cells[i]["cell_type"] == "code" and "solution" in tags(after), (
            f"{path.name}: the exercise cell {i} must be a code cell followed by its 'solution' cell"
        )
        assert after.get("metadata", {}).get("jupyter", {}).get("source_hidden") is True, (
            f"{path.name}: the solution cell {i + 1} must be collapsed (jupyter.source_hidden = true)"
        )
        assert i < checks, f"{path.name}: the exercises come before the checks cell"


SETTING = re.compile(r"`([A-Za-z_]\w*)(?:\[[^`\]]*\])?\s*=[^=]")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_try_this_setting_is_guarded_by_the_checks(path):
    """A "Try this" prompt that changes a setting (`NAME = value`) names one that the checks cell's
    require_defaults guards, so following it ends in DefaultChanged naming the setting, never a bare
    AssertionError; a prompt that works "in a new cell" (new names) is exempt."""
    cells = load(path)["cells"]
    checks = "".join([c for c in cells if c["cell_type"] == "code"][-1]["source"])
    guarded = {
        keyword.arg
        for node in ast.walk(ast.parse(checks))
        if isinstance(node, ast.Call) and ast.unparse(node.func).endswith("require_defaults")
        for keyword in node.keywords
    }
    for cell in cells:
        text = "".join(cell["source"])
        if cell["cell_type"] != "markdown" or not re.search(r"^##\s+Try this", text, re.M):
            continue
        prompts = re.split(r"\n\* ", text.split("Try this", 1)[1].split("\n## ", 1)[0])
        for prompt in prompts:
            if "new cell" in prompt:
                continue
            unguarded = sorted(set(SETTING.findall(prompt)) - guarded)
            assert not unguarded, (
                f"{path.name}: the Try-this prompt {prompt[:60]!r}... changes {unguarded}, which the checks "
                "cell's nh.book.require_defaults(globals(), ...) does not guard"
            )
