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

import ast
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


# ----------------------------------------------------------------------------- keywords (kwargs_test.py)
def _kwargs_callables() -> set[str]:
    """Every public function, constructor and method of the library that takes ``**kwargs``."""
    found = set()
    for name in _modules():
        module = importlib.import_module(name)
        for public, value in _public(module):
            items = [(f"{name}.{public}", value)]
            if inspect.isclass(value):
                items = [(f"{name}.{public}", value.__init__)] if "__init__" in vars(value) else []
                items += [(f"{name}.{public}.{m}", f) for m, f in _members(value) if m != "__init__"]
            for qualname, function in items:
                try:
                    parameters = inspect.signature(function).parameters.values()
                except (TypeError, ValueError):
                    continue
                if any(p.kind is p.VAR_KEYWORD for p in parameters):
                    found.add(qualname)
    return found


def _ltv():
    import numpy as np

    from nonholonomic.analysis.linearization import along_reference
    from nonholonomic.models import unicycle

    return along_reference(unicycle(), lambda t: np.array([t, 0.0, 0.0]), lambda t: np.array([1.0, 0.0]))


def _scenario():
    from nonholonomic.book.scenarios import scenario_a

    return scenario_a(t_final=1.0)


def _case():
    from nonholonomic.robustness import book_cases

    return book_cases(["A"])["A"]


def _explorer():
    import ipywidgets as widgets

    from nonholonomic.book.widgets import Explorer

    return Explorer(lambda fig, axes, k: None, {"k": widgets.FloatSlider(value=1.0)})


def _unicycle_constraint():
    import sympy as sp

    x, y, th = sp.symbols("x y theta")
    return sp.Matrix([[sp.sin(th), -sp.cos(th), 0]]), (x, y, th)


def _follower():
    from nonholonomic.planning.path_following import HelixPath, PathFollower

    return PathFollower(HelixPath(radius=1.0, wavenumber=0.5))


def _function(qualname: str):
    """A factory of the module-level function ``qualname`` (its module imported on call)."""
    module, name = qualname.rsplit(".", 1)
    return lambda: getattr(importlib.import_module(module), name)


_P = "nonholonomic."
#: Every public callable that takes ``**kwargs``: a factory of the callable, positional arguments under
#: which the only fault is an unknown keyword (valid, or checked only after the keywords), extra required
#: keywords, and a misspelling of one of its keywords (refused with the right one suggested).
KWARGS_CALLS = {
    _P + "analysis.linearization.LTVLinearization.gramian": (lambda: _ltv().gramian, (0.0, 1.0), {}, "rtoll"),
    _P + "analysis.linearization.LTVLinearization.sliding_gramian_eigenvalues": (
        lambda: _ltv().sliding_gramian_eigenvalues,
        ([0.0], 1.0),
        {},
        "atoll",
    ),
    _P + "book.figures.make_figure": (_function(_P + "book.figures.make_figure"), ("4.1", None), {}, "windw"),
    _P + "book.figures.make_arrival_figure": (
        _function(_P + "book.figures.make_arrival_figure"),
        ({},),
        {},
        "cc",
    ),
    _P + "book.figures.make_decay_figure": (
        _function(_P + "book.figures.make_decay_figure"),
        ({},),
        {},
        "levl",
    ),
    _P + "book.plotting.legend_outside": (
        _function(_P + "book.plotting.legend_outside"),
        (None,),
        {},
        "fontsze",
    ),
    _P + "book.scenarios.Scenario.with_": (lambda: _scenario().with_, (), {}, "t_finall"),
    _P + "book.scenarios.Scenario.run": (lambda: _scenario().run, ("chained",), {}, "rtoll"),
    _P + "book.viewer.animation_html": (_function(_P + "book.viewer.animation_html"), (None,), {}, "fsp"),
    _P + "book.widgets.Explorer.set": (lambda: _explorer().set, (), {}, "kk"),
    _P + "core.constraints.from_constraints": (
        _function(_P + "core.constraints.from_constraints"),
        _unicycle_constraint(),
        {},
        "unit",
    ),
    _P + "core.system.DriftlessSystem.from_matrix": (
        lambda: _function(_P + "core.system.DriftlessSystem")().from_matrix,
        (_unicycle_constraint()[1], [[1, 0], [0, 0], [0, 1]]),
        {},
        "unit",
    ),
    _P + "planning.path_following.PathFollower.parameters": (
        lambda: _follower().parameters,
        (),
        {},
        "Deltaa",
    ),
    _P + "planning.path_following.PathFollower.simulate": (
        lambda: _follower().simulate,
        ([0, 1.5, 0.5, 0, 0, 0], 1.0),
        {},
        "Deltaa",
    ),
    _P + "robustness.attraction.attraction_map": (
        _function(_P + "robustness.attraction.attraction_map"),
        (_case, ("y", "psi"), ([0], [0])),
        {},
        "runss",
    ),
    _P + "robustness.cases.RobustnessCase.with_": (lambda: _case().with_, (), {}, "plnt"),
    _P + "robustness.cases.RobustnessCase.perturbation": (lambda: _case().perturbation, (), {}, "nois"),
    _P + "robustness.cases.RobustnessCase.run": (lambda: _case().run, (), {}, "runss"),
    _P + "robustness.perturbation.Perturbation.with_": (
        lambda: importlib.import_module(_P + "robustness.perturbation").NOMINAL.with_,
        (),
        {},
        "nois",
    ),
    _P + "robustness.sweeps.sweep": (
        _function(_P + "robustness.sweeps.sweep"),
        (_case, "noise", [0.0]),
        {},
        "epss",
    ),
    _P + "sim.executors.batch_on_executor": (
        _function(_P + "sim.executors.batch_on_executor"),
        (None, "chained", None, 1.0),
        {"executor": None},
        "rtoll",
    ),
}
#: Callables whose ``**kwargs`` are names of the caller's own choosing (nothing to refuse), and why.
KWARGS_FREE = {
    _P + "book.checks.require_defaults": "the keywords are the notebook's settings, named by the notebook",
}


def _call_with(qualname: str, keywords: dict):
    factory, args, required, _ = KWARGS_CALLS[qualname]
    args = tuple(a() if a is _case else a for a in args)  # a robustness case is built when it is needed
    return factory()(*args, **required, **keywords)


def test_every_callable_taking_kwargs_is_listed():
    found = _kwargs_callables()
    listed = set(KWARGS_CALLS) | set(KWARGS_FREE)
    assert found == listed, (
        f"take **kwargs but are not in KWARGS_CALLS: {sorted(found - listed)}; "
        f"listed but take no **kwargs (any more): {sorted(listed - found)}"
    )


@pytest.mark.parametrize("qualname", sorted(KWARGS_CALLS))
def test_an_unknown_keyword_is_refused_by_name(qualname):
    from nonholonomic.core.errors import NonholonomicError

    with pytest.raises(NonholonomicError) as info:
        _call_with(qualname, {"not_a_keyword": 1})
    error = info.value
    assert isinstance(error, TypeError), f"{qualname}: refused with {type(error).__name__}, not a TypeError"
    assert error.argument == "not_a_keyword", f"{qualname}: the error names {error.argument!r}: {error}"
    assert "not_a_keyword" in str(error), f"{qualname}: the message does not name the keyword: {error}"


@pytest.mark.parametrize("qualname", sorted(KWARGS_CALLS))
def test_a_misspelt_keyword_is_refused_with_a_suggestion(qualname):
    from nonholonomic.core.errors import ArgumentTypeError

    misspelt = KWARGS_CALLS[qualname][3]
    with pytest.raises(ArgumentTypeError, match=rf"{misspelt} is not a keyword .*did you mean"):
        _call_with(qualname, {misspelt: 1})


def _private_imports() -> list[str]:
    """``from <a library module> import _name`` anywhere in the library: one module reaching into another."""
    found = []
    for path in sorted(Path(nonholonomic.__file__).parent.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            inside = isinstance(node, ast.ImportFrom) and (
                node.level > 0 or (node.module or "").startswith("nonholonomic")
            )
            if inside:
                found += [
                    f"{path.name}:{node.lineno} imports {alias.name} from {node.module}"
                    for alias in node.names
                    if alias.name.startswith("_") and not alias.name.startswith("__")
                ]
    return found


def test_no_module_imports_another_modules_private_names():
    offenders = _private_imports()
    assert not offenders, "private names are private to their module:\n" + "\n".join(offenders)
