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


#: The issue's criterion: of the malformed calls (those not legitimately accepted), at least this fraction
#: must end in a library error naming the argument.  Judged once at least ``FUZZ_MINIMUM_CALLS`` were made
#: (a selection of a few targets, ``-k``, is not a measurement).
FUZZ_NAMED_FRACTION = 0.95
FUZZ_MINIMUM_CALLS = 100
_LEGITIMATE = ("finite result of the right shape", "singular configuration error")
_NAMED = "library error naming the argument"


def fuzz_named_fraction(counts: Counter) -> tuple[float, int]:
    """The fraction of malformed calls refused by a library error naming the argument, and their number.

    The calls counted are all of them except the legitimate acceptances (a huge but finite value that
    gave a finite result or a singularity error); hangs, foreign errors, unnamed arguments and
    malformed input accepted count against the fraction, also those of pending targets.
    """
    total = sum(counts.values())
    legitimate = sum(n for outcome, n in counts.items() if outcome.split(": ")[-1] in _LEGITIMATE)
    judged = total - legitimate
    named = sum(n for outcome, n in counts.items() if outcome.split(": ")[-1] == _NAMED)
    return (named / judged if judged else 1.0), judged


def pytest_sessionfinish(session):
    counts = session.config.stash.get(_FUZZ, None)
    workeroutput = getattr(session.config, "workeroutput", None)
    if counts and workeroutput is not None:  # an xdist worker: hand the counts to the controller
        workeroutput["fuzz_outcomes"] = json.dumps(dict(counts))
        return
    if counts and sum(counts.values()) >= FUZZ_MINIMUM_CALLS:
        fraction, _ = fuzz_named_fraction(counts)
        if fraction < FUZZ_NAMED_FRACTION and session.exitstatus == 0:
            session.exitstatus = pytest.ExitCode.TESTS_FAILED  # the criterion fails the run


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
    fraction, judged = fuzz_named_fraction(counts)
    verdict = (
        f"not judged: fewer than {FUZZ_MINIMUM_CALLS} calls"
        if total < FUZZ_MINIMUM_CALLS
        else ("met" if fraction >= FUZZ_NAMED_FRACTION else "FAILED (the run fails)")
    )
    terminalreporter.write_line(
        f"{fraction:.1%} of the {judged} malformed calls (legitimate acceptances of huge values left out) "
        f"ended in a library error naming the argument; criterion >= {FUZZ_NAMED_FRACTION:.0%}: {verdict}"
    )
