"""Run-time switches shared by the notebooks and the library.

The test run sets the environment variable ``NONHOLONOMIC_TEST_MODE=1``.  Notebooks read
:func:`test_mode` to shorten horizons and sweeps; they never use it to skip a check.
"""

from __future__ import annotations

import os

__all__ = ["TEST_MODE_VARIABLE", "test_mode"]

#: Name of the environment variable that switches the notebooks to their short runs.
TEST_MODE_VARIABLE = "NONHOLONOMIC_TEST_MODE"


def test_mode() -> bool:
    """Return True when running under the test suite (``NONHOLONOMIC_TEST_MODE`` set).

    Any value other than ``""``, ``"0"``, ``"false"`` or ``"no"`` switches test mode on.

    Examples
    --------
    >>> import os
    >>> old = os.environ.pop(TEST_MODE_VARIABLE, None)
    >>> test_mode()
    False
    >>> os.environ[TEST_MODE_VARIABLE] = "1"
    >>> test_mode()
    True
    >>> if old is None:
    ...     del os.environ[TEST_MODE_VARIABLE]
    ... else:
    ...     os.environ[TEST_MODE_VARIABLE] = old
    """
    value = os.environ.get(TEST_MODE_VARIABLE, "").strip().lower()
    return value not in ("", "0", "false", "no")


test_mode.__test__ = False  # keep pytest from collecting it as a test
