"""Meta-tests of the public API, in the spirit of python-control's docstrings_test.py and kwargs_test.py.

Every public function, class and method of the library has a numpydoc docstring with a ``Parameters``
section that documents every parameter of its signature (by name; keywords included; a dataclass may
document its fields under ``Attributes``) and an ``Examples`` section.  The notebooks use only the public
API (no ``nh.x._private``, no imports of private names).

Modules not yet complete are listed in :data:`INCOMPLETE` and run as strict expected failures: the day one
of them is complete its test passes, the strict xfail fails, and the module is taken off the list.  A
failure message names the function and each missing piece, so the author of a new module can fix theirs.
"""

from __future__ import annotations

import importlib
import inspect
import json
import pkgutil
import re
from pathlib import Path

import pytest

import nonholonomic

ROOT = Path(__file__).resolve().parent.parent

#: Modules whose public API is not yet fully documented (shrinks to empty; see the module docstring).
INCOMPLETE = {
    "nonholonomic.sim.closed_loop_kernels",
}

#: Modules that are not library API (entry points, warm-up scripts).
SKIPPED = {"nonholonomic.__main__", "nonholonomic.sim.warmup"}


def _modules() -> list[str]:
    names = []
    for info in pkgutil.walk_packages(nonholonomic.__path__, "nonholonomic."):
        if info.name in SKIPPED or any(part.startswith("_") for part in info.name.split(".")[1:]):
            continue
        names.append(info.name)
    return sorted(names)


def _public(module) -> list[tuple[str, object]]:
    """The module's own public functions and classes (``__all__`` when it has one)."""
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n in vars(module) if not n.startswith("_")]
    out = []
    for name in names:
        value = getattr(module, name, None)
        if (inspect.isfunction(value) or inspect.isclass(value)) and getattr(
            value, "__module__", ""
        ) == module.__name__:
            out.append((name, value))
    return out


def _members(cls) -> list[tuple[str, object]]:
    """The class's own public methods (not inherited, not dataclass-generated)."""
    out = []
    for name, value in vars(cls).items():
        if name.startswith("_") and name != "__call__":
            continue
        function = value.__func__ if isinstance(value, (classmethod, staticmethod)) else value
        if inspect.isfunction(function) and function.__qualname__.startswith(cls.__qualname__ + "."):
            out.append((name, function))
    return out


SECTION = re.compile(r"^\s*(?P<title>[A-Z][A-Za-z ]+)\n\s*-{3,}\s*$", re.MULTILINE)


def _sections(doc: str) -> dict[str, str]:
    matches = list(SECTION.finditer(doc))
    return {
        m["title"].strip(): doc[m.end() : (matches[i + 1].start() if i + 1 < len(matches) else len(doc))]
        for i, m in enumerate(matches)
    }


def _documented(section: str) -> set[str]:
    names: set[str] = set()
    for line in section.splitlines():
        match = re.match(r"^\s*(?P<names>\*{0,2}\w+(?:\s*,\s*\*{0,2}\w+)*)\s*(?::|$)", line)
        if match and (":" in line or line.strip() == match["names"]):
            names.update(n.strip() for n in match["names"].split(","))
    return names


def problems(qualname: str, function, *, is_class: bool = False) -> list[str]:
    """What the docstring of ``function`` lacks: sentences naming ``qualname`` (empty if nothing)."""
    doc = inspect.getdoc(function) or ""
    if not doc.strip():
        return [f"{qualname}: no docstring"]
    found = []
    sections = _sections(doc)
    if is_class and "__init__" not in vars(function):
        signature = None  # an inherited constructor is documented where it is defined
    else:
        try:
            signature = inspect.signature(function.__init__ if is_class else function)
        except (TypeError, ValueError):
            signature = None
    parameters = []
    if signature is not None:
        for p in signature.parameters.values():
            if p.name in ("self", "cls"):
                continue
            prefix = "*" if p.kind is p.VAR_POSITIONAL else "**" if p.kind is p.VAR_KEYWORD else ""
            parameters.append(prefix + p.name)
    if parameters:
        listed = ("Parameters", "Other Parameters", "Attributes" if is_class else "Parameters")
        documented = _documented("".join(sections.get(title, "") for title in listed))
        documented |= {n.lstrip("*") for n in documented}
        missing = [p for p in parameters if p not in documented and p.lstrip("*") not in documented]
        if not any(title in sections for title in listed):
            found.append(f"{qualname}: no Parameters section (parameters: {', '.join(parameters)})")
        elif missing:
            found.append(f"{qualname}: parameters not documented: {', '.join(missing)}")
    if "Examples" not in sections:
        found.append(f"{qualname}: no Examples section")
    return found


def module_problems(name: str) -> list[str]:
    module = importlib.import_module(name)
    found = []
    for public, value in _public(module):
        qualname = f"{name}.{public}"
        found += problems(qualname, value, is_class=inspect.isclass(value))
        if inspect.isclass(value):
            for member, function in _members(value):
                if member == "__init__":
                    continue
                found += problems(f"{qualname}.{member}", function)
    return found


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(n, marks=pytest.mark.xfail(strict=True, reason="not yet fully documented"))
        if n in INCOMPLETE
        else n
        for n in _modules()
    ],
)
def test_every_public_callable_has_parameters_and_examples(name):
    found = module_problems(name)
    assert not found, f"{len(found)} gaps in {name}:\n" + "\n".join(found)


def test_the_checker_finds_what_is_missing():
    def documented(a, b=1, *, c=2):
        """One line.

        Parameters
        ----------
        a, b : int
            Two numbers.

        Examples
        --------
        >>> documented(1)
        """

    def undocumented(a, *, key=None):
        """One line, nothing else."""

    assert problems("documented", documented) == ["documented: parameters not documented: c"]
    assert problems("undocumented", undocumented) == [
        "undocumented: no Parameters section (parameters: a, key)",
        "undocumented: no Examples section",
    ]


PRIVATE = re.compile(
    r"\bnh(?:\.\w+)*\._[a-z]\w*"  # nh.module._private
    r"|from nonholonomic[\w.]* import [^\n]*\b_[a-z]\w*"  # from nonholonomic.x import _private
    r"|nonholonomic(?:\.\w+)*\._[a-z]"  # nonholonomic.x._private
)


@pytest.mark.parametrize("path", sorted((ROOT / "notebooks").glob("*.ipynb")), ids=lambda p: p.name)
def test_notebooks_use_only_the_public_api(path):
    notebook = json.loads(path.read_text())
    hits = []
    for index, cell in enumerate(notebook["cells"]):
        if cell["cell_type"] != "code":
            continue
        source = "".join(cell["source"])
        hits += [f"cell {index}: {m.group(0)}" for m in PRIVATE.finditer(source)]
    assert not hits, f"{path.name} uses private names of the library: {hits}"
