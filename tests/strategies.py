"""Hypothesis strategies shared by the tests: states away from singularities, inputs."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st


def states_for(system, *, margin: float = 0.05):
    """A hypothesis strategy of states of ``system`` at least ``margin`` from its singularities."""
    n = system.n
    lows = [system.state_ranges[s][0] for s in system.state_names]
    highs = [system.state_ranges[s][1] for s in system.state_names]
    elements = [st.floats(lo, hi, allow_nan=False, allow_infinity=False) for lo, hi in zip(lows, highs)]

    def far_from_singular(q):
        d = system.numerics.singular_values(system.numerics.arguments(np.asarray(q)))
        return d is None or bool(np.all(np.abs(d) > margin))

    return st.tuples(*elements).map(np.array).filter(far_from_singular).map(lambda q: q.reshape(n))


def inputs_for(system, bound: float = 3.0):
    return st.lists(
        st.floats(-bound, bound, allow_nan=False, allow_infinity=False),
        min_size=system.m,
        max_size=system.m,
    ).map(np.array)
