"""Shared fixtures and hypothesis strategies for the library tests."""

from __future__ import annotations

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
