"""Move the library's modules into a layout that shows the architecture, and rewrite every reference.

Usage (from the repository root, on a clean work tree)::

    python scripts/relayout.py            # moves with git mv, rewrites imports and references
    python scripts/relayout.py --dry-run  # prints what it would move and how many files it would rewrite

The layout (issue 12)::

    nonholonomic/
      core/      errors, validation, symbolic, numeric, model, numerics, singularity, sampling, system,
                 lie, constraints, bridge
      analysis/  controllability, linearization, diagnostics, averaging
      control/   trajectories, controllers/
      sim/       closed_loop, simulation (beside the existing compiled core)
      book/      scenarios, figures, plotting, widgets, viewer, pictures, exercises/, errata/, reproduce
      forms/, models/, planning/, cli.py (the entry point: it parses before importing anything) and
      any other module or package stay where they are

What it does, in order:

1. ``git mv`` every module (or package) of :data:`MOVES` that exists at its old place (a module already at
   its new place is left alone: the script is idempotent, and modules added later by others move too if
   they are listed);
2. rewrites relative imports inside ``lib/nonholonomic`` (``from ..system import X`` in a module that moved
   becomes ``from ..core.system import X``), resolved module by module against the old layout;
3. rewrites dotted names ``nonholonomic.<old>`` and paths ``nonholonomic/<old>.py`` / ``nonholonomic/<old>/``
   in every tracked text file: lib/, tests/, benchmarks/, scripts/, notebooks/ (cell sources, JSON kept
   as nbformat writes it), docs/, README.md, Makefile, pyproject.toml, conftest.py;
4. rewrites the lazy ``_SUBMODULES`` of ``lib/nonholonomic/__init__.py`` into a mapping from the short name
   to the new dotted place, so ``nh.controllability``, ``from nonholonomic import closed_loop`` and every
   other short name the notebooks use keep working (the short names are the book's public API; the
   layout is where the code lives).

Running it a second time changes nothing.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "lib" / "nonholonomic"

#: old top-level name -> new dotted place (below ``nonholonomic``)
MOVES: dict[str, str] = {
    # core: the model, its numerics, the guard, the checks
    "errors": "core.errors",
    "validation": "core.validation",
    "symbolic": "core.symbolic",
    "numeric": "core.numeric",
    "model": "core.model",
    "numerics": "core.numerics",
    "singularity": "core.singularity",
    "sampling": "core.sampling",
    "system": "core.system",
    "lie": "core.lie",
    "constraints": "core.constraints",
    "bridge": "core.bridge",
    # analysis
    "controllability": "analysis.controllability",
    "linearization": "analysis.linearization",
    "diagnostics": "analysis.diagnostics",
    "averaging": "analysis.averaging",
    # control
    "trajectories": "control.trajectories",
    "controllers": "control.controllers",
    # simulation
    "closed_loop": "sim.closed_loop",
    "simulation": "sim.simulation",
    # the book
    "scenarios": "book.scenarios",
    "figures": "book.figures",
    "plotting": "book.plotting",
    "widgets": "book.widgets",
    "viewer": "book.viewer",
    "pictures": "book.pictures",
    "exercises": "book.exercises",
    "errata": "book.errata",
    "reproduce": "book.reproduce",
}

#: docstrings of the new packages
PACKAGE_DOCS = {
    "core": "The core: the symbolic model, its compiled numerics, the singularity guard, argument checks.",
    "analysis": "Analysis of a model: controllability (LARC, Kalman, Gramian), linearization, decay fits.",
    "control": "References and controllers: flat-output references (seed §4.2) and the laws of Chapter 4.",
}

TEXT_SUFFIXES = {".py", ".md", ".ipynb", ".toml", ".cfg", ".txt", ".yml", ".yaml", ".sh", ".ini", ".rst"}
TEXT_NAMES = {"Makefile", "run"}


# ----------------------------------------------------------------------------------------- helpers
def git(*args: str) -> str:
    return subprocess.run(["git", *args], cwd=ROOT, check=True, capture_output=True, text=True).stdout


def old_path(name: str) -> Path | None:
    """The module file or package directory of an old top-level name, if it is still there."""
    module, package = PACKAGE / f"{name}.py", PACKAGE / name
    if module.is_file():
        return module
    if package.is_dir() and (package / "__init__.py").is_file():
        return package
    return None


def new_path(name: str, source: Path) -> Path:
    target = PACKAGE.joinpath(*MOVES[name].split("."))
    return target.with_suffix(".py") if source.suffix == ".py" else target


def remap(dotted: str) -> str:
    """``nonholonomic.<old>[.rest]`` -> ``nonholonomic.<new>[.rest]`` (other names unchanged)."""
    parts = dotted.split(".")
    if len(parts) >= 2 and parts[0] == "nonholonomic" and parts[1] in MOVES:
        return ".".join(["nonholonomic", *MOVES[parts[1]].split("."), *parts[2:]])
    return dotted


def module_name(path: Path) -> str:
    """Dotted module name of a file below lib/ (a package's ``__init__`` is the package)."""
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def is_package(path: Path) -> bool:
    return path.name == "__init__.py"


# ----------------------------------------------------------------------------------------- step 1
def plan_moves() -> list[tuple[str, Path, Path]]:
    moves = []
    for name in MOVES:
        source = old_path(name)
        if source is not None:
            moves.append((name, source, new_path(name, source)))
    return moves


def ensure_packages() -> None:
    for package in sorted({v.split(".")[0] for v in MOVES.values()}):
        directory = PACKAGE / package
        directory.mkdir(exist_ok=True)
        init = directory / "__init__.py"
        if not init.exists():
            init.write_text(f'"""{PACKAGE_DOCS.get(package, package)}"""\n')
            git("add", str(init.relative_to(ROOT)))


# ----------------------------------------------------------------------------------------- step 2
RELATIVE = re.compile(r"^(?P<indent>[ \t]*)from (?P<dots>\.+)(?P<rest>[\w.]*) import ", re.MULTILINE)


def resolve(old_module: str, package: bool, dots: str, rest: str) -> str:
    parts = old_module.split(".")
    base = parts if package else parts[:-1]
    base = base[: len(base) - (len(dots) - 1)]
    return ".".join([*base, *([rest] if rest else [])])


def relative(from_module: str, package: bool, target: str) -> tuple[str, str]:
    here = from_module.split(".") if package else from_module.split(".")[:-1]
    there = target.split(".")
    common = 0
    while common < min(len(here), len(there)) and here[common] == there[common]:
        common += 1
    dots = "." * (len(here) - common + 1)
    return dots, ".".join(there[common:])


BARE = re.compile(
    r"^(?P<indent>[ \t]*)from (?P<dots>\.+) import (?P<names>[\w, ]+?)(?P<comment>[ \t]*#.*)?$", re.MULTILINE
)


def rewrite_relative_imports(text: str, old_module: str, new_module: str, package: bool) -> str:
    def replace_bare(match: re.Match) -> str:
        """``from . import a, b``: each name that moved is imported from its new package."""
        base = resolve(old_module, package, match["dots"], "")
        groups: dict[str, list[str]] = {}
        for name in (n.strip() for n in match["names"].split(",")):
            parent, _, leaf = remap(f"{base}.{name}").rpartition(".")
            groups.setdefault(parent, []).append(leaf)
        lines = []
        for parent, names in groups.items():
            dots, rest = relative(new_module, package, parent)
            lines.append(
                f"{match['indent']}from {dots}{rest} import {', '.join(names)}{match['comment'] or ''}"
            )
        return "\n".join(lines)

    text = BARE.sub(replace_bare, text)

    def replace(match: re.Match) -> str:
        target = resolve(old_module, package, match["dots"], match["rest"])
        dots, rest = relative(new_module, package, remap(target))
        return f"{match['indent']}from {dots}{rest} import "

    return RELATIVE.sub(replace, text)


# ----------------------------------------------------------------------------------------- step 3
def dotted_pattern() -> re.Pattern:
    names = "|".join(sorted(map(re.escape, MOVES), key=len, reverse=True))
    return re.compile(rf"\bnonholonomic\.(?P<name>{names})\b(?!\.py)")


def path_pattern() -> re.Pattern:
    names = "|".join(sorted(map(re.escape, MOVES), key=len, reverse=True))
    return re.compile(rf"\bnonholonomic/(?P<name>{names})(?P<end>\.py\b|/)")


def rewrite_references(text: str) -> str:
    text = dotted_pattern().sub(lambda m: "nonholonomic." + MOVES[m["name"]], text)
    text = path_pattern().sub(lambda m: "nonholonomic/" + MOVES[m["name"]].replace(".", "/") + m["end"], text)
    return text  # ``from nonholonomic import a, b`` keeps working through the lazy short names


def rewrite_notebook(text: str) -> str:
    notebook = json.loads(text)
    changed = False
    for cell in notebook.get("cells", []):
        source = cell.get("source", [])
        joined = "".join(source) if isinstance(source, list) else source
        new = rewrite_references(joined)
        if new != joined:
            changed = True
            cell["source"] = new.splitlines(keepends=True) if isinstance(source, list) else new
    if not changed:
        return text
    out = json.dumps(notebook, indent=1, ensure_ascii=False) + "\n"
    return out


# ----------------------------------------------------------------------------------------- step 4
SUBMODULES = re.compile(r"^_SUBMODULES = (?P<body>[\(\{].*?^[\)\}])", re.MULTILINE | re.DOTALL)


def rewrite_init(text: str) -> str:
    match = SUBMODULES.search(text)
    if match is None:
        raise SystemExit("relayout: _SUBMODULES not found in lib/nonholonomic/__init__.py")
    body = match["body"]
    if body.startswith("{"):  # already a mapping: add any new short names
        entries = dict(re.findall(r'"(\w+)": "([\w.]+)"', body))
    else:
        entries = {name: name for name in re.findall(r'"(\w+)"', body)}
    for short in list(entries):
        if entries[short] in MOVES:
            entries[short] = MOVES[entries[short]]
    for package in sorted({v.split(".")[0] for v in MOVES.values()}):
        entries.setdefault(package, package)
    lines = ["_SUBMODULES = {"] + [f'    "{k}": "{v}",' for k, v in sorted(entries.items())] + ["}"]
    text = text[: match.start()] + "\n".join(lines) + text[match.end() :]
    text = text.replace(
        'module = importlib.import_module(f".{name}", __name__)',
        'module = importlib.import_module(f".{_SUBMODULES[name]}", __name__)',
    )
    text = re.sub(
        r"_NAMES = \{(?P<body>.*?)\}",
        lambda m: (
            "_NAMES = {" + re.sub(r'": "(\w+)"', lambda n: f'": "{MOVES.get(n[1], n[1])}"', m["body"]) + "}"
        ),
        text,
        count=1,
        flags=re.DOTALL,
    )
    return text


# ----------------------------------------------------------------------------------------- step 5
LINE_LENGTH = 110


def _docstring_lines(text: str) -> set[int]:
    """Numbers (from 0) of the lines that lie in a docstring or a comment: the only ones safe to wrap."""
    import io
    import tokenize

    lines: set[int] = set()
    previous = tokenize.NEWLINE
    try:
        for token in tokenize.generate_tokens(io.StringIO(text).readline):
            if token.type == tokenize.COMMENT:
                lines.add(token.start[0] - 1)
            elif token.type == tokenize.STRING and token.string.lstrip("rRbBuU").startswith(('"""', "'''")):
                if previous in (tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT):  # a statement of its own
                    lines.update(range(token.start[0] - 1, token.end[0]))
            if token.type not in (tokenize.COMMENT, tokenize.NL):  # NL: a line break inside brackets
                previous = token.type
    except (tokenize.TokenError, SyntaxError):  # pragma: no cover - not Python: wrap nothing
        return set()
    return lines


def shorten_long_lines(text: str) -> str:
    """Docstring and comment lines that the longer dotted names pushed over the line length, shortened.

    A doctest's exception line is cut at a word and ends with ``...`` (the doctests run with ELLIPSIS);
    a line of prose is wrapped at a word, its continuation indented like it.  Only lines of docstrings
    and comments that name a ``nonholonomic.`` module are touched; code is left to the import sorter.
    """
    safe = _docstring_lines(text)
    out = []
    for number, line in enumerate(text.split("\n")):
        if len(line) <= LINE_LENGTH or "nonholonomic." not in line or number not in safe:
            out.append(line)
            continue
        indent = line[: len(line) - len(line.lstrip())]
        stripped = line.strip()
        if re.match(r"nonholonomic\.[\w.]+Error: ", stripped):  # a doctest's exception line
            cut = line.rfind(" ", 0, LINE_LENGTH - 4)
            out.append(line[:cut] + " ...")
            continue
        cut = line.rfind(" ", len(indent) + 10, LINE_LENGTH)
        if cut < 0:
            out.append(line)
            continue
        extra = "  " if stripped.startswith(("* ", "- ")) else ""
        prefix = "# " if stripped.startswith("#") else ""
        out.append(line[:cut].rstrip())
        out.append(indent + prefix + extra + line[cut + 1 :].lstrip())
    return "\n".join(out)


def tidy_imports(paths: list[Path]) -> None:
    """Sort the rewritten imports (ruff's isort rules, as the project configures them)."""
    py = [str(p) for p in paths if p.suffix in (".py", ".ipynb")]
    if py:
        subprocess.run([sys.executable, "-m", "ruff", "check", "--select", "I", "--fix", "-q", *py], cwd=ROOT)


# ----------------------------------------------------------------------------------------- main
def tracked_text_files() -> list[Path]:
    files = []
    for line in git("ls-files").splitlines():
        path = ROOT / line
        if path.is_file() and (path.suffix in TEXT_SUFFIXES or path.name in TEXT_NAMES):
            files.append(path)
    return files


def python_modules_before() -> dict[Path, str]:
    """Every module file of the package and its dotted name in the old layout."""
    return {p: module_name(p) for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dry-run", action="store_true", help="print the plan, change nothing")
    args = parser.parse_args(argv)
    moves = plan_moves()
    if args.dry_run:
        for _name, source, target in moves:
            print(f"git mv {source.relative_to(ROOT)} {target.relative_to(ROOT)}")
        print(f"{len(moves)} moves")
        return 0
    if git("status", "--porcelain", "--untracked-files=no").strip():
        print("relayout: the work tree has uncommitted changes; commit or stash them first", file=sys.stderr)
        return 2

    # old module names of every file, before anything moves
    before = python_modules_before()
    ensure_packages()
    moved_files: dict[Path, Path] = {}
    for _name, source, target in moves:
        git("mv", str(source.relative_to(ROOT)), str(target.relative_to(ROOT)))
        if source.suffix == ".py":
            moved_files[source] = target
        else:
            for old in [p for p in before if source in p.parents]:
                moved_files[old] = target / old.relative_to(source)

    # step 2: relative imports, resolved against the old layout
    imports_changed: list[Path] = []
    for old_file, old_module in before.items():
        new_file = moved_files.get(old_file, old_file)
        if not new_file.exists():
            continue
        new_module = module_name(new_file)
        text = new_file.read_text()
        new = rewrite_relative_imports(text, old_module, new_module, is_package(old_file))
        if new != text:
            new_file.write_text(new)
            imports_changed.append(new_file)

    # step 3: dotted names and paths everywhere
    rewritten = 0
    touched: list[Path] = []
    for path in tracked_text_files():
        if path.resolve() == Path(__file__).resolve():
            continue
        text = path.read_text()
        new = rewrite_notebook(text) if path.suffix == ".ipynb" else rewrite_references(text)
        if path == PACKAGE / "__init__.py":
            new = rewrite_init(new)
        if path.suffix == ".py":
            new = shorten_long_lines(new)
        if new != text:
            path.write_text(new)
            rewritten += 1
            touched.append(path)
    tidy_imports(sorted(set(touched + imports_changed)))
    git("add", "-A", str(PACKAGE.relative_to(ROOT)))
    print(f"relayout: {len(moves)} modules moved, {rewritten} files rewritten")
    return 0


if __name__ == "__main__":
    sys.exit(main())
