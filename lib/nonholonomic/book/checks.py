"""The guard at the top of every notebook's final checks cell.

A notebook's checks assert what its text claims *for the defaults* (horizons, gains, sizes of sweeps).
A reader who follows a "Try this" prompt changes one of them and re-runs; the checks must then say which
default was changed instead of failing with a bare ``AssertionError`` on a number that was never claimed.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

__all__ = ["DefaultChanged", "require_defaults"]


class DefaultChanged(AssertionError):
    """The checks were asked for after a reader changed a default that the claims depend on.

    Raised by :func:`require_defaults`; it is an ``AssertionError``, so a notebook's ``checks`` cell fails
    with its message rather than with a misleading numerical assertion.

    Examples
    --------
    >>> issubclass(DefaultChanged, AssertionError)
    True
    >>> try:
    ...     require_defaults({"N": 10}, N=30)
    ... except DefaultChanged as error:
    ...     print("N = 10 (default 30)" in str(error))
    True
    """


def _same(value, default) -> bool:
    try:
        if isinstance(default, (int, float, complex, np.number)) and not isinstance(default, bool):
            return bool(np.isclose(value, default, rtol=1e-12, atol=0.0))
        if isinstance(default, (tuple, list, np.ndarray)):
            a, b = np.asarray(value), np.asarray(default)
            return a.shape == b.shape and bool(np.allclose(a, b, rtol=1e-12, atol=0.0))
        return bool(value == default)
    except (TypeError, ValueError):
        return False


def require_defaults(namespace: Mapping[str, object], **defaults) -> None:
    """Raise :class:`DefaultChanged`, naming every changed default, unless ``namespace`` holds the defaults.

    Parameters
    ----------
    namespace : mapping
        Where the notebook's settings live (``globals()`` in a notebook).
    **defaults
        Each setting's name and the default value the text's claims are made for.

    Raises
    ------
    DefaultChanged
        A subclass of ``AssertionError`` whose message names each changed setting, its default and the
        value found.

    Examples
    --------
    >>> require_defaults({"TAU": 0.5, "N": 30}, TAU=0.5, N=30)
    >>> require_defaults({"TAU": 0.0, "N": 30}, TAU=0.5, N=30)
    Traceback (most recent call last):
    ...
    nonholonomic.book.checks.DefaultChanged: The checks below assert ... TAU = 0.0 (default 0.5) was ...
    """
    changed = []
    for name, default in defaults.items():
        if name not in namespace:
            changed.append(f"{name} is not defined (default {default!r})")
        elif not _same(namespace[name], default):
            changed.append(f"{name} = {namespace[name]!r} (default {default!r})")
    if changed:
        which = ", ".join(changed)
        verb = "was" if len(changed) == 1 else "were"
        raise DefaultChanged(
            f"The checks below assert the text's claims for the defaults, and {which} {verb} changed. "
            "Set it back to its default and re-run to check the claims."
        )
