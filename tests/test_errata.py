"""Every registered erratum, whichever chapter registered it: well formed, and its live check confirms it."""

from __future__ import annotations

import pytest

import nonholonomic as nh

ERRATA = nh.errata.all_errata()


def test_keys_are_unique_and_every_chapter_contributes():
    keys = [e.key for e in ERRATA]
    assert len(keys) == len(set(keys))
    chapters = {e.equation.lstrip("(§").split(".")[0] for e in ERRATA}
    assert {"2", "3", "4"} <= chapters


@pytest.mark.parametrize("erratum", ERRATA, ids=lambda e: e.key)
def test_each_check_confirms_its_erratum(erratum):
    assert erratum.severity in nh.errata.SEVERITIES
    assert erratum.seed and erratum.correct and erratum.explanation and erratum.how_checked
    result = erratum.check()
    assert isinstance(result, nh.errata.CheckResult)
    assert not result.seed_holds, f"{erratum.key}: the seed's version holds: {result.detail}"
    assert result.correct_holds, f"{erratum.key}: the corrected version fails: {result.detail}"
    assert result.detail
    assert erratum.check() == result  # deterministic
