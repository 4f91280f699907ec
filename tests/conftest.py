"""Shared fixtures and hypothesis strategies for the library tests."""

from __future__ import annotations

import json
from collections import Counter

import pytest
from hypothesis import HealthCheck, settings

import nonholonomic as nh

settings.register_profile(
    "book", max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile("book")


@pytest.fixture(scope="session")
def unicycle():
    return nh.models.unicycle()


@pytest.fixture(scope="session")
def car():
    return nh.models.kinematic_car(wheelbase=1.5)


@pytest.fixture(scope="session")
def auv():
    return nh.models.auv()


@pytest.fixture(scope="session")
def models(unicycle, car, auv):
    return {"unicycle": unicycle, "car": car, "auv": auv}


# ----------------------------------------------------------------------------- fuzz suite counts
# tests/test_fuzz.py records the outcome of every malformed call in the counter of this fixture; the
# counts are printed in the terminal summary (added up over xdist workers).
_FUZZ = pytest.StashKey[Counter]()


@pytest.fixture(scope="session")
def fuzz_outcomes(request) -> Counter:
    """The outcomes of the fuzz suite's calls, reported at the end of the run."""
    return request.config.stash.setdefault(_FUZZ, Counter())


def pytest_sessionfinish(session):
    counts = session.config.stash.get(_FUZZ, None)
    workeroutput = getattr(session.config, "workeroutput", None)
    if counts and workeroutput is not None:  # an xdist worker: hand the counts to the controller
        workeroutput["fuzz_outcomes"] = json.dumps(dict(counts))


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    counts = getattr(node, "workeroutput", {}).get("fuzz_outcomes")
    if counts:
        node.config.stash.setdefault(_FUZZ, Counter()).update(json.loads(counts))


def pytest_terminal_summary(terminalreporter):
    counts = terminalreporter.config.stash.get(_FUZZ, None)
    if not counts:
        return
    total = sum(counts.values())
    terminalreporter.section("fuzz suite (malformed input, tests/test_fuzz.py)")
    terminalreporter.write_line(f"{total} malformed calls, each bounded in time:")
    for outcome, count in sorted(counts.items(), key=lambda item: (-item[1], item[0])):
        terminalreporter.write_line(f"  {count:6d}  {outcome}")
