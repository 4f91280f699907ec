"""nonholonomic.core.validation and nonholonomic.core.errors, and every example of issue 11 that lives in the
library.

Each example of the issue is a test here: what used to hang, return a silently wrong answer or fail deep
inside numpy, scipy or sympy now gives a library error that names the function and the argument, or the
right answer.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import nonholonomic as nh
from nonholonomic import validation as v
from nonholonomic.core.errors import (
    ArgumentError,
    ArgumentIndexError,
    ArgumentTypeError,
    InadmissibleReferenceError,
    NonholonomicError,
    SingularConfigurationError,
    describe,
)

X, Y, TH = sp.symbols("x y theta", real=True)
G1 = sp.Matrix([sp.cos(TH), sp.sin(TH), 0])
G2 = sp.Matrix([0, 0, 1])


def _named(error: pytest.ExceptionInfo, function: str, argument: str) -> None:
    text = str(error.value)
    assert isinstance(error.value, NonholonomicError), f"expected a library error; got {type(error.value)}"
    assert text.startswith(function), f"the message must start with the function {function!r}: {text}"
    assert argument in text, f"the message must name the argument {argument!r}: {text}"


# ----------------------------------------------------------------------------- the errors
def test_library_errors_are_value_or_type_errors_with_their_facts():
    error = ArgumentError("car.rhs", "v", "a real array of shape (2,)", [1.0, float("nan")])
    assert isinstance(error, ValueError) and isinstance(error, NonholonomicError)
    assert (error.function, error.argument, error.expected) == ("car.rhs", "v", "a real array of shape (2,)")
    assert str(error) == "car.rhs: v must be a real array of shape (2,); got [1.0, nan]"
    assert isinstance(ArgumentTypeError("f", "x", "a callable", 3), TypeError)
    assert isinstance(ArgumentIndexError("f", "index", "in 0..1", 5), IndexError)
    assert isinstance(SingularConfigurationError("m"), NonholonomicError)
    assert not hasattr(nh.trajectories, "ReferenceError"), "no name shadows the builtin ReferenceError"


def test_numpy_scalars_print_as_numbers():
    assert describe((np.int64(3),)) == "(3,)"
    assert describe(np.float64(0.25)) == "0.25"
    assert "np." not in describe([np.int64(1), np.float32(2.5)])


def test_messages_never_print_numpy_scalar_reprs(unicycle):
    with pytest.raises(ArgumentError) as info:
        unicycle.rhs([0.0, 0.0, np.nan], [1.0, 0.0])
    assert "np.int64" not in str(info.value) and "(2,)" in str(info.value), str(info.value)
    with pytest.raises(ArgumentError) as info:
        nh.forms.auv_chained().to_chained(np.array([[0.0] * 6, [0.0, 0.0, np.inf, 0.0, 0.0, 0.0]]))
    assert "np.int64" not in str(info.value), str(info.value)


# ----------------------------------------------------------------------------- the checkers
@given(hnp.arrays(np.float64, hnp.array_shapes(max_dims=3), elements=st.floats(-1e6, 1e6)))
def test_check_array_returns_finite_real_arrays_unchanged(values):
    out = v.check_array(values, "q", where="f", allow_empty=True)
    assert out.dtype == np.float64 and out.shape == values.shape
    np.testing.assert_array_equal(out, values)


@given(
    hnp.arrays(np.float64, st.integers(1, 12), elements=st.floats(-10, 10)),
    st.data(),
    st.sampled_from([np.nan, np.inf, -np.inf]),
)
def test_check_array_names_the_first_non_finite_entry(values, data, bad):
    k = data.draw(st.integers(0, values.size - 1))
    values = values.copy()
    values[k] = bad
    with pytest.raises(
        ArgumentError, match=rf"q must be finite; got a non-finite value \S+ at index \({k},\)"
    ):
        v.check_array(values, "q", where="f")


@pytest.mark.parametrize(
    ("value", "why"),
    [
        ([1 + 1j, 0.0], "complex"),
        (np.zeros(2, dtype=complex), "complex"),
        (["1", "2"], "numeric"),
        ([True, False], "booleans"),
        (None, "numeric"),
        ([[1.0], [1.0, 2.0]], "rectangular"),
        ([sp.Symbol("a"), 1.0], "numeric"),
        ({"a": 1.0}, "numeric"),
    ],
)
def test_check_array_refuses_what_is_not_real_numbers(value, why):
    with pytest.raises(ArgumentError, match=why):
        v.check_array(value, "q", where="f")


@given(st.lists(st.floats(0.0, 10.0), min_size=2, max_size=20, unique=True))
def test_time_grids_sorted_inside_the_horizon_pass_and_unsorted_ones_fail(times):
    times = sorted(times)
    np.testing.assert_array_equal(v.check_time_grid(times, "timepts", where="f", stop=10.0), times)
    swapped = [times[-1], *times[:-1]]
    with pytest.raises(ArgumentError, match="strictly increasing"):
        v.check_time_grid(swapped, "timepts", where="f", stop=10.0)
    with pytest.raises(ArgumentError, match="horizon"):
        v.check_time_grid(times, "timepts", where="f", stop=times[-1] / 2 - 1.0)


@pytest.mark.parametrize("grid", [[0.0, np.nan, 1.0], [0.0, np.inf], [], [[0.0, 1.0]], [0.0, 0.5, 0.5]])
def test_bad_time_grids(grid):
    with pytest.raises(ArgumentError, match="timepts"):
        v.check_time_grid(grid, "timepts", where="simulate", stop=1.0)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -1.0, 0.0, "1", None, 1j, True, [1.0], 10**400])
def test_tolerances_must_be_positive_finite_numbers(bad):
    with pytest.raises(ArgumentError, match="tol"):
        v.check_tolerance(bad, "tol", where="f")


def test_integers_and_choices():
    assert v.check_integer(np.int64(4), "count", where="f", minimum=0) == 4
    assert v.check_integer(4.0, "count", where="f") == 4
    for bad in (2.5, np.nan, "3", True, None, -1):
        with pytest.raises(ArgumentError, match="count"):
            v.check_integer(bad, "count", where="f", minimum=0)
    assert v.check_choice("seed", "variant", where="f", choices=("seed", "corrected")) == "seed"
    with pytest.raises(ArgumentError, match="one of 'seed', 'corrected'"):
        v.check_choice(["seed"], "variant", where="f", choices=("seed", "corrected"))


def test_parameter_overrides_are_checked_like_construction_values():
    l = sp.Symbol("l", positive=True)
    assert v.check_parameters({"l": 2}, {l: 1.0}, where="f") == {l: 2.0}
    assert v.check_parameters({l: 2}, {l: 1.0}, where="f") == {l: 2.0}
    for bad in (0.0, -1.0, np.nan, np.inf, "2", None, 1j):
        with pytest.raises(ArgumentError, match=r"parameters\['l'\]"):
            v.check_parameters({"l": bad}, {l: 1.0}, where="f")
    with pytest.raises(ArgumentError, match="no parameter 'wheelbase'"):
        v.check_parameters({"wheelbase": 2.0}, {l: 1.0}, where="f")
    with pytest.raises(ArgumentTypeError, match="mapping"):
        v.check_parameters([("l", 2.0)], {l: 1.0}, where="f")


def test_symbols_are_matched_by_name_and_assumption_mismatches_refused():
    resolved = v.check_symbols(("x", "y", "theta"), "states", where="f", expressions=[G1, X * Y])
    assert resolved == (X, Y, TH) and all(s.is_real for s in resolved)
    assert v.check_symbols(("x", "q"), "states", where="f", expressions=[G1])[1] == sp.Symbol("q")
    with pytest.raises(ArgumentError, match=r"states\[2\] must be the symbol theta .*real=True") as info:
        v.check_symbols(sp.symbols("x y theta"), "states", where="bracket", expressions=[G1])
    assert "system.states" in str(info.value), "the message must say what to pass instead"


def test_hurwitz_gains():
    np.testing.assert_array_equal(v.check_hurwitz([3.0, 2.0], "poles", where="f"), [3.0, 2.0])
    for bad in ([np.inf, np.inf], [np.nan, 1.0], [-1.0, 2.0], [1.0, -2.0]):
        with pytest.raises(ArgumentError, match="Hurwitz"):
            v.check_hurwitz(bad, "poles", where="f")


# ----------------------------------------------------------------------------- the examples
def test_call_time_parameter_overrides_are_checked_like_the_constructor(car):
    q = np.array([0.0, 0.0, 0.0, 0.4])
    with pytest.raises(ArgumentError) as info:  # was inf: the constructor refuses l = 0, the call did not
        car.rhs(q, [1.0, 0.0], parameters={"l": 0.0})
    _named(info, "car.rhs", "parameters['l']")
    with pytest.raises(ArgumentError):
        nh.models.kinematic_car(wheelbase=0.0)
    assert car.rhs(q, [1.0, 0.0], parameters={"l": 2.0})[2] == pytest.approx(np.tan(0.4) / 2.0)


def test_complex_states_are_refused_not_truncated(unicycle):
    with pytest.raises(ArgumentError, match="complex") as info:  # was: the imaginary part silently dropped
        unicycle.rhs(np.array([0.0, 0.0, 0.1 + 0.2j]), [1.0, 0.0])
    _named(info, "unicycle.rhs", "q")


def test_rank_at_refuses_a_nan_tolerance(car):
    with pytest.raises(ArgumentError) as info:  # was: rank 0
        nh.controllability.rank_at(car, [0.0, 0.0, 0.3, 0.2], tol=np.nan)
    _named(info, "rank_at", "tol")
    assert nh.controllability.rank_at(car, [0.0, 0.0, 0.3, 0.2]) == 4


def test_bracket_with_state_names_is_the_bracket_not_zero():
    # was the zero vector: the names became symbols without the fields' real=True
    assert nh.lie.bracket(G1, G2, ("x", "y", "theta")) == sp.Matrix([sp.sin(TH), -sp.cos(TH), 0])
    with pytest.raises(ArgumentError) as info:
        nh.lie.bracket(G1, G2, sp.symbols("x y theta"))
    _named(info, "bracket", "states[2]")


def test_lie_derivative_of_a_vector_is_refused():
    with pytest.raises(ArgumentError, match="scalar") as info:  # was: the derivative of its first entry
        nh.lie.lie_derivative(sp.Matrix([X, Y]), G1, (X, Y, TH))
    _named(info, "lie_derivative", "h")
    assert nh.lie.lie_derivative(X * Y, G1, ("x", "y", "theta")) == X * sp.sin(TH) + Y * sp.cos(TH)


def test_ltv_gramian_refuses_nan_matrices_at_once():
    start = time.perf_counter()
    with pytest.raises(ArgumentError) as info:  # was a hang
        nh.controllability.ltv_gramian(
            lambda t: np.full((2, 2), np.nan), lambda t: np.array([[0.0], [1.0]]), 0.0, 1.0
        )
    assert time.perf_counter() - start < 5.0
    _named(info, "ltv_gramian", "A(0)")


def test_ltv_gramian_is_bounded_for_windows_it_cannot_integrate():
    A = lambda t: np.array([[0.0, 1.0], [0.0, 0.0]])  # noqa: E731
    B = lambda t: np.array([[0.0], [1.0]])  # noqa: E731
    with pytest.raises(ArgumentError, match="within 500 evaluations"):
        nh.controllability.ltv_gramian(A, B, 0.0, 1e300, max_evaluations=500)


def test_sample_states_counts(car):
    rng = np.random.default_rng(0)
    with pytest.raises(ArgumentError) as info:  # was: 7 states
        car.sample_states(rng, -1)
    _named(info, "car.sample_states", "count")
    assert car.sample_states(rng, 0).shape == (0, 4)
    assert car.sample_states(rng, 3).shape == (3, 4)
    with pytest.raises(ArgumentError, match="margin"):
        car.sample_states(rng, 3, margin=10.0)


def test_domain_errors_label_one_plus_trace_by_its_quantity():
    T = nh.forms.auv_chained()
    with pytest.raises(SingularConfigurationError) as info:
        T.to_chained([0.0, 0.0, 0.0, np.pi, 0.0, 0.0])  # a rotation by pi: 1 + trace R = 0
    assert "here 1 + trace(R) = " in str(info.value), f"was labelled '1 = ...': {info.value}"


@pytest.mark.parametrize(
    "build",
    [
        lambda: nh.DriftlessSystem((X, Y, TH), [[sp.zoo, 0, 0]]),
        lambda: nh.constraints.from_constraints(sp.Matrix([[sp.zoo, 0, 0]]), (X, Y, TH)),
        lambda: nh.trajectories.FlatReference(
            nh.trajectories.TIME, sp.zoo * nh.trajectories.TIME, sp.Integer(1), sp.Integer(0)
        ),
    ],
    ids=["system", "from_constraints", "reference"],
)
def test_complex_infinity_is_refused_by_name_not_a_sympy_key_error(build):
    with pytest.raises(ArgumentError, match="finite expressions"):  # was KeyError: 'ComplexInfinity'
        build()


def test_strings_are_refused_with_the_argument_name(unicycle):
    with pytest.raises(ArgumentError) as info:  # was "could not convert string to float"
        unicycle.rhs(["0", "0", "a"], [1.0, 0.0])
    _named(info, "unicycle.rhs", "q")
    with pytest.raises(ArgumentError) as info:
        nh.controllability.kalman_rank("A", np.eye(2))
    _named(info, "kalman_rank", "A")


def test_poles_whose_gains_overflow_are_refused():
    with pytest.raises(ArgumentError, match="Hurwitz") as info:  # was: NaN gains, then a hang
        nh.controllers.ApproximateLinearization(poles=[-1e300] * 6)
    _named(info, "ApproximateLinearization", "poles")
    with pytest.raises(ArgumentError):
        nh.controllers.DynamicExtension(poles=[-1e300] * 8)
    assert np.all(np.isfinite(nh.controllers.ApproximateLinearization(poles=[-1e3] * 6).gains))


def test_from_callables_refuses_two_derivatives():
    ref = nh.trajectories.FlatReference.from_callables(
        [lambda t: (t, np.ones_like(t))] + [lambda t: (t, t, t)] * 3  # was: t used as the second derivative
    )
    with pytest.raises(ArgumentError, match=r"outputs\[0\]") as info:
        ref.signals(np.array([0.5]))
    assert "returning 2 values" in str(info.value)


def test_check_horizon_finds_a_speed_touching_zero_between_samples():
    t = nh.trajectories.TIME
    touch = nh.trajectories.FlatReference(t**3 / 3 - t**2 / 2 + t / 4, t, sp.Integer(0), sp.Integer(0))
    with pytest.raises(InadmissibleReferenceError, match=r"t = 0\.5 s"):  # x_d1' = (t - 1/2)^2
        touch.check_horizon(1.0, samples=4)
    dip = nh.trajectories.FlatReference(t + sp.sin(t), t, sp.Integer(0), sp.Integer(0))  # 1 + cos t
    with pytest.raises(InadmissibleReferenceError, match=r"t = 3\.1416 s"):
        dip.check_horizon(4.0, samples=7)
    nh.trajectories.sinusoid().check_horizon(20.0)  # the seed's reference keeps moving


def test_nan_reference_parameters_are_refused_before_any_simulation():
    ref = nh.trajectories.sinusoid()
    for call in (
        lambda: ref.signals(0.5, parameters={"a": np.nan}),
        lambda: ref.check_horizon(1.0, parameters={"a": np.nan}),
        lambda: ref.signal_function({"omega": np.inf}),
    ):
        with pytest.raises(ArgumentError, match="parameters"):
            call()


def test_signals_never_return_inf_where_the_reference_stops():
    t = nh.trajectories.TIME
    stop = nh.trajectories.FlatReference(t**2, t, sp.Integer(0), sp.Integer(0))  # x1' = 2 t = 0 at t = 0
    with pytest.raises(InadmissibleReferenceError, match="t = 0"):
        stop.signals(np.array([0.0, 1.0]))
    assert np.all(np.isfinite(stop.signals(np.array([0.5, 1.0]))))
