"""Errata of the seed thesis, kept as data and checked live.

Every discrepancy between the seed and the verified library is an :class:`Erratum`: the
equation, what the seed prints, the correct form, a severity and a ``check`` function that
evaluates both versions and reports whether the seed's fails where the correct one holds.
Chapter modules (``chapter3_model``, ``chapter3_forms``, ...) register their entries on import;
:func:`all_errata` collects them and :func:`run_checks` evaluates every check.

Examples
--------
>>> entries = all_errata()
>>> all(isinstance(e, Erratum) for e in entries)
True
>>> all(result.passed for result in run_checks())
True
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable
from dataclasses import dataclass

__all__ = ["SEVERITIES", "CheckResult", "Erratum", "all_errata", "register", "run_checks"]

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


_REGISTRY: dict[str, Erratum] = {}


def register(erratum: Erratum) -> Erratum:
    """Add an erratum to the registry (keys must be unique)."""
    if erratum.key in _REGISTRY and _REGISTRY[erratum.key] is not erratum:
        raise ValueError(f"an erratum with key {erratum.key!r} is already registered")
    _REGISTRY[erratum.key] = erratum
    return erratum


def _load_chapters() -> None:
    for module in pkgutil.iter_modules(__path__):
        if module.name.startswith("chapter"):
            importlib.import_module(f"{__name__}.{module.name}")


def all_errata() -> list[Erratum]:
    """Every registered erratum, in the order of the seed's equations."""
    _load_chapters()

    def order(e: Erratum):
        digits = "".join(c if (c.isdigit() or c == ".") else " " for c in e.equation).split()
        numbers = [float(x) for x in digits[0].split(".") if x] if digits else [99.0]
        return (numbers, e.key)

    return sorted(_REGISTRY.values(), key=order)


def run_checks() -> list[CheckResult]:
    """Evaluate every erratum's check (in the order of :func:`all_errata`)."""
    return [e.check() for e in all_errata()]
