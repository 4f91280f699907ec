"""Errata of the seed thesis, kept as data and checked live.

Every discrepancy between the seed and the verified library is an :class:`Erratum`: the equation, what the
seed prints, the correct form, a severity and a ``check`` function that evaluates both versions and reports
whether the seed's fails where the correct one holds. The library's entries are data: one JSON file per
chapter module listed in :data:`CHAPTERS` (``data/<chapter>.json``, installed with the package) holds the text
of the chapter's errata in the seed's order, each entry with the fields of :class:`Erratum`, the name of its
check and, where the check is not a generic one, a one-line ``bespoke`` reason; the LaTeX of a formula the
check evaluates as a sympy expression is left out and typeset from that expression (the module's ``TYPESET``).
The chapter module holds only the checks, ``CHECKS`` (name -> check); :func:`table` joins the two on demand.
The checks come from the generic checkers of :mod:`~nonholonomic.book.errata.checks` (formula residuals at
random states with sympy expressions for both versions, ranks, simulations; bespoke code only where the
property is none of these), under the one tolerance policy :func:`~nonholonomic.book.errata.checks.tolerance`.
Nothing registers itself on import: :func:`all_errata` reads the tables, plus any erratum a reader adds with
:func:`register`, and :func:`run_checks` evaluates every check.

Examples
--------
>>> entries = all_errata()
>>> all(isinstance(e, Erratum) for e in entries)
True
>>> all(result.passed for result in run_checks())
True
"""

from __future__ import annotations

import dataclasses
import importlib
import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cache
from importlib import resources

__all__ = [
    "CHAPTERS",
    "SEVERITIES",
    "CheckResult",
    "Erratum",
    "all_errata",
    "register",
    "run_checks",
    "table",
]

#: The chapters whose data files and checks (:func:`table`) make the library's errata, in the seed's order.
CHAPTERS = ("chapter2", "chapter3_model", "chapter3_forms", "chapter4_tracking", "chapter4_stabilization")

#: Allowed severities, from mild to serious.
SEVERITIES = ("typo", "incomplete", "wrong maths")


@dataclass(frozen=True)
class CheckResult:
    """Outcome of an erratum's check.

    Attributes
    ----------
    seed_holds : bool
        Whether the seed's printed version satisfies the property tested.
    correct_holds : bool
        Whether the library's corrected version satisfies it.
    detail : str
        What was evaluated (for example a residual norm at random states).

    Examples
    --------
    >>> CheckResult(seed_holds=False, correct_holds=True, detail="demo").passed
    True
    >>> CheckResult(seed_holds=True, correct_holds=True).passed  # the seed is right: no erratum
    False
    """

    seed_holds: bool
    correct_holds: bool
    detail: str = ""

    @property
    def passed(self) -> bool:
        """An erratum is confirmed when the seed's version fails and the correct one holds."""
        return (not self.seed_holds) and self.correct_holds


@dataclass(frozen=True)
class Erratum:
    """One discrepancy between the seed and the verified library.

    Attributes
    ----------
    key : str
        A short unique identifier, for example ``"3.2-r13"``.
    equation : str
        The seed's equation number or section, for example ``"(3.2)"``.
    seed : str
        What the seed prints (LaTeX allowed).
    correct : str
        The correct form (LaTeX allowed).
    severity : str
        One of :data:`SEVERITIES`.
    explanation : str
        Why the seed is wrong and how the library resolves it.
    check : callable returning CheckResult
        Evaluates the seed's and the correct version live.
    how_checked : str
        One sentence on how the check decides.

    Examples
    --------
    >>> entry = all_errata()[0]
    >>> entry.key, entry.severity in SEVERITIES, entry.check().passed
    ('1.1-linear', True, True)
    """

    key: str
    equation: str
    seed: str
    correct: str
    severity: str
    explanation: str
    check: Callable[[], CheckResult]
    how_checked: str

    def __post_init__(self) -> None:
        if self.severity not in SEVERITIES:
            raise ValueError(f"severity must be one of {SEVERITIES}; got {self.severity!r}")


_ADDED: dict[str, Erratum] = {}  # errata added by a reader with register()


def _library() -> dict[str, Erratum]:
    entries: dict[str, Erratum] = {}
    for chapter in CHAPTERS:
        for entry in table(chapter):
            if entry.key in entries:
                raise ValueError(f"two errata have the key {entry.key!r}")
            entries[entry.key] = entry
    return entries


def table(chapter: str) -> tuple[Erratum, ...]:
    """The errata of one chapter: its data file's entries joined with its module's checks, built on demand.

    Nothing is built on import.  An entry naming a check that the chapter module's ``CHECKS`` lacks, or a
    check that no entry names, is a ``ValueError`` saying which.

    Parameters
    ----------
    chapter : str
        One of :data:`CHAPTERS`.

    Returns
    -------
    tuple of Erratum
        The chapter's entries, in the seed's order.

    Examples
    --------
    >>> [e.key for e in table("chapter2")][:2]
    ['1.1-linear', '2.2-nullspace-dim']
    """
    if chapter not in CHAPTERS:
        raise ValueError(f"table: chapter must be one of {CHAPTERS}; got {chapter!r}")
    return _built(chapter)


#: The fields of a data file's entry: those of :class:`Erratum` (its ``check`` by name), and ``bespoke``.
_FIELDS = tuple(f.name for f in dataclasses.fields(Erratum))


@cache
def _built(chapter: str) -> tuple[Erratum, ...]:
    """A chapter's data file joined with its module's checks, built once (the checks not yet run).

    An entry whose check evaluates sympy expressions takes its ``seed`` and ``correct`` LaTeX from the
    module's ``TYPESET`` (typeset from those very expressions), not from the data file.
    """
    module = importlib.import_module(f"{__name__}.{chapter}")
    entries = [_typeset(chapter, entry, getattr(module, "TYPESET", {})) for entry in _entries(chapter)]
    return _joined(chapter, entries, module.CHECKS)


def _typeset(chapter: str, entry: dict, typeset: Mapping[str, Mapping[str, Callable[[], str]]]) -> dict:
    """``entry`` with the LaTeX fields its module typesets; a field in both places is refused."""
    generated = typeset.get(entry.get("key"), {})
    both = sorted(set(generated) & set(entry))
    if both:
        raise ValueError(
            f"errata data/{chapter}.json: {entry['key']!r} writes {both}, which {chapter}.TYPESET typesets"
        )
    return {**entry, **{name: text() for name, text in generated.items()}}


def _entries(chapter: str) -> list[dict]:
    """The entries of ``data/<chapter>.json`` in the seed's order: the errata's text, their checks' names."""
    data = resources.files(__name__) / "data" / f"{chapter}.json"
    return json.loads(data.read_text(encoding="utf-8"))


def _joined(chapter: str, entries: list[dict], checks: Mapping[str, Callable[[], CheckResult]]):
    """Each entry with the check it names: every name must be in ``checks``, every check named by an entry."""
    named = [entry.get("check") for entry in entries]
    missing = [f"{e.get('key')!r} names {name!r}" for e, name in zip(entries, named) if name not in checks]
    if missing:
        raise ValueError(
            f"errata data/{chapter}.json: entries name checks that {chapter}.CHECKS does not have: "
            + "; ".join(missing)
        )
    unused = sorted(set(checks) - set(named))
    if unused:
        raise ValueError(f"errata {chapter}.CHECKS: no entry of data/{chapter}.json names {unused}")
    return tuple(_erratum(entry, checks[entry["check"]]) for entry in entries)


def _erratum(entry: dict, check: Callable[[], CheckResult]) -> Erratum:
    """One data entry as an :class:`Erratum` with its ``check``.

    A check built outside :mod:`~nonholonomic.book.errata.checks` (a chapter's ``_check_*``) must say in
    its entry, ``"bespoke": "..."``, which property it tests that the generic checkers cannot; a generic one
    must not.
    """
    from . import checks

    fields = dict(entry)
    reason = fields.pop("bespoke", "")
    if set(fields) != set(_FIELDS):
        raise ValueError(
            f"erratum {fields.get('key')!r}: its entry needs the fields {_FIELDS} (and optionally "
            f"'bespoke'); got {tuple(entry)}"
        )
    generic = getattr(check, "__module__", None) == checks.__name__
    if generic == bool(reason) or "\n" in reason:
        need = "no bespoke reason (its check is generic)" if generic else "a one-line bespoke reason"
        raise ValueError(f"erratum {fields['key']!r}: its entry needs {need}")
    return Erratum(**{**fields, "check": check})


def register(erratum: Erratum) -> Erratum:
    """Add an erratum of your own to :func:`all_errata` (keys must be unique).

    Parameters
    ----------
    erratum : Erratum
        The entry, with a live ``check``.

    Returns
    -------
    Erratum
        The same entry.

    Examples
    --------
    >>> confirmed = lambda: CheckResult(False, True, "demo")
    >>> mine = Erratum("x-demo", "(9.9)", "a", "b", "typo", "demo", confirmed, "demo")
    >>> register(mine) is mine, "x-demo" in {e.key for e in all_errata()}
    (True, True)
    >>> _ = _ADDED.pop("x-demo")
    """
    library = _library()
    known = _ADDED.get(erratum.key) or library.get(erratum.key)
    if known is not None and known is not erratum:
        raise ValueError(f"an erratum with key {erratum.key!r} is already registered")
    if erratum.key not in library:
        _ADDED[erratum.key] = erratum
    return erratum


def all_errata() -> list[Erratum]:
    """Every erratum (the chapters' tables and those a reader registered), in the seed's order.

    Returns
    -------
    list of Erratum

    Examples
    --------
    >>> len(all_errata()) >= 40
    True
    """

    def order(e: Erratum):
        digits = "".join(c if (c.isdigit() or c == ".") else " " for c in e.equation).split()
        numbers = [float(x) for x in digits[0].split(".") if x] if digits else [99.0]
        return (numbers, e.key)

    return sorted({**_library(), **_ADDED}.values(), key=order)


def run_checks() -> list[CheckResult]:
    """Evaluate every erratum's check (in the order of :func:`all_errata`).

    Returns
    -------
    list of CheckResult

    Examples
    --------
    >>> results = run_checks()
    >>> len(results) == len(all_errata()) and all(r.passed for r in results)
    True
    """
    return [e.check() for e in all_errata()]
