"""Fuzz suite: malformed input to every public numeric function (issue 11).

Each *target* is one argument of one public function.  Hypothesis draws malformed values for it
(NaN and inf, huge values, complex numbers, strings, None, booleans, empty and wrong-shaped arrays,
ragged lists, unsorted and non-finite time grids, bad keyword values) and the call runs under a
time limit.  The outcome must be one of

* a library error (:class:`nonholonomic.core.errors.NonholonomicError`, also a ``ValueError`` or
  ``TypeError``) whose message names the argument, or
* for values that could be legitimate (huge but finite numbers), a finite result of the right shape,
  or a :class:`~nonholonomic.core.errors.SingularConfigurationError`.

Never a hang, a foreign error from deep inside numpy, scipy or sympy, or a silently wrong answer
(an unambiguously malformed value that is accepted).  The counts of each outcome are printed at the
end of the test run (see ``tests/conftest.py``).

Targets on the closed-loop and open-loop simulators (whose argument checks come with the compiled
core) carry ``xfail(reason="compiled core pending", strict=False)`` and are still run, under the same
time limit; their outcomes are counted apart.  Every call is made after the modules it may import
are loaded and the simulators compiled (an alarm must never interrupt an import or a first
compilation).
"""

from __future__ import annotations

import importlib
import math
import re
import signal
import threading
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic.core.errors import NonholonomicError, SingularConfigurationError

# modules the library imports lazily: loaded now, never under the alarm
for _module in ("control", "scipy.integrate", "scipy.interpolate", "scipy.optimize", "nonholonomic.sim"):
    try:
        importlib.import_module(_module)
    except ImportError:  # pragma: no cover - an optional part not there yet
        pass

TIME_LIMIT = 5.0  # seconds per call
RETRY_LIMIT = 30.0  # seconds for the one retry of a call that timed out
EXAMPLES = 12  # hypothesis examples per target
SLOW_EXAMPLES = 4  # for targets that run a simulation


class CallTimedOut(Exception):
    """Raised by the alarm when a fuzzed call exceeds :data:`TIME_LIMIT`."""


def _call_with_limit(function: Callable[[], object], seconds: float = TIME_LIMIT):
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "setitimer"):
        return function()  # pragma: no cover - no alarm off the main thread

    def alarm(signum, frame):
        raise CallTimedOut(f"no result after {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        return function()
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


# ----------------------------------------------------------------------------- malformed values
@dataclass(frozen=True)
class Bad:
    """A malformed value; ``maybe`` marks values a function may legitimately accept (huge numbers)."""

    value: object
    label: str
    maybe: bool = False

    def __repr__(self) -> str:
        return f"Bad({self.label})"


NAN, INF = float("nan"), float("inf")


def _scalar_bads(*, positive: bool = True, allow_huge: bool = True, optional: bool = False) -> list[Bad]:
    bads = [
        Bad(NAN, "nan"),
        Bad(INF, "inf"),
        Bad(-INF, "-inf"),
        Bad("1", "string '1'"),
        *([] if optional else [Bad(None, "None")]),
        Bad(1j, "complex 1j"),
        Bad(1 + 0j, "complex 1+0j"),
        Bad([1.0], "list [1.0]"),
        Bad(np.array([1.0, 2.0]), "array of 2"),
        Bad(True, "bool True"),
        Bad(sp.Symbol("a"), "sympy symbol"),
        Bad({}, "dict"),
    ]
    if positive:
        bads += [Bad(0.0, "zero"), Bad(-1.0, "negative"), Bad(-1e-300, "tiny negative")]
    if allow_huge:
        bads += [Bad(1e300, "1e300", maybe=True), Bad(10**400, "int 1e400")]
    if not positive:
        bads += [Bad(-1e300, "-1e300", maybe=True)]
    return bads


def _integer_bads(minimum: int, *, optional: bool = False) -> list[Bad]:
    bads = [
        Bad(minimum - 1, f"{minimum - 1} (below {minimum})"),
        Bad(-5, "-5") if minimum > -5 else Bad("x", "string"),
        Bad(2.5, "2.5"),
        Bad(NAN, "nan"),
        Bad(INF, "inf"),
        Bad("3", "string '3'"),
        Bad(None, "None"),
        Bad(True, "bool True"),
        Bad(3j, "complex"),
        Bad([3], "list [3]"),
    ]
    return [b for b in bads if not (optional and b.value is None)]


def _array_bads(
    shape: tuple[int, ...], *, base: np.ndarray | None = None, huge: bool = True, batch: bool = False
) -> list[Bad]:
    """Malformed arrays for an argument of ``shape``; ``batch`` when leading batch axes are legitimate."""
    good = np.full(shape, 0.1) if base is None else np.asarray(base, dtype=float)
    bads = []
    for v, label in ((NAN, "nan"), (INF, "inf"), (-INF, "-inf")):
        a = good.copy()
        a.flat[-1] = v
        bads.append(Bad(a, f"{label} entry"))
    c = good.astype(complex)
    c.flat[0] += 1j
    bads += [
        Bad(c, "complex entries"),
        Bad(good.astype(complex), "complex dtype with zero imaginary part"),
        Bad(good.astype(str), "strings of numbers"),
        Bad(np.full(shape, "a"), "strings"),
        Bad(None, "None"),
        Bad(np.zeros((0, *shape[1:])) if shape else np.zeros(0), "empty"),
        Bad(np.zeros((*shape[:-1], shape[-1] + 1)) if shape else np.zeros(2), "last axis too long"),
        Bad(np.zeros((*shape[:-1], max(shape[-1] - 1, 0))) if shape else np.zeros((2, 2)), "last axis short"),
        *([] if batch else [Bad(np.zeros((2, 2, 2, *shape)), "too many axes")]),
        Bad(np.ones(shape, dtype=bool), "booleans"),
        Bad("abc", "string"),
        Bad({"a": 1}, "dict"),
        Bad([[0.1, 0.2], [0.3]], "ragged list"),
        Bad(
            np.array([sp.Symbol("a")] * int(np.prod(shape) or 1), dtype=object).reshape(shape or ()),
            "symbols",
        ),
    ]
    if huge:
        big = good.copy()
        big.flat[0] = 1e300
        bads.append(Bad(big, "1e300 entry", maybe=True))
        bigger = np.full(shape, 1e308)
        bads.append(Bad(bigger, "all 1e308", maybe=True))
    return bads


def _time_grid_bads(stop: float) -> list[Bad]:
    return [
        Bad(np.array([0.0, NAN, stop]), "nan inside"),
        Bad(np.array([0.0, INF]), "inf inside"),
        Bad(np.array([0.0, stop, stop / 2]), "unsorted"),
        Bad(np.array([0.0, stop / 2, stop / 2, stop]), "repeated time"),
        Bad(np.array([0.0, 2 * stop]), "beyond the horizon"),
        Bad(np.array([-1.0, stop]), "negative time"),
        Bad(np.array([]), "empty"),
        Bad(np.zeros((2, 2)), "2-D"),
        Bad(np.array([0.0, 1j]), "complex"),
        Bad("0 1 2", "string"),
        Bad(None, "None"),
        Bad([0.0, "1"], "mixed list"),
    ]


def _mapping_bads(key: str, *, positive: bool = False, also: tuple = ()) -> list[Bad]:
    bads = [
        Bad({key: NAN}, f"{key}=nan"),
        Bad({key: INF}, f"{key}=inf"),
        Bad({key: "1"}, f"{key}='1'"),
        Bad({key: None}, f"{key}=None"),
        Bad({key: 1j}, f"{key}=1j"),
        Bad({key: [1.0, 2.0]}, f"{key}=list"),
        Bad({"no_such_parameter": 1.0}, "unknown name"),
        Bad({3: 1.0}, "integer key"),
        Bad("a=1", "string"),
        Bad([(key, 1.0)], "list of pairs"),
        Bad({key: 1e300}, f"{key}=1e300", maybe=True),
        *also,
    ]
    if positive:
        bads += [Bad({key: 0.0}, f"{key}=0"), Bad({key: -1.0}, f"{key}=-1")]
    return bads


def _callable_bads(shape: tuple[int, ...]) -> list[Bad]:
    n = shape[0] if shape else 1
    return [
        Bad(3.0, "a number"),
        Bad("f", "a string"),
        Bad(None, "None"),
        Bad(lambda t: np.full(shape, NAN), "returns nan"),
        Bad(lambda t: np.zeros(n + 1), "returns the wrong shape"),
        Bad(lambda t: np.zeros(shape, dtype=complex) + 1j, "returns complex"),
        Bad(lambda t: "x", "returns a string"),
        Bad(lambda t: None, "returns None"),
    ]


def _symbolic_bads(shape: tuple[int, int], *, any_shape: bool = False) -> list[Bad]:
    rows, cols = shape
    bads = [
        Bad("x", "a string"),
        Bad(None, "None"),
        Bad(sp.Matrix(rows, cols, lambda i, j: sp.zoo if i == j == 0 else 0), "zoo entry"),
        Bad(sp.Matrix(rows, cols, lambda i, j: sp.nan if i == j == 0 else 0), "nan entry"),
        Bad(sp.zeros(rows + 1, cols), "too many rows"),
        Bad(sp.zeros(max(rows - 1, 1), cols + 1), "wrong shape"),
        Bad(3.0, "a number"),
        Bad({"a": 1}, "dict"),
        Bad(lambda x: x, "a function"),
    ]
    return [b for b in bads if not (any_shape and b.label in ("too many rows", "wrong shape"))]


def _times_bads() -> list[Bad]:
    """Bad times for functions that take times of any shape."""
    return [
        Bad(np.array([0.0, NAN]), "nan entry"),
        Bad(np.array([0.0, INF]), "inf entry"),
        Bad(np.array([0.0, 1j]), "complex entry"),
        Bad(np.array(["0", "1"]), "strings of numbers"),
        Bad("abc", "string"),
        Bad(None, "None"),
        Bad(np.ones(2, dtype=bool), "booleans"),
        Bad({"t": 1}, "dict"),
        Bad([[0.1, 0.2], [0.3]], "ragged list"),
        Bad(NAN, "nan scalar"),
        Bad(sp.Symbol("t"), "a symbol"),
        Bad(np.array([0.0, 1e300]), "1e300", maybe=True),
    ]


def _bool_bads() -> list[Bad]:
    return [
        Bad("no", "string 'no'"),
        Bad(None, "None"),
        Bad(2, "integer 2"),
        Bad(NAN, "nan"),
        Bad([True], "list"),
    ]


# ----------------------------------------------------------------------------- the objects fuzzed
class World:
    """The library objects the targets call, built once on first use."""

    @cached_property
    def unicycle(self):
        return nh.models.unicycle()

    @cached_property
    def car(self):
        return nh.models.kinematic_car(wheelbase=1.5)

    @cached_property
    def auv(self):
        return nh.models.auv()

    @cached_property
    def chained(self):
        return nh.forms.chained_form((2, 2, 1))

    @cached_property
    def T(self):
        return nh.forms.auv_chained()

    @cached_property
    def P(self):
        return nh.forms.chained_to_power((2, 2, 1))

    @cached_property
    def AP(self):
        return nh.forms.auv_power()

    @cached_property
    def ref(self):
        return nh.trajectories.sinusoid()

    @cached_property
    def ref_callables(self):
        return nh.trajectories.FlatReference.from_callables(
            [
                lambda t: (t, np.ones_like(t), np.zeros_like(t)),
                lambda t: (np.sin(t), np.cos(t), -np.sin(t)),
                lambda t: (np.ones_like(t), np.zeros_like(t), np.zeros_like(t)),
                lambda t: (np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)),
            ]
        )

    @cached_property
    def ltv(self):
        return nh.linearization.along_reference(
            self.unicycle, lambda t: np.array([t, 0.0, 0.0]), lambda t: np.array([1.0, 0.0])
        )

    @cached_property
    def condition(self):
        return nh.linearization.frozen_kalman_condition(self.unicycle)

    @cached_property
    def run(self):
        return nh.simulation.simulate(self.unicycle, [0.0, 0.0, 0.0], 1.0, [1.0, 0.5])

    @cached_property
    def approx(self):
        return nh.controllers.ApproximateLinearization()

    @cached_property
    def dynamic(self):
        return nh.controllers.DynamicExtension()

    @cached_property
    def stabilizer(self):
        return nh.controllers.PowerFormStabilizer(variant="corrected")

    @cached_property
    def compiled(self):
        a, b = sp.symbols("a b", real=True)
        return nh.numeric.compile_matrix(sp.Matrix([[a * b, sp.cos(a)]]), (a, b))

    @cached_property
    def x0(self):
        return np.array([1.0, np.pi, 2.0, 0.0, 3.0, 0.0])

    @cached_property
    def scenario_run(self):
        return nh.scenarios.scenario_a(t_final=2.0).run("chained")

    @cached_property
    def case_a(self):
        return nh.robustness.book_cases(["A"])["A"]

    @cached_property
    def case_a_start(self):
        return np.asarray(self.case_a.initial_state(), dtype=float)

    @cached_property
    def field(self):
        th = self.unicycle.states[2]
        return sp.Matrix([sp.cos(th), sp.sin(th), 0])


W = World()


@dataclass(frozen=True)
class Target:
    """One argument of one public function and the malformed values to try on it."""

    id: str
    argument: str
    bads: Callable[[], list[Bad]]
    call: Callable[[object], object]
    result_shape: tuple | None = None  # expected shape of a numeric result (None: not checked)
    slow: bool = False
    pending: bool = False  # a target still expected to fail: xfail(strict=False)


def _q(n, value=0.1):
    return np.full(n, value)


CAR_Q = np.array([0.0, 0.0, 0.3, 0.2])
AUV_Q = np.array([1.0, 2.0, 3.0, 0.3, -0.2, 0.4])
AUV_V = np.array([1.0, 0.1, -0.2, 0.3])


def _targets() -> list[Target]:
    t: list[Target] = []
    add = t.append
    # ---------------------------------------------------------------- system.py
    add(
        Target(
            "car.rhs.q", "q", lambda: _array_bads((4,), batch=True), lambda b: W.car.rhs(b, [1.0, 0.5]), (4,)
        )
    )
    add(Target("car.rhs.v", "v", lambda: _array_bads((2,), batch=True), lambda b: W.car.rhs(CAR_Q, b), (4,)))
    add(
        Target(
            "car.rhs.parameters",
            "parameters",
            lambda: _mapping_bads("l", positive=True),
            lambda b: W.car.rhs(CAR_Q, [1.0, 0.5], parameters=b),
            (4,),
        )
    )
    add(
        Target(
            "car.rhs.batch_q",
            "q",
            lambda: _array_bads((3, 4), batch=True),
            lambda b: W.car.rhs(b, [1.0, 0.5]),
            (3, 4),
        )
    )
    add(
        Target(
            "auv.G_numeric.q",
            "q",
            lambda: _array_bads((6,), batch=True),
            lambda b: W.auv.G_numeric(b),
            (6, 4),
        )
    )
    add(
        Target(
            "car.check_configuration.q",
            "q",
            lambda: _array_bads((4,), batch=True),
            W.car.check_configuration,
            (4,),
        )
    )
    add(
        Target(
            "car.check_configuration.parameters",
            "parameters",
            lambda: _mapping_bads("l", positive=True),
            lambda b: W.car.check_configuration(CAR_Q, parameters=b),
            (4,),
        )
    )
    add(
        Target(
            "car.linearize.q",
            "q",
            lambda: _array_bads((4,), batch=True),
            lambda b: W.car.linearize(b, [1.0, 0.0])[0],
        )
    )
    add(
        Target(
            "car.linearize.v",
            "v",
            lambda: _array_bads((2,), batch=True),
            lambda b: W.car.linearize(CAR_Q, b)[0],
            (4, 4),
        )
    )
    add(
        Target(
            "car.linearize.parameters",
            "parameters",
            lambda: _mapping_bads("l", positive=True),
            lambda b: W.car.linearize(CAR_Q, [1.0, 0.0], parameters=b)[0],
            (4, 4),
        )
    )
    add(
        Target(
            "unicycle.evaluate.q",
            "q",
            lambda: _array_bads((3,), batch=True),
            lambda b: W.unicycle.evaluate(W.field, b),
            (3, 1),
        )
    )
    add(
        Target(
            "unicycle.evaluate.expression",
            "expression",
            lambda: (
                [
                    *_symbolic_bads((3, 1), any_shape=True),
                    Bad(sp.Matrix([sp.Symbol("w"), 0, 0]), "unknown symbol"),
                ]
            ),
            lambda b: W.unicycle.evaluate(b, [0.0, 0.0, 0.0]),
        )
    )
    add(
        Target(
            "car.constraints_numeric.q",
            "q",
            lambda: _array_bads((4,), batch=True),
            lambda b: W.car.constraints_numeric(b),
            (2, 4),
        )
    )
    add(
        Target(
            "car.constraint_violation.v",
            "v",
            lambda: _array_bads((2,), batch=True),
            lambda b: W.car.constraint_violation(CAR_Q, b),
            (),
        )
    )
    add(
        Target(
            "car.sample_states.count",
            "count",
            lambda: _integer_bads(0),
            lambda b: W.car.sample_states(np.random.default_rng(0), b),
        )
    )
    add(
        Target(
            "car.sample_states.rng",
            "rng",
            lambda: [
                Bad(0, "an integer"),
                Bad(None, "None"),
                Bad("rng", "a string"),
                Bad(np.random, "a module"),
            ],
            lambda b: W.car.sample_states(b, 3),
        )
    )
    add(
        Target(
            "car.sample_states.margin",
            "margin",
            lambda: (
                [
                    *_scalar_bads(positive=False, allow_huge=False),
                    Bad(-1.0, "negative"),
                    Bad(10.0, "10", maybe=True),
                ]
            ),
            lambda b: W.car.sample_states(np.random.default_rng(0), 3, margin=b),
            (3, 4),
        )
    )
    add(
        Target(
            "car.field_function.index", "index", lambda: _integer_bads(0), lambda b: W.car.field_function(b)
        )
    )
    add(
        Target(
            "car.label.name",
            "name",
            lambda: [Bad("q", "unknown name"), Bad(None, "None"), Bad(3, "an integer")],
            lambda b: W.car.label(b),
        )
    )
    add(
        Target(
            "car.to_nlsys.parameters",
            "parameters",
            lambda: _mapping_bads("l", positive=True),
            lambda b: W.car.to_nlsys(parameters=b),
        )
    )

    X, Y, TH = sp.symbols("x y theta", real=True)

    def system(**kw):
        args = {"states": (X, Y, TH), "fields": [[sp.cos(TH), sp.sin(TH), 0], [0, 0, 1]], **kw}
        states = args.pop("states")
        fields = args.pop("fields")
        return nh.DriftlessSystem(states, fields, **args)

    add(
        Target(
            "DriftlessSystem.states",
            "states",
            lambda: [
                Bad(None, "None"),
                Bad("xyz", "a string"),
                Bad((X, Y, 3), "a number among them"),
                Bad((X, Y, X + Y), "an expression among them"),
                Bad(3, "a number"),
            ],
            lambda b: system(states=b),
        )
    )
    add(
        Target(
            "DriftlessSystem.fields",
            "fields",
            lambda: [
                Bad(None, "None"),
                Bad("g", "a string"),
                Bad([["a", 0, 0]], "a string entry"),
                Bad([[sp.zoo, 0, 0]], "zoo entry"),
                Bad([[sp.nan, 0, 0]], "nan entry"),
                Bad([[1 / sp.Integer(0), 0, 0]], "1/0 entry"),
                Bad([[float("nan"), 0, 0]], "float nan entry"),
                Bad([[1, 0, 0], None], "None field"),
                Bad(3, "a number"),
            ],
            lambda b: system(fields=b),
        )
    )
    L = sp.Symbol("l", positive=True)
    add(
        Target(
            "DriftlessSystem.parameters",
            "parameters",
            lambda: [
                Bad({L: 0.0}, "l=0 (declared positive)"),
                Bad({L: -1.0}, "l=-1"),
                Bad({L: NAN}, "nan"),
                Bad({L: "1"}, "string"),
                Bad({L: None}, "None"),
                Bad({L: 1j}, "complex"),
                Bad("l", "a string"),
                Bad([L], "a list"),
            ],
            lambda b: system(fields=[[sp.cos(TH), sp.sin(TH), 1 / L], [0, 0, 1]], parameters=b),
        )
    )
    add(
        Target(
            "DriftlessSystem.singular_tolerance",
            "singular_tolerance",
            _scalar_bads,
            lambda b: system(singular_tolerance=b).singular_tolerance,
            (),
        )
    )
    add(
        Target(
            "DriftlessSystem.state_ranges",
            "state_ranges",
            lambda: [
                Bad({"x": (1.0, -1.0)}, "reversed"),
                Bad({"x": (NAN, 1.0)}, "nan"),
                Bad({"x": (0.0, INF)}, "inf"),
                Bad({"x": "ab"}, "a string"),
                Bad({"x": (0.0,)}, "one bound"),
                Bad({"q": (0.0, 1.0)}, "unknown state"),
                Bad("x", "a string"),
            ],
            lambda b: system(state_ranges=b),
        )
    )
    add(
        Target(
            "DriftlessSystem.inputs",
            "inputs",
            lambda: [
                Bad("vw", "a string"),
                Bad(("v",), "too few"),
                Bad(("v", "v"), "repeated"),
                Bad(3, "a number"),
            ],
            lambda b: system(inputs=b),
        )
    )
    add(
        Target(
            "DriftlessSystem.units",
            "units",
            lambda: [Bad({"q": "m"}, "unknown name"), Bad({"x": 3}, "not a string"), Bad("m", "a string")],
            lambda b: system(units=b),
        )
    )
    add(
        Target(
            "DriftlessSystem.from_matrix.G",
            "G",
            lambda: [*_symbolic_bads((3, 2)), Bad([["a", 0], [0, 0], [0, 1]], "a string entry")],
            lambda b: nh.DriftlessSystem.from_matrix((X, Y, TH), b),
        )
    )
    # ---------------------------------------------------------------- constraints.py
    add(
        Target(
            "constraints.null_space_basis.C",
            "C",
            lambda: _symbolic_bads((1, 3), any_shape=True),
            lambda b: nh.constraints.null_space_basis(b),
        )
    )
    add(
        Target(
            "constraints.from_constraints.C",
            "C",
            lambda: _symbolic_bads((1, 3)),
            lambda b: nh.constraints.from_constraints(b, (X, Y, TH)),
        )
    )
    add(
        Target(
            "constraints.from_constraints.states",
            "states",
            lambda: [
                Bad("xyz", "a string"),
                Bad(None, "None"),
                Bad((X, Y), "too few"),
                Bad((X, Y, 3), "a number"),
            ],
            lambda b: nh.constraints.from_constraints(sp.Matrix([[sp.sin(TH), -sp.cos(TH), 0]]), b),
        )
    )
    add(
        Target(
            "constraints.input_change.G_to",
            "G_to",
            lambda: _symbolic_bads((3, 2)),
            lambda b: nh.constraints.input_change(W.unicycle.G, b),
        )
    )
    add(
        Target(
            "constraints.constraint_residual.G",
            "G",
            lambda: _symbolic_bads((3, 2)),
            lambda b: nh.constraints.constraint_residual(W.unicycle.constraints, b),
        )
    )
    # ---------------------------------------------------------------- lie.py
    g1 = sp.Matrix([sp.cos(TH), sp.sin(TH), 0])
    g2 = sp.Matrix([0, 0, 1])
    add(
        Target(
            "lie.bracket.states",
            "states",
            lambda: [
                Bad(sp.symbols("x y theta"), "symbols without the fields' assumptions"),
                Bad("x y theta", "one string"),
                Bad(None, "None"),
                Bad((X, Y), "too few"),
                Bad((X, X, TH), "repeated"),
                Bad((X, Y, 3), "a number"),
                Bad((X, Y, TH + 1), "an expression"),
                Bad(("x", "y", "1theta"), "not an identifier"),
            ],
            lambda b: lie_bracket(g1, g2, b),
        )
    )
    add(
        Target(
            "lie.bracket.f",
            "f",
            lambda: [*_symbolic_bads((3, 1)), Bad([["a"], [0], [0]], "a string entry")],
            lambda b: lie_bracket(b, g2, (X, Y, TH)),
        )
    )
    add(
        Target(
            "lie.bracket.simplify",
            "simplify",
            _bool_bads,
            lambda b: nh.lie.bracket(g1, g2, (X, Y, TH), simplify=b),
        )
    )
    add(Target("lie.ad.k", "k", lambda: _integer_bads(0), lambda b: nh.lie.ad(g1, g2, (X, Y, TH), b)))
    add(
        Target(
            "lie.lie_derivative.h",
            "h",
            lambda: [
                Bad(sp.Matrix([X, Y]), "a vector"),
                Bad("x*y", "a string"),
                Bad(None, "None"),
                Bad(sp.zoo * X, "zoo"),
                Bad([X, Y, TH], "a list"),
            ],
            lambda b: nh.lie.lie_derivative(b, g1, (X, Y, TH)),
        )
    )
    add(
        Target(
            "lie.lie_derivative.order",
            "order",
            lambda: _integer_bads(0),
            lambda b: nh.lie.lie_derivative(X * Y, g1, (X, Y, TH), order=b),
        )
    )
    add(
        Target(
            "lie.lie_derivative.states",
            "states",
            lambda: [Bad(sp.symbols("x y theta"), "symbols without assumptions"), Bad("xyz", "a string")],
            lambda b: nh.lie.lie_derivative(X * Y, g1, b),
        )
    )
    # ---------------------------------------------------------------- controllability.py
    add(
        Target(
            "controllability.accessibility.system",
            "system",
            lambda: [Bad("car", "a string"), Bad(None, "None"), Bad(W.T, "a transform")],
            lambda b: nh.controllability.accessibility(b),
        )
    )
    add(
        Target(
            "controllability.accessibility.max_length",
            "max_length",
            lambda: _integer_bads(1, optional=True),
            lambda b: nh.controllability.accessibility(W.unicycle, max_length=b),
        )
    )
    add(
        Target(
            "controllability.rank_at.q",
            "q",
            lambda: _array_bads((4,)),
            lambda b: nh.controllability.rank_at(W.car, b),
            (),
        )
    )
    add(
        Target(
            "controllability.rank_at.tol",
            "tol",
            lambda: _scalar_bads(optional=True),
            lambda b: nh.controllability.rank_at(W.car, CAR_Q, tol=b),
            (),
        )
    )
    add(
        Target(
            "controllability.rank_at.parameters",
            "parameters",
            lambda: _mapping_bads("l", positive=True),
            lambda b: nh.controllability.rank_at(W.car, CAR_Q, parameters=b),
            (),
        )
    )
    add(
        Target(
            "controllability.nilpotency.max_length",
            "max_length",
            lambda: _integer_bads(1),
            lambda b: nh.controllability.nilpotency(W.unicycle, max_length=b),
        )
    )
    add(
        Target(
            "controllability.kalman_rank.A",
            "A",
            lambda: _array_bads((3, 3)),
            lambda b: nh.controllability.kalman_rank(b, np.eye(3)[:, :2]),
            (),
        )
    )
    add(
        Target(
            "controllability.kalman_rank.B",
            "B",
            lambda: [b for b in _array_bads((3, 2)) if "last axis" not in b.label],
            lambda b: nh.controllability.kalman_rank(np.zeros((3, 3)), b),
            (),
        )
    )
    add(
        Target(
            "controllability.kalman_rank.tol",
            "tol",
            lambda: _scalar_bads(optional=True),
            lambda b: nh.controllability.kalman_rank(np.zeros((3, 3)), np.eye(3)[:, :2], tol=b),
            (),
        )
    )
    add(
        Target(
            "controllability.kalman_matrix_numeric.A",
            "A",
            lambda: _array_bads((2, 2)),
            lambda b: nh.controllability.kalman_matrix_numeric(b, [[0.0], [1.0]]),
            (2, 2),
        )
    )
    double = lambda t: np.array([[0.0, 1.0], [0.0, 0.0]])  # noqa: E731
    column = lambda t: np.array([[0.0], [1.0]])  # noqa: E731
    add(
        Target(
            "controllability.ltv_gramian.A",
            "A",
            lambda: _callable_bads((2, 2)),
            lambda b: nh.controllability.ltv_gramian(b, column, 0.0, 1.0),
            (2, 2),
        )
    )
    add(
        Target(
            "controllability.ltv_gramian.B",
            "B",
            lambda: _callable_bads((2, 1)),
            lambda b: nh.controllability.ltv_gramian(double, b, 0.0, 1.0),
            (2, 2),
        )
    )
    add(
        Target(
            "controllability.ltv_gramian.t1",
            "t1",
            lambda: (
                [
                    *_scalar_bads(positive=False, allow_huge=False),
                    Bad(0.0, "equal to t0"),
                    Bad(-1.0, "before t0"),
                ]
            ),
            lambda b: nh.controllability.ltv_gramian(double, column, 0.0, b),
            (2, 2),
        )
    )
    add(
        Target(
            "controllability.ltv_gramian.rtol",
            "rtol",
            _scalar_bads,
            lambda b: nh.controllability.ltv_gramian(double, column, 0.0, 1.0, rtol=b),
            (2, 2),
        )
    )
    # ---------------------------------------------------------------- linearization.py
    add(
        Target(
            "linearization.kalman_matrix.blocks",
            "blocks",
            lambda: _integer_bads(1, optional=True),
            lambda b: nh.linearization.kalman_matrix(sp.Matrix([[0, 1], [0, 0]]), sp.Matrix([0, 1]), b),
        )
    )
    add(
        Target(
            "linearization.kalman_matrix.A",
            "A",
            lambda: _symbolic_bads((2, 2)),
            lambda b: nh.linearization.kalman_matrix(b, sp.Matrix([0, 1])),
        )
    )
    add(
        Target(
            "linearization.silverman_matrix.blocks",
            "blocks",
            lambda: _integer_bads(1),
            lambda b: nh.linearization.silverman_matrix(W.unicycle, b),
        )
    )
    add(
        Target(
            "linearization.frozen_kalman_condition.fixed",
            "fixed",
            lambda: _mapping_bads("v_d1"),
            lambda b: nh.linearization.frozen_kalman_condition(W.unicycle, fixed=b),
        )
    )
    add(
        Target(
            "linearization.frozen_kalman_condition.samples",
            "samples",
            lambda: _integer_bads(1),
            lambda b: nh.linearization.frozen_kalman_condition(W.unicycle, samples=b),
        )
    )
    add(
        Target(
            "linearization.RankCondition.holds.q",
            "q",
            lambda: _array_bads((3,)),
            lambda b: W.condition.holds(b, [1.0, 0.0]),
        )
    )
    add(
        Target(
            "linearization.RankCondition.holds.tol",
            "tol",
            _scalar_bads,
            lambda b: W.condition.holds([0.0, 0.0, 0.0], [1.0, 0.0], tol=b),
        )
    )
    add(
        Target(
            "linearization.along_reference.q_ref",
            "q_ref",
            lambda: _callable_bads((3,)),
            lambda b: nh.linearization.along_reference(W.unicycle, b, lambda t: np.array([1.0, 0.0])).A(0.5),
            (3, 3),
        )
    )
    add(
        Target(
            "linearization.along_reference.v_ref",
            "v_ref",
            lambda: _callable_bads((2,)),
            lambda b: nh.linearization.along_reference(W.unicycle, lambda t: np.array([t, 0.0, 0.0]), b).B(
                0.5
            ),
            (3, 2),
        )
    )
    add(
        Target(
            "linearization.along_reference.parameters",
            "parameters",
            lambda: _mapping_bads("l", positive=True),
            lambda b: nh.linearization.along_reference(
                W.car, lambda t: CAR_Q, lambda t: np.array([1.0, 0.0]), parameters=b
            ).A(0.0),
            (4, 4),
        )
    )
    add(Target("linearization.LTVLinearization.A.t", "t", _scalar_bads_time, lambda b: W.ltv.A(b), (3, 3)))
    add(
        Target(
            "linearization.LTVLinearization.frozen_kalman_ranks.times",
            "times",
            lambda: [*_time_grid_bads(1.0)[:2], Bad("abc", "a string"), Bad(None, "None")],
            lambda b: W.ltv.frozen_kalman_ranks(b),
        )
    )
    add(
        Target(
            "linearization.LTVLinearization.sliding_gramian_eigenvalues.window",
            "window",
            _scalar_bads,
            lambda b: W.ltv.sliding_gramian_eigenvalues([0.0], b, max_evaluations=2000),
            (1, 3),
        )
    )
    add(
        Target(
            "linearization.reference_from_simulation.result",
            "result",
            lambda: [Bad(None, "None"), Bad("run", "a string"), Bad(3.0, "a number")],
            lambda b: nh.linearization.reference_from_simulation(b),
        )
    )
    add(
        Target(
            "linearization.reference_from_simulation.q_ref.t",
            "t",
            _scalar_bads_time,
            lambda b: nh.linearization.reference_from_simulation(W.run)[0](b),
            (3,),
        )
    )
    # ---------------------------------------------------------------- models
    add(
        Target(
            "models.kinematic_car.wheelbase",
            "wheelbase",
            _scalar_bads,
            lambda b: nh.models.kinematic_car(wheelbase=b).parameters,
        )
    )
    add(
        Target(
            "models.skew.w",
            "w",
            lambda: [
                Bad([1, 2], "two entries"),
                Bad("abc", "a string"),
                Bad(None, "None"),
                Bad(3.0, "a number"),
            ],
            lambda b: nh.models.skew(b),
        )
    )
    add(
        Target(
            "models.vee.S",
            "S",
            lambda: _symbolic_bads((3, 3)),
            lambda b: nh.models.vee(b),
        )
    )
    # ---------------------------------------------------------------- forms
    add(
        Target(
            "forms.chained_form.chain_lengths",
            "chain_lengths",
            lambda: [
                Bad((), "empty"),
                Bad((2, 0), "a zero"),
                Bad((2.0,), "a float"),
                Bad("21", "a string"),
                Bad(3, "an integer"),
                Bad((2, -1), "negative"),
                Bad((True,), "a bool"),
                Bad(None, "None"),
                Bad((2, None), "None inside"),
                Bad((10**7,), "ten million states"),
            ],
            lambda b: nh.forms.chained_form(b),
        )
    )
    add(
        Target(
            "forms.auv_chained.tolerance",
            "tolerance",
            lambda: [b for b in _scalar_bads() if not b.maybe],
            lambda b: nh.forms.AUVChainedTransform(tolerance=b),
        )
    )
    for method in ("to_chained", "jacobian_at", "domain_margins", "check_domain", "in_domain"):
        shape = {"to_chained": (6,), "jacobian_at": (6, 6), "domain_margins": (3,), "check_domain": (6,)}
        add(
            Target(
                f"forms.AUVChainedTransform.{method}.q",
                "q",
                lambda: _array_bads((6,), base=AUV_Q),
                lambda b, m=method: getattr(W.T, m)(b),
                shape.get(method),
            )
        )
    add(
        Target(
            "forms.AUVChainedTransform.from_chained.x",
            "x",
            lambda: _array_bads((6,)),
            lambda b: W.T.from_chained(b),
            (6,),
        )
    )
    add(
        Target(
            "forms.AUVChainedTransform.from_chained.wrap",
            "wrap",
            _bool_bads,
            lambda b: W.T.from_chained(np.zeros(6), wrap=b),
            (6,),
        )
    )
    add(
        Target(
            "forms.AUVChainedTransform.inputs_to_chained.v",
            "v",
            lambda: _array_bads((4,), base=AUV_V),
            lambda b: W.T.inputs_to_chained(AUV_Q, b),
            (4,),
        )
    )
    add(
        Target(
            "forms.AUVChainedTransform.inputs_from_chained.u",
            "u",
            lambda: _array_bads((4,)),
            lambda b: W.T.inputs_from_chained(AUV_Q, b),
            (4,),
        )
    )
    add(
        Target(
            "forms.power_coefficients.k",
            "k",
            lambda: [*_integer_bads(1), Bad(10**9, "a billion")],
            lambda b: nh.forms.power_coefficients(b),
        )
    )
    add(
        Target(
            "forms.ChainedToPower.to_power.x", "x", lambda: _array_bads((6,)), lambda b: W.P.to_power(b), (6,)
        )
    )
    add(
        Target(
            "forms.ChainedToPower.from_power.p",
            "p",
            lambda: _array_bads((6,)),
            lambda b: W.P.from_power(b),
            (6,),
        )
    )
    add(
        Target(
            "forms.ChainedToPower.inputs_to_power.u",
            "u",
            lambda: _array_bads((4,)),
            lambda b: W.P.inputs_to_power(np.zeros(6), b),
            (4,),
        )
    )
    add(
        Target(
            "forms.AUVPowerTransform.to_power.q",
            "q",
            lambda: _array_bads((6,), base=AUV_Q),
            lambda b: W.AP.to_power(b),
            (6,),
        )
    )
    add(
        Target(
            "forms.AUVPowerTransform.from_power.p",
            "p",
            lambda: _array_bads((6,)),
            lambda b: W.AP.from_power(b),
            (6,),
        )
    )
    # ---------------------------------------------------------------- trajectories.py
    T_ = nh.trajectories.TIME
    add(
        Target(
            "trajectories.FlatReference.x3",
            "x3",
            lambda: [
                Bad("sin(t)", "a string"),
                Bad(None, "None"),
                Bad(sp.zoo * T_, "zoo"),
                Bad(sp.Matrix([T_, T_]), "a vector"),
                Bad(sp.sin(sp.Symbol("t")), "t without real=True"),
                Bad(lambda t: t, "a function"),
            ],
            lambda b: nh.trajectories.FlatReference(T_, b, sp.Integer(1), sp.Integer(0)).signals(0.5),
            (22,),
        )
    )
    add(
        Target(
            "trajectories.FlatReference.parameters",
            "parameters",
            lambda: [
                Bad({sp.Symbol("a"): NAN}, "nan"),
                Bad({sp.Symbol("a"): "1"}, "string"),
                Bad({sp.Symbol("a"): INF}, "inf"),
                Bad("a", "a string"),
            ],
            lambda b: nh.trajectories.FlatReference(
                T_, sp.Symbol("a") * sp.sin(T_), sp.Integer(1), sp.Integer(0), parameters=b
            ).signals(0.5),
            (22,),
        )
    )
    add(
        Target(
            "trajectories.FlatReference.from_callables.outputs",
            "outputs",
            lambda: [
                Bad([lambda t: (t, np.ones_like(t))] * 4, "two derivatives only"),
                Bad([lambda t: (t, np.ones_like(t), np.zeros_like(t), t)] * 4, "four values"),
                Bad([lambda t: t] * 4, "a bare value"),
                Bad([lambda t: (t * np.nan, t, t)] * 4, "nan values"),
                Bad([lambda t: (t, t, "x")] * 4, "a string"),
                Bad([lambda t: (t, t, t)] * 3, "three callables"),
                Bad("abcd", "a string"),
                Bad(None, "None"),
                Bad([1, 2, 3, 4], "numbers"),
            ],
            lambda b: nh.trajectories.FlatReference.from_callables(b).signals(np.array([0.5, 1.0])),
            (2, 22),
        )
    )
    add(
        Target(
            "trajectories.FlatReference.signals.t",
            "t",
            _times_bads,
            lambda b: W.ref.signals(b),
        )
    )
    add(
        Target(
            "trajectories.FlatReference.signals.t(callables)",
            "t",
            _times_bads,
            lambda b: W.ref_callables.signals(b),
        )
    )
    add(
        Target(
            "trajectories.FlatReference.signals.parameters",
            "parameters",
            lambda: _mapping_bads("a") + _mapping_bads("omega")[:3],
            lambda b: W.ref.signals(0.5, parameters=b),
            (22,),
        )
    )
    add(
        Target(
            "trajectories.FlatReference.signal_function.parameters",
            "parameters",
            lambda: _mapping_bads("a"),
            lambda b: W.ref.signal_function(b)(0.5),
            (22,),
        )
    )
    add(
        Target(
            "trajectories.FlatReference.original_states.t",
            "t",
            _times_bads,
            lambda b: W.ref.original_states(b),
        )
    )
    add(
        Target(
            "trajectories.FlatReference.check_horizon.t_final",
            "t_final",
            _scalar_bads,
            lambda b: W.ref.check_horizon(b),
        )
    )
    add(
        Target(
            "trajectories.FlatReference.check_horizon.samples",
            "samples",
            lambda: [*_integer_bads(2), Bad(10**9, "a billion")],
            lambda b: W.ref.check_horizon(1.0, samples=b),
        )
    )
    add(
        Target(
            "trajectories.FlatReference.check_horizon.parameters",
            "parameters",
            lambda: _mapping_bads("a"),
            lambda b: W.ref.check_horizon(1.0, parameters=b),
        )
    )
    add(
        Target(
            "trajectories.sinusoid.a",
            "a",
            lambda: _scalar_bads(positive=False),
            lambda b: nh.trajectories.sinusoid(a=b).signals(0.5),
            (22,),
        )
    )
    # ---------------------------------------------------------------- controllers
    add(
        Target(
            "controllers.ApproximateLinearization.poles",
            "poles",
            lambda: [
                Bad([-1e300] * 6, "-1e300"),
                Bad([-1e200] * 6, "-1e200"),
                Bad([NAN] * 6, "nan"),
                Bad([-2.0] * 5, "five"),
                Bad([-2.0] * 5 + [1.0], "an unstable pole"),
                Bad([-2.0] * 5 + [0.0], "a pole at 0"),
                Bad(["a"] * 6, "strings"),
                Bad("-2", "a string"),
                Bad([-2.0] * 4 + [-1 + 1j, -2.0], "complex without conjugate"),
                Bad([-1e-300] * 6, "-1e-300", maybe=True),
                Bad([-1e100] * 6, "-1e100", maybe=True),
            ],
            lambda b: nh.controllers.ApproximateLinearization(poles=b).gains,
            (6,),
        )
    )
    add(
        Target(
            "controllers.ApproximateLinearization.gains",
            "gains",
            lambda: [
                Bad([NAN] * 6, "nan"),
                Bad([INF] * 6, "inf"),
                Bad([1.0] * 5, "five"),
                Bad([-1.0] * 6, "negative"),
                Bad(["1"] * 6, "strings"),
                Bad([1j] * 6, "complex"),
                Bad([1e300] * 6, "1e300", maybe=True),
            ],
            lambda b: nh.controllers.ApproximateLinearization(gains=b).poles,
            (6,),
        )
    )
    add(
        Target(
            "controllers.DynamicExtension.poles",
            "poles",
            lambda: [
                Bad([-1e300] * 8, "-1e300"),
                Bad([NAN] * 8, "nan"),
                Bad([-2.0] * 7, "seven"),
                Bad([-2.0] * 7 + [1.0], "an unstable pole"),
                Bad(["a"] * 8, "strings"),
            ],
            lambda b: nh.controllers.DynamicExtension(poles=b).kp,
            (4,),
        )
    )
    add(
        Target(
            "controllers.ApproximateLinearization.characteristic_polynomial.s",
            "s",
            lambda: [Bad("s", "a string"), Bad(3.0, "a number"), Bad(sp.Symbol("a") + 1, "an expression")],
            lambda b: nh.controllers.ApproximateLinearization.characteristic_polynomial(b),
        )
    )
    add(
        Target(
            "controllers.PowerFormStabilizer.c1",
            "c1",
            lambda: [b for b in _scalar_bads() if not b.maybe],
            lambda b: nh.controllers.PowerFormStabilizer(c1=b),
        )
    )
    add(
        Target(
            "controllers.PowerFormStabilizer.variant",
            "variant",
            lambda: [
                Bad("Seed", "capitalised"),
                Bad(None, "None"),
                Bad(["seed"], "a list"),
                Bad(1, "a number"),
            ],
            lambda b: nh.controllers.PowerFormStabilizer(variant=b),
        )
    )
    add(
        Target(
            "controllers.PowerFormStabilizer.saturation",
            "saturation",
            lambda: [Bad(0.26, "a number"), Bad("sat", "a string"), Bad({"rho": 0.26}, "a dict")],
            lambda b: nh.controllers.PowerFormStabilizer(saturation=b),
        )
    )
    for gain in ("k", "a", "c1", "c2", "omega"):
        add(
            Target(
                f"controllers.HomogeneousStabilizer.{gain}",
                gain,
                lambda: [b for b in _scalar_bads() if not b.maybe],
                lambda b, gain=gain: nh.controllers.HomogeneousStabilizer(**{gain: b}),
            )
        )
    add(
        Target(
            "controllers.SigmaProcessStabilizer.poles",
            "poles",
            lambda: [
                Bad((1.0, -2.0), "an unstable pole"),
                Bad((-1 + 1j, -2.0), "a complex pole without its conjugate"),
                Bad((-1.0,), "one pole"),
                Bad(("a", "b"), "strings"),
                Bad(None, "None"),
                Bad((NAN, -1.0), "nan"),
                Bad((-1e300, -1e300), "-1e300: nan gains"),
                Bad((-1e160, -1e160), "-1e160: nan gains"),
            ],
            lambda b: nh.controllers.SigmaProcessStabilizer(poles=b),
        )
    )
    add(
        Target(
            "controllers.SigmaProcessStabilizer.k",
            "k",
            lambda: [b for b in _scalar_bads() if not b.maybe],
            lambda b: nh.controllers.SigmaProcessStabilizer(k=b),
        )
    )
    add(
        Target(
            "controllers.Dilation.weights",
            "weights",
            lambda: [
                Bad((1, 0), "a zero weight"),
                Bad((1, 1.5), "a fraction"),
                Bad((), "empty"),
                Bad(3, "a number"),
            ],
            lambda b: nh.controllers.Dilation(b),
        )
    )
    add(
        Target(
            "controllers.Dilation.scale",
            "scale",
            lambda: [b for b in _scalar_bads() if not b.maybe],
            lambda b: nh.controllers.homogeneous.POWER_DILATION(np.ones(6), b),
        )
    )
    add(
        Target(
            "controllers.HomogeneousNorm.states",
            "states",
            lambda: [
                Bad(np.ones(5), "5 entries"),
                Bad([NAN] * 6, "nan"),
                Bad("s", "a string"),
                Bad(None, "None"),
            ],
            lambda b: nh.controllers.homogeneous.POWER_NORM(b),
        )
    )
    for field_name in ("rho", "z1", "z2", "eps"):
        add(
            Target(
                f"controllers.Saturation.{field_name}",
                field_name,
                lambda: [b for b in _scalar_bads() if not b.maybe],
                lambda b, f=field_name: nh.controllers.Saturation(**{f: b}),
            )
        )
    add(
        Target(
            "controllers.smooth_saturation.s",
            "s",
            lambda: [b for b in _times_bads() if b.label != "a symbol"],  # a symbol: the sympy form
            lambda b: nh.controllers.smooth_saturation(b, 0.001, 0.5),
            (2,),
        )
    )
    add(
        Target(
            "controllers.smooth_saturation.delta",
            "delta",
            lambda: [b for b in _scalar_bads() if not b.maybe] + [Bad(0.0005, "below eps")],
            lambda b: nh.controllers.smooth_saturation(np.array([0.1]), 0.001, b),
            (1,),
        )
    )
    add(
        Target(
            "controllers.chain_gains_from_poles.poles",
            "poles",
            lambda: [
                Bad([-1e300, -1e300], "-1e300"),
                Bad([NAN, -1.0], "nan"),
                Bad(["a", "b"], "strings"),
                Bad(None, "None"),
                Bad([-1.0], "one"),
            ],
            lambda b: nh.controllers.base.chain_gains_from_poles(b, integrators=2),
            (2,),
        )
    )
    add(
        Target(
            "controllers.chain_gains_from_poles.integrators",
            "integrators",
            lambda: _integer_bads(1),
            lambda b: nh.controllers.base.chain_gains_from_poles([-1.0], integrators=b),
        )
    )
    # ---------------------------------------------------------------- symbolic.py, numeric.py
    for fname in ("trig_reduce", "is_zero", "to_sin_cos"):
        add(
            Target(
                f"symbolic.{fname}.expr",
                "expr",
                lambda: [
                    Bad("sin(x)**2", "a string"),
                    Bad(None, "None"),
                    Bad(sp.zoo, "zoo"),
                    Bad(sp.nan, "nan"),
                    Bad([1, 2], "a list"),
                    Bad(lambda x: x, "a function"),
                ],
                lambda b, f=fname: getattr(nh.symbolic, f)(b),
            )
        )
    add(
        Target(
            "symbolic.denominator_factors.matrix",
            "matrix",
            lambda: _symbolic_bads((2, 1), any_shape=True),
            lambda b: nh.symbolic.denominator_factors(b),
        )
    )
    add(
        Target(
            "numeric.CompiledMatrix.values",
            "values",
            lambda: [
                b
                for b in _array_bads((2,), batch=True)
                if "inf" not in b.label and "nan" not in b.label and "1e308" not in b.label
            ],
            lambda b: W.compiled(b),
            (1, 2),
        )
    )
    add(
        Target(
            "numeric.compile_matrix.symbols",
            "symbols",
            lambda: [Bad("ab", "a string"), Bad((sp.Symbol("a"), 3), "a number"), Bad(None, "None")],
            lambda b: nh.numeric.compile_matrix(sp.Matrix([[1]]), b),
        )
    )
    # ---------------------------------------------------------------- simulation (lead's core)
    sim = nh.simulation
    add(
        Target(
            "simulation.simulate.initial_state",
            "initial_state",
            lambda: _array_bads((3,)),
            lambda b: sim.simulate(W.unicycle, b, 1.0, [1.0, 0.5]).states[-1],
            (3,),
            slow=True,
        )
    )
    add(
        Target(
            "simulation.simulate.t_final",
            "t_final",
            lambda: [b for b in _scalar_bads() if not b.maybe],
            lambda b: sim.simulate(W.unicycle, [0.0, 0.0, 0.0], b, [1.0, 0.5]).states[-1],
            (3,),
            slow=True,
        )
    )
    add(
        Target(
            "simulation.simulate.inputs",
            "inputs",
            lambda: _array_bads((2,), huge=False) + _input_law_bads(2),
            lambda b: sim.simulate(W.unicycle, [0.0, 0.0, 0.0], 1.0, b).states[-1],
            (3,),
            slow=True,
        )
    )
    add(
        Target(
            "simulation.simulate.timepts",
            "timepts",
            lambda: _time_grid_bads(1.0),
            lambda b: sim.simulate(W.unicycle, [0.0, 0.0, 0.0], 1.0, [1.0, 0.5], timepts=b).states[-1],
            (3,),
            slow=True,
        )
    )
    for option in ("rtol", "atol", "event_margin"):
        add(
            Target(
                f"simulation.simulate.{option}",
                option,
                lambda: [b for b in _scalar_bads() if not b.maybe],
                lambda b, o=option: sim.simulate(W.car, CAR_Q, 1.0, [1.0, 0.5], **{o: b}).states[-1],
                (4,),
                slow=True,
            )
        )
    add(
        Target(
            "simulation.simulate.parameters",
            "parameters",
            lambda: _mapping_bads("l", positive=True),
            lambda b: sim.simulate(W.car, CAR_Q, 1.0, [1.0, 0.5], parameters=b).states[-1],
            (4,),
            slow=True,
        )
    )
    add(
        Target(
            "simulation.flow.duration",
            "duration",
            lambda: [b for b in _scalar_bads(positive=False) if not b.maybe],
            lambda b: sim.flow(W.unicycle, [0.0, 0.0, 0.0], [1.0, 0.0], b),
            (3,),
            slow=True,
        )
    )
    add(
        Target(
            "simulation.bracket_motion.eps",
            "eps",
            lambda: [b for b in _scalar_bads(positive=False) if not b.maybe],
            lambda b: sim.bracket_motion(W.unicycle, 0, 1, b, [0.0, 0.0, 0.0]),
            (3,),
            slow=True,
        )
    )
    cl = nh.closed_loop
    add(
        Target(
            "closed_loop.simulate_closed_loop.initial_state",
            "initial_state",
            lambda: _array_bads((6,), base=[1.0, np.pi, 2.0, 0.0, 3.0, 0.0]),
            lambda b: cl.simulate_closed_loop(W.approx, "chained", b, 2.0, reference=W.ref).states[-1],
            (6,),
            slow=True,
        )
    )
    add(
        Target(
            "closed_loop.simulate_closed_loop.reference_parameters",
            "reference_parameters",
            lambda: _mapping_bads("a"),
            lambda b: cl.simulate_closed_loop(
                W.approx, "chained", W.x0, 2.0, reference=W.ref, reference_parameters=b
            ).states[-1],
            (6,),
            slow=True,
        )
    )
    add(
        Target(
            "closed_loop.simulate_closed_loop.t_final",
            "t_final",
            lambda: [b for b in _scalar_bads() if not b.maybe],
            lambda b: cl.simulate_closed_loop(W.approx, "chained", W.x0, b, reference=W.ref).states[-1],
            (6,),
            slow=True,
        )
    )
    add(
        Target(
            "closed_loop.simulate_closed_loop.timepts",
            "timepts",
            lambda: _time_grid_bads(2.0),
            lambda b: cl.simulate_closed_loop(
                W.approx, "chained", W.x0, 2.0, reference=W.ref, timepts=b
            ).states[-1],
            (6,),
            slow=True,
        )
    )
    for option in ("rtol", "atol", "event_margin", "divergence_bound"):
        add(
            Target(
                f"closed_loop.simulate_closed_loop.{option}",
                option,
                lambda: [b for b in _scalar_bads() if not b.maybe],
                lambda b, o=option: cl.simulate_closed_loop(
                    W.approx, "chained", W.x0, 2.0, reference=W.ref, **{o: b}
                ).states[-1],
                (6,),
                slow=True,
            )
        )
    add(
        Target(
            "closed_loop.simulate_closed_loop.plant",
            "plant",
            lambda: [
                Bad("Chained", "capitalised"),
                Bad(None, "None"),
                Bad(["chained"], "a list"),
                Bad(0, "a number"),
            ],
            lambda b: cl.simulate_closed_loop(W.approx, b, W.x0, 2.0, reference=W.ref).states[-1],
            (6,),
            slow=True,
        )
    )
    add(
        Target(
            "closed_loop.simulate_closed_loop.controller",
            "controller",
            lambda: [Bad("approx", "a string"), Bad(None, "None"), Bad(W.ref, "a reference")],
            lambda b: cl.simulate_closed_loop(b, "chained", W.x0, 2.0, reference=W.ref).states[-1],
            (6,),
            slow=True,
        )
    )
    add(
        Target(
            "closed_loop.simulate_closed_loop.reference",
            "reference",
            lambda: [Bad("sinusoid", "a string"), Bad(W.approx, "a controller"), Bad(3.0, "a number")],
            lambda b: cl.simulate_closed_loop(W.approx, "chained", W.x0, 2.0, reference=b).states[-1],
            (6,),
            slow=True,
        )
    )
    add(
        Target(
            "closed_loop.simulate_closed_loop.initial_compensator",
            "initial_compensator",
            lambda: _array_bads((2,), base=[1.0, 0.0]),
            lambda b: cl.simulate_closed_loop(
                W.dynamic, "chained", W.x0, 2.0, reference=W.ref, initial_compensator=b
            ).states[-1],
            (8,),
            slow=True,
        )
    )
    add(
        Target(
            "closed_loop.simulate_batch.initial_states",
            "initial_states",
            lambda: _array_bads((2, 6), base=[W.x0, W.x0]),
            lambda b: cl.simulate_batch(W.approx, "chained", b, 2.0, reference=W.ref).states[:, -1],
            (2, 6),
            slow=True,
        )
    )
    add(
        Target(
            "closed_loop.simulate_batch.reference_parameters",
            "reference_parameters",
            lambda: _mapping_bads("a"),
            lambda b: cl.simulate_batch(
                W.approx, "chained", W.x0[None], 2.0, reference=W.ref, reference_parameters=b
            ).states[:, -1],
            (1, 6),
            slow=True,
        )
    )
    add(
        Target(
            "closed_loop.simulate_batch.timepts",
            "timepts",
            lambda: _time_grid_bads(2.0),
            lambda b: cl.simulate_batch(
                W.approx, "chained", W.x0[None], 2.0, reference=W.ref, timepts=b
            ).states[:, -1],
            (1, 6),
            slow=True,
        )
    )
    add(
        Target(
            "closed_loop.simulate_closed_loop.controller_gains",
            "poles",
            lambda: [Bad([-1e300] * 6, "-1e300 poles"), Bad([-1e200] * 6, "-1e200 poles")],
            lambda b: cl.simulate_closed_loop(
                nh.controllers.ApproximateLinearization(poles=b), "chained", W.x0, 2.0, reference=W.ref
            ).states[-1],
            (6,),
            slow=True,
        )
    )
    _robustness_targets(add)
    _analysis_targets(add)
    _book_targets(add)
    return t


# ----------------------------------------------------------------------------- robustness, analysis, planning
def _choice_bads(*extra: Bad) -> list[Bad]:
    return [
        Bad("no such choice", "unknown name"),
        Bad(None, "None"),
        Bad(3, "an integer"),
        Bad(["x"], "a list"),
        *extra,
    ]


def _metric_grid_bads() -> list[Bad]:
    """Sample times of a metric: any finite increasing grid (negative times too), at least two of them."""
    return [b for b in _time_grid_bads(10.0) if b.label not in ("beyond the horizon", "negative time")] + [
        Bad(np.array([1.0]), "one time")
    ]


METRIC_T = np.linspace(0.0, 10.0, 11)
METRIC_E = np.exp(-METRIC_T)[None, :]
METRIC_W = np.ones((1, 10, 4))


def _robustness_targets(add) -> None:
    R = nh.robustness
    M = importlib.import_module("nonholonomic.robustness.metrics")
    e_bads = [b for b in _array_bads((1, 11), huge=False) if b.label != "inf entry"]  # +inf: a stopped run
    e_bads += [Bad(-METRIC_E, "negative norms")]
    w_bads = [b for b in _array_bads((1, 10, 4), huge=False) if not b.label.startswith("last axis")]
    for name in ("ultimate_bound", "decay_rate", "integral_square_error"):
        f = getattr(M, name)
        add(Target(f"robustness.{name}.t", "t", _metric_grid_bads, lambda b, f=f: f(b, METRIC_E), (1,)))
        add(Target(f"robustness.{name}.e", "e", lambda: e_bads, lambda b, f=f: f(METRIC_T, b), (1,)))
    for name in ("ultimate_bound", "decay_rate"):
        f = getattr(M, name)
        add(
            Target(
                f"robustness.{name}.tail",
                "tail",
                lambda: [*_scalar_bads(), Bad(1.5, "above 1")],
                lambda b, f=f: f(METRIC_T, METRIC_E, b),
                (1,),
            )
        )
    add(
        Target(
            "robustness.time_to_epsilon.eps",
            "eps",
            lambda: [b for b in _scalar_bads() if not b.maybe],
            lambda b: M.time_to_epsilon(METRIC_T, METRIC_E, b),
            (1,),
        )
    )
    for name in ("peak_input", "rms_input", "total_variation"):
        f = getattr(M, name)
        add(Target(f"robustness.{name}.w", "w", lambda: w_bads, lambda b, f=f: f(b), (1,)))
    add(
        Target(
            "robustness.metrics.w",
            "w",
            lambda: [
                Bad(np.ones((2, 10, 4)), "two rows for one run"),
                Bad(np.ones((1, 11, 4)), "one input too many"),
            ],
            lambda b: M.metrics(METRIC_T, METRIC_E, b, eps=0.1),
        )
    )
    add(
        Target(
            "robustness.metrics.eps",
            "eps",
            lambda: [b for b in _scalar_bads() if not b.maybe],
            lambda b: M.metrics(METRIC_T, METRIC_E, METRIC_W, eps=b),
        )
    )
    # Perturbation: every field
    numbers = [
        Bad(NAN, "nan"),
        Bad("1", "string '1'"),
        Bad(None, "None"),
        Bad(1j, "complex"),
        Bad({}, "dict"),
    ]
    negative = [Bad(-1.0, "negative"), Bad(-INF, "-inf")]
    fields = {
        "noise": numbers + negative + [Bad(INF, "inf"), Bad([[0.1]], "nested list")],
        "saturation": numbers + negative + [Bad(0.0, "zero"), Bad([1.0, 2.0], "two of four")],
        "gain": [
            *numbers,
            Bad(INF, "inf"),
            Bad(0.0, "zero"),
            Bad(-1.0, "negative"),
            Bad([1.0, 2.0], "two of four"),
        ],
        "gain_spread": numbers + negative + [Bad(INF, "inf"), Bad(0.9, "above 0.5")],
        "period": numbers + negative + [Bad(0.0, "zero"), Bad(INF, "inf")],
        "delay": [*numbers, Bad(-1, "negative"), Bad(1.5, "a fraction"), Bad(INF, "inf")],
        "current": [
            Bad((NAN, 0.0, 0.0), "nan"),
            Bad((1.0,), "one of three"),
            Bad("abc", "string"),
            Bad(None, "None"),
            Bad((1j, 0.0, 0.0), "complex"),
            Bad((INF, 0.0, 0.0), "inf"),
        ],
    }
    for field_name, bads in fields.items():
        add(
            Target(
                f"robustness.Perturbation.{field_name}",
                field_name,
                lambda bads=bads: bads,
                lambda b, f=field_name: R.Perturbation(**{f: b}),
            )
        )
    add(
        Target(
            "robustness.Perturbation.with_",
            "temperature",
            lambda: [Bad(1.0, "an unknown field"), Bad(None, "an unknown field set to None")],
            lambda b: R.Perturbation().with_(temperature=b),
        )
    )
    add(
        Target(
            "robustness.book_cases.keys",
            "keys",
            lambda: [
                Bad("A", "a string"),
                Bad(3, "an integer"),
                Bad(["Z"], "an unknown key"),
                Bad([None], "None key"),
            ],
            R.book_cases,
        )
    )
    case_fields = {
        "t_final": [b for b in _scalar_bads() if not b.maybe],
        "period": [b for b in _scalar_bads() if not b.maybe],
        "eps": [b for b in _scalar_bads() if not b.maybe],
        "plant": _choice_bads(Bad("boat", "unknown plant")),
        "error": _choice_bads(),
        "title": [Bad(3, "a number"), Bad(None, "None")],
    }
    for field_name, bads in case_fields.items():
        add(
            Target(
                f"robustness.RobustnessCase.{field_name}",
                field_name,
                lambda bads=bads: bads,
                lambda b, f=field_name: W.case_a.with_(**{f: b}),
            )
        )
    add(
        Target(
            "robustness.RobustnessCase.scenario",
            "scenario",
            lambda: [Bad("A", "a string"), Bad(None, "None")],
            lambda b: W.case_a.with_(scenario=b),
        )
    )
    add(
        Target(
            "robustness.RobustnessCase.perturbation",
            "temperature",
            lambda: [Bad(1.0, "an unknown field")],
            lambda b: W.case_a.perturbation(temperature=b),
        )
    )

    def mc(**kw):
        args = {"t_final": 0.05, "reference": W.ref, "initial_state": W.case_a_start}
        args.update(kw)
        start = args.pop("initial_state")
        return R.monte_carlo(W.case_a.controller, "original", start, args.pop("t_final"), **args).summary()

    mc_args = {
        "t_final": [b for b in _scalar_bads() if not b.maybe],
        "runs": _integer_bads(1),
        "seed": _integer_bads(0),
        "eps": [b for b in _scalar_bads() if not b.maybe],
        "tail": [b for b in _scalar_bads() if not b.maybe] + [Bad(1.5, "above 1")],
        "event_margin": [b for b in _scalar_bads() if not b.maybe],
        "initial_state": [
            *_array_bads((6,), base=np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.0]), huge=False),
            Bad(np.array([0.0, 0.0, 0.0, 0.0, 0.0, 2.5]), "outside the chained chart (cos psi < 0)"),
        ],
        "perturbation": [Bad("noisy", "a string"), Bad(None, "None"), Bad({"noise": 0.1}, "a dict")],
        "error": _choice_bads(),
        "reference_parameters": _mapping_bads("a"),
    }
    for name, bads in mc_args.items():
        add(
            Target(
                f"robustness.monte_carlo.{name}",
                name,
                lambda bads=bads: bads,
                lambda b, name=name: mc(**{name: b}),
                slow=True,
            )
        )
    add(
        Target(
            "robustness.monte_carlo.controller",
            "controller",
            lambda: [Bad("A", "a string"), Bad(None, "None"), Bad(3, "a number")],
            lambda b: R.monte_carlo(b, "original", W.case_a_start, 0.05, reference=W.ref),
            slow=True,
        )
    )
    sweep_args = {
        "parameter": _choice_bads(Bad("current", "the vector field")),
        "levels": [
            Bad([NAN], "nan"),
            Bad([], "empty"),
            Bad("abc", "string"),
            Bad(None, "None"),
            Bad([[0.1]], "2-D"),
            Bad([1j], "complex"),
        ],
        "runs": _integer_bads(1),
        "base": [Bad("x", "a string"), Bad({"noise": 0.1}, "a dict")],
        "case": [Bad("A", "a string"), Bad(None, "None")],
    }

    def sweep(**kw):
        args = {"case": W.case_a.with_(t_final=0.05), "parameter": "noise", "levels": [0.01], "runs": 1}
        args.update(kw)
        return R.sweep(args.pop("case"), args.pop("parameter"), args.pop("levels"), **args)

    for name, bads in sweep_args.items():
        add(
            Target(
                f"robustness.sweep.{name}",
                name,
                lambda bads=bads: bads,
                lambda b, name=name: sweep(**{name: b}),
                slow=True,
            )
        )
    roa_args = {
        "axes": [
            Bad(("x", "w"), "an unknown state"),
            Bad(("x", "x"), "the same state twice"),
            Bad("xy", "a string"),
            Bad(("x",), "one name"),
            Bad(None, "None"),
        ],
        "values": [
            Bad(([NAN], [0.0]), "nan"),
            Bad(([], [0.0]), "empty"),
            Bad(0.1, "a number"),
            Bad("ab", "a string"),
            Bad(([0.0],), "one sequence"),
            Bad(([1j], [0.0]), "complex"),
        ],
        "tolerance": [b for b in _scalar_bads() if not b.maybe],
        "case": [Bad("A", "a string"), Bad(None, "None")],
    }

    def roa(**kw):
        args = {"case": W.case_a.with_(t_final=0.05), "axes": ("x", "y"), "values": ([0.0], [0.0])}
        args.update(kw)
        return R.attraction_map(args.pop("case"), args.pop("axes"), args.pop("values"), **args)

    for name, bads in roa_args.items():
        add(
            Target(
                f"robustness.attraction_map.{name}",
                name,
                lambda bads=bads: bads,
                lambda b, name=name: roa(**{name: b}),
                slow=True,
            )
        )


def _analysis_targets(add) -> None:
    A = nh.averaging
    add(
        Target(
            "averaging.orbit_start.z0",
            "z0",
            lambda: _array_bads((2,), huge=False),
            lambda b: A.orbit_start(b, "corrected"),
            (6,),
        )
    )
    add(
        Target(
            "averaging.averaged_drift.z",
            "z",
            lambda: _array_bads((2,), huge=False, batch=True),
            lambda b: A.averaged_drift(b, "corrected"),
            (2,),
        )
    )
    add(
        Target(
            "averaging.drift_over_one_period.z0",
            "z0",
            lambda: _array_bads((2,), huge=False),
            lambda b: A.drift_over_one_period(b, "corrected"),
        )
    )
    add(
        Target(
            "averaging.averaged_drift.variant",
            "variant",
            _choice_bads,
            lambda b: A.averaged_drift([0.1, 0.1], b),
            (2,),
        )
    )
    for gain in ("c1", "c2"):
        add(
            Target(
                f"averaging.averaged_drift.{gain}",
                gain,
                lambda: _scalar_bads(allow_huge=False),
                lambda b, g=gain: A.averaged_drift([0.1, 0.1], "corrected", **{g: b}),
                (2,),
            )
        )
    D = nh.diagnostics
    t, y = np.linspace(0.0, 10.0, 101), np.exp(-0.5 * np.linspace(0.0, 10.0, 101))
    add(
        Target(
            "diagnostics.fit_decay.time", "time", _metric_grid_bads, lambda b: D.fit_decay(b, y[: np.size(b)])
        )
    )
    add(
        Target(
            "diagnostics.fit_decay.window",
            "window",
            lambda: [
                Bad((8.0, 2.0), "reversed"),
                Bad((NAN, 2.0), "nan"),
                Bad((-1.0, 2.0), "negative start"),
                Bad("ab", "a string"),
                Bad((1.0,), "one number"),
                Bad((20.0, 30.0), "outside the run"),
            ],
            lambda b: D.fit_decay(t, y, window=b),
        )
    )
    add(
        Target(
            "diagnostics.settling_time.level",
            "level",
            lambda: [b for b in _scalar_bads() if b.label != "zero"],
            lambda b: D.settling_time(t, y, b),
        )
    )
    add(
        Target(
            "diagnostics.time_to_fraction.fraction",
            "fraction",
            _scalar_bads,
            lambda b: D.time_to_fraction(t, y, b),
        )
    )
    add(
        Target(
            "diagnostics.period_envelope.period", "period", _scalar_bads, lambda b: D.period_envelope(t, y, b)
        )
    )
    for name in ("settling_time", "period_envelope"):
        add(
            Target(
                f"diagnostics.{name}.values",
                "values",
                lambda: _array_bads((101,), huge=False)[3:],
                lambda b, n=name: getattr(D, n)(t, b, *((0.1,) if n == "settling_time" else ())),
            )
        )
    executors = importlib.import_module("nonholonomic.sim.executors")
    add(
        Target(
            "executors.row_slices.n_rows",
            "n_rows",
            lambda: _integer_bads(0),
            lambda b: executors.row_slices(b, 2),
        )
    )
    add(
        Target(
            "executors.row_slices.chunks",
            "chunks",
            lambda: _integer_bads(1),
            lambda b: executors.row_slices(10, b),
        )
    )
    add(
        Target(
            "planning.steer.system",
            "system",
            lambda: [Bad("car", "a string"), Bad(None, "None"), Bad(3, "a number")],
            lambda b: nh.planning.steer(b, [0, 0, 0, 0], [1, 0, 0, 0], 1.0),
        )
    )
    dyn = importlib.import_module("nonholonomic.dynamics")
    add(
        Target(
            "dynamics.torpedo.current_speed",
            "current_speed",
            lambda: [b for b in _scalar_bads() if b.label != "zero"],
            lambda b: dyn.torpedo(current_speed=b),
        )
    )
    for name, positive in (("speed", True), ("amplitude", False), ("wavelength", True), ("depth", False)):
        add(
            Target(
                f"dynamics.torpedo_reference.{name}",
                name,
                lambda positive=positive: [b for b in _scalar_bads(positive=positive) if not b.maybe],
                lambda b, n=name: dyn.torpedo_reference(**{n: b}),
            )
        )


def _book_targets(add) -> None:
    S, F, V, P = nh.scenarios, nh.figures, nh.viewer, nh.pictures
    finite = [b for b in _scalar_bads(positive=False) if not b.maybe]
    for name in ("a", "omega"):
        add(
            Target(
                f"scenarios.scenario_a.{name}", name, lambda: finite, lambda b, n=name: S.scenario_a(**{n: b})
            )
        )
    add(
        Target(
            "scenarios.scenario_a.offset",
            "offset",
            lambda: _array_bads((6,), huge=False),
            lambda b: S.scenario_a(offset=b),
        )
    )
    for key, f in (("c", S.scenario_c), ("d", S.scenario_d)):
        add(
            Target(
                f"scenarios.scenario_{key}.y0",
                "y0",
                lambda: _array_bads((4,), huge=False),
                lambda b, f=f: f(y0=b),
            )
        )
        add(
            Target(
                f"scenarios.scenario_{key}.z0",
                "z0",
                lambda: _array_bads((2,), huge=False),
                lambda b, f=f: f(z0=b),
            )
        )
    ids = [Bad("99.99-9", "an unknown id"), Bad(None, "None"), Bad(3, "a number"), Bad(["04.02-1"], "a list")]
    for name in ("get", "solution", "markdown"):
        add(Target(f"exercises.{name}.exercise_id", "exercise_id", lambda: ids, getattr(nh.exercises, name)))
    add(
        Target(
            "figures.figure_file_name.number",
            "number",
            lambda: [Bad("zz", "no dot"), Bad("4.x", "not a number"), Bad(None, "None"), Bad(4.1, "a float")],
            F.figure_file_name,
        )
    )
    add(
        Target(
            "figures.make_figure.number",
            "number",
            lambda: [Bad("9.99", "unknown"), Bad(None, "None")],
            lambda b: F.make_figure(b, W.scenario_run),
        )
    )
    add(
        Target(
            "figures.make_figure.result",
            "result",
            lambda: [Bad("run", "a string"), Bad(None, "None")],
            lambda b: F.make_figure("4.1", b),
        )
    )
    add(
        Target(
            "figures.transient_end.fraction",
            "fraction",
            lambda: [b for b in _scalar_bads() if not b.maybe],
            lambda b: F.transient_end(W.scenario_run, fraction=b),
        )
    )
    add(
        Target(
            "figures.arrival_time.tolerance",
            "tolerance",
            lambda: [b for b in _scalar_bads() if not b.maybe],
            lambda b: F.arrival_time(W.scenario_run, tolerance=b),
        )
    )
    add(
        Target(
            "viewer.body_axes.q", "q", lambda: _array_bads((6,), huge=False, batch=True), V.body_axes, (3, 3)
        )
    )
    add(Target("viewer.vehicle_faces.q", "q", lambda: _array_bads((6,), huge=False), V.vehicle_faces))
    add(Target("viewer.hull.length", "length", lambda: [b for b in _scalar_bads() if not b.maybe], V.hull))
    add(Target("viewer.hull.rings", "rings", lambda: _integer_bads(2), lambda b: V.hull(1.0, rings=b)))
    add(
        Target(
            "viewer.trajectory.run",
            "run",
            lambda: [Bad("run", "a string"), Bad(None, "None"), Bad(3, "a number")],
            V.trajectory,
        )
    )
    add(
        Target(
            "pictures.pole_plot.poles",
            "poles",
            lambda: [
                Bad("abc", "a string"),
                Bad([], "empty"),
                Bad([NAN], "nan"),
                Bad(None, "None"),
                Bad([[1.0, 2.0]], "2-D"),
                Bad([INF], "inf"),
                Bad({"A": [NAN]}, "a set with nan"),
            ],
            P.pole_plot,
        )
    )
    helix = nh.planning.HelixPath()
    add(Target("planning.HelixPath.point.lam", "lam", _times_bads, helix.point))
    for name in ("distance", "closest_parameter"):
        add(
            Target(
                f"planning.HelixPath.{name}.p",
                "p",
                lambda: _array_bads((3,), huge=False, batch=True),
                getattr(helix, name),
            )
        )
    follower = nh.planning.PathFollower(helix)
    add(
        Target(
            "planning.PathFollower.parameters.V",
            "V",
            lambda: [b for b in _scalar_bads() if not b.maybe],
            lambda b: follower.parameters(V=b),
        )
    )
    add(
        Target(
            "planning.PathFollower.parameters.unknown",
            "temperature",
            lambda: [Bad(1.0, "an unknown name")],
            lambda b: follower.parameters(temperature=b),
        )
    )
    schedule = importlib.import_module("nonholonomic.dynamics").ControlSchedule
    add(
        Target(
            "dynamics.ControlSchedule.constant.controls",
            "controls",
            lambda: _array_bads((5,), huge=False),
            schedule.constant,
        )
    )
    steady = schedule.constant([0.0, 0.0, 0.0, 0.0, 1000.0])
    add(Target("dynamics.ControlSchedule.at.t", "t", _times_bads, steady.at))
    add(
        Target(
            "dynamics.ControlSchedule.segments.t_final",
            "t_final",
            lambda: [b for b in _scalar_bads() if not b.maybe],
            steady.segments,
        )
    )
    add(Target("pictures.auv_frames.q", "q", lambda: _array_bads((6,), huge=False), P.auv_frames))
    add(Target("pictures.car_geometry.q", "q", lambda: _array_bads((4,), huge=False), P.car_geometry))


def _input_law_bads(m: int) -> list[Bad]:
    """Input laws ``(t, q) -> v`` that return something other than m finite numbers."""
    return [
        Bad(lambda t, q: np.full(m, NAN), "a law returning nan"),
        Bad(lambda t, q: np.zeros(m + 1), "a law returning the wrong shape"),
        Bad(lambda t, q: np.zeros(m) + 1j, "a law returning complex"),
        Bad(lambda t, q: "v", "a law returning a string"),
        Bad(lambda t, q: None, "a law returning None"),
        Bad(lambda t: np.zeros(m), "a law of t only"),
    ]


def _scalar_bads_time() -> list[Bad]:
    """Bad times: not finite, not real, not a number (negative times can be legitimate)."""
    return [b for b in _scalar_bads(positive=False) if b.label not in ("1e300", "-1e300")]


def lie_bracket(f, g, states):
    return nh.lie.bracket(f, g, states)


TARGETS = _targets()


def _param(target: Target):
    marks = [pytest.mark.xfail(reason="compiled core pending", strict=False)] if target.pending else []
    return pytest.param(target, id=target.id, marks=marks)


# ----------------------------------------------------------------------------- the check
#: numpy 2 scalar reprs (``np.int64(3)``, ``np.float64(0.5)``): a message must print plain numbers
_NUMPY_REPR = re.compile(r"\bnp\.(u?int|float|complex|bool|str)[0-9_]*\(")


def _names_argument(error: BaseException, argument: str) -> bool:
    text = str(error)
    named = getattr(error, "argument", None)
    return argument in text or (named is not None and argument in named)


def _is_finite_result(value, shape) -> bool:
    if isinstance(value, sp.MatrixBase):
        return not any(value.has(v) for v in (sp.zoo, sp.oo, -sp.oo, sp.nan))
    if isinstance(value, (np.ndarray, float, int, np.number)) and not isinstance(value, bool):
        array = np.asarray(value)
        if array.dtype.kind in "fc" and not np.all(np.isfinite(array)):
            return False
        return shape is None or array.shape == tuple(shape)
    return True


def check_outcome(target: Target, bad: Bad, outcomes) -> str:
    """Call ``target`` with ``bad``; count the outcome in ``outcomes``; fail with what went wrong."""
    prefix = "pending (compiled core): " if target.pending else ""

    def fail(outcome: str, message: str):
        outcomes[prefix + outcome] += 1
        pytest.fail(f"{target.id}({bad.label}): {message}")

    try:
        try:
            result = _call_with_limit(lambda: target.call(bad.value))
        except CallTimedOut:  # a loaded machine, or a first derivation: once more with a longer limit
            result = _call_with_limit(lambda: target.call(bad.value), RETRY_LIMIT)
    except CallTimedOut:
        fail("hang", f"no result after {TIME_LIMIT:g} s and then {RETRY_LIMIT:g} s (a hang)")
    except SingularConfigurationError as error:
        if not bad.maybe:
            fail("singularity error for malformed input", f"a singularity error for malformed input: {error}")
        outcomes[prefix + "singular configuration error"] += 1
        return "singular"
    except NonholonomicError as error:
        if not isinstance(error, (ValueError, TypeError)):  # pragma: no cover - by construction
            fail("wrong error", f"{type(error).__name__} is neither a ValueError nor a TypeError")
        if not _names_argument(error, target.argument):
            fail("error not naming the argument", f"the error does not name {target.argument!r}: {error}")
        if _NUMPY_REPR.search(str(error)):
            fail("numpy repr in the message", f"the message prints a numpy scalar's repr: {error}")
        outcomes[prefix + "library error naming the argument"] += 1
        return "refused"
    except Exception as error:
        fail("foreign error", f"{type(error).__name__} from outside the library: {error}")
    if not bad.maybe:
        fail("malformed input accepted", f"malformed input accepted; returned {result!r:.200}")
    if not _is_finite_result(result, target.result_shape):
        fail("non-finite or misshaped result", f"returned a non-finite or misshaped result {result!r:.200}")
    outcomes[prefix + "finite result of the right shape"] += 1
    return "finite"


@pytest.fixture(scope="module")
def warm_simulators():
    """Compile the simulators once, outside the time limit (a first compilation is not a hang)."""
    warm_up()
    return True


def warm_up() -> None:
    """One valid run of each simulator (compiles and caches what the fuzzed calls then reuse)."""
    sim = nh.simulation
    sim.simulate(W.unicycle, [0.0, 0.0, 0.0], 1.0, [1.0, 0.5])
    sim.simulate(W.car, CAR_Q, 1.0, [1.0, 0.5])
    sim.simulate(W.unicycle, [0.0, 0.0, 0.0], 1.0, lambda t, q: np.array([1.0, 0.5]))
    sim.flow(W.unicycle, [0.0, 0.0, 0.0], [1.0, 0.0], 0.5)
    cl = nh.closed_loop
    for controller in (W.approx, W.dynamic):
        cl.simulate_closed_loop(controller, "chained", W.x0, 2.0, reference=W.ref)
        cl.simulate_batch(controller, "chained", W.x0[None], 2.0, reference=W.ref)
    nh.robustness.monte_carlo(W.case_a.controller, "original", W.case_a_start, 0.05, reference=W.ref)
    nh.robustness.attraction_map(W.case_a.with_(t_final=0.05), ("x", "y"), ([0.0], [0.0]))


FAST = [_param(t) for t in TARGETS if not t.slow]
SLOW = [_param(t) for t in TARGETS if t.slow]


def _strategy(target: Target):
    return st.sampled_from(target.bads())


@pytest.mark.parametrize("target", FAST)
@settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    database=None,
    phases=(Phase.explicit, Phase.generate),  # no shrinking: each failure is reported as drawn
    report_multiple_bugs=False,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(data=st.data())
def test_malformed_input_is_refused_by_name(target, data, fuzz_outcomes):
    bad = data.draw(_strategy(target), label="bad")
    check_outcome(target, bad, fuzz_outcomes)


@pytest.mark.parametrize("target", SLOW)
@settings(
    max_examples=SLOW_EXAMPLES,
    deadline=None,
    derandomize=True,
    database=None,
    phases=(Phase.explicit, Phase.generate),  # no shrinking: each failure is reported as drawn
    report_multiple_bugs=False,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(data=st.data())
def test_malformed_simulation_input_is_refused_by_name(target, data, fuzz_outcomes, warm_simulators):
    bad = data.draw(_strategy(target), label="bad")
    check_outcome(target, bad, fuzz_outcomes)


@settings(max_examples=30, deadline=None, derandomize=True, database=None)
@given(
    q=st.lists(
        st.one_of(
            st.floats(allow_nan=True, allow_infinity=True),
            st.complex_numbers(allow_nan=True),
            st.text(max_size=3),
            st.none(),
            st.booleans(),
        ),
        min_size=0,
        max_size=6,
    )
)
def test_random_states_never_crash_the_models(fuzz_outcomes, q):
    """Lists of arbitrary entries as the state of each model: finite answers or named refusals."""
    for system, v in ((W.unicycle, [1.0, 0.5]), (W.car, [1.0, 0.5]), (W.auv, AUV_V)):
        try:
            result = _call_with_limit(lambda s=system, v=v: s.rhs(q, v))
        except SingularConfigurationError:
            fuzz_outcomes["singular configuration error"] += 1
            continue
        except NonholonomicError as error:
            assert _names_argument(error, "q"), str(error)
            fuzz_outcomes["library error naming the argument"] += 1
            continue
        values = np.asarray(q, dtype=object)
        assert values.shape == (system.n,) and all(
            isinstance(x, float) and not isinstance(x, bool) and math.isfinite(x) for x in values
        ), f"{system.name}.rhs accepted {q!r}"
        assert np.all(np.isfinite(result)) and result.shape == (system.n,)
        fuzz_outcomes["finite result of the right shape"] += 1


def test_every_target_is_run():
    """The suite covers every module the issue names (a guard against silently dropped targets)."""
    modules = {t.id.split(".")[0] for t in TARGETS}
    for expected in (
        "car",
        "DriftlessSystem",
        "constraints",
        "lie",
        "controllability",
        "linearization",
        "models",
        "forms",
        "trajectories",
        "controllers",
        "symbolic",
        "numeric",
        "simulation",
        "closed_loop",
        "robustness",
        "averaging",
        "diagnostics",
        "executors",
        "planning",
        "dynamics",
        "scenarios",
        "exercises",
        "figures",
        "viewer",
        "pictures",
    ):
        assert expected in modules, f"no fuzz target for {expected}"
    assert len(TARGETS) >= 100, f"only {len(TARGETS)} fuzz targets"
