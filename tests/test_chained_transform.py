"""nh.forms.chained_transform: Murray's conditions, maps both ways, push-forward, errors naming conditions."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import nonholonomic as nh
from nonholonomic.forms import NotConvertibleError, chained_transform
from nonholonomic.forms.chained_transform import CONDITIONS


def permuted(system, order, name):
    """The same system with its states in another order."""
    return nh.DriftlessSystem(
        [system.states[i] for i in order],
        [f.extract(list(order), [0]) for f in system.fields],
        inputs=system.inputs,
        parameters=system.parameters,
        name=name,
        state_ranges=system.state_ranges,
    )


SYSTEMS = {
    "unicycle": nh.models.unicycle,
    "car": lambda: nh.models.kinematic_car(wheelbase=1.3),
    "trailer": lambda: nh.models.car_with_trailer(wheelbase=1.0, hitch=0.8),
    "car, states reversed": lambda: permuted(nh.models.kinematic_car(), (3, 2, 1, 0), "car reversed"),
    "unicycle, inputs swapped": lambda: nh.DriftlessSystem(
        nh.models.unicycle().states, nh.models.unicycle().fields[::-1], name="unicycle swapped"
    ),
}


@pytest.fixture(scope="module", params=sorted(SYSTEMS))
def transform(request):
    return chained_transform(SYSTEMS[request.param]())


def domain_states(T, count=40, seed=0):
    return T.sample_states(np.random.default_rng(seed), count, margin=0.05)


def test_conditions_hold_and_are_reported(transform):
    T = transform
    n = T.system.n
    assert T.conditions["Delta0 spans R^n"] == f"rank {n} of {n}", T.conditions
    assert T.conditions["Delta1 has rank n-1"] == f"rank {n - 1} of {n - 1}", T.conditions
    assert T.conditions["Delta2 has rank n-2"] == f"rank {n - 2} of {n - 2}", T.conditions
    assert T.conditions["Delta1 is involutive"].startswith("yes"), T.conditions
    assert T.conditions["Delta2 is involutive"].startswith("yes"), T.conditions
    assert T.chained.chain_lengths == (n - 1,), (
        f"expected one chain of length {n - 1}; got {T.chained.chain_lengths}"
    )
    assert T.in_domain(T.reference), f"the reference {T.reference} must lie inside the domain"


def test_push_forward_numerically(transform):
    """dPhi G beta^-1 = G_chained(Phi) at random states of the domain."""
    T = transform
    Q = domain_states(T, 200, seed=1)
    assert len(Q) == 200, "expected 200 states in the domain"
    gap = T.push_forward_gap(Q)
    assert gap < 1e-10, f"push-forward gap {gap:.3g}"
    J, G = T.jacobian_at(Q), T.system.G_numeric(Q)
    pushed = np.einsum("nij,njk->nik", J, G)
    target = np.einsum("nij,njk->nik", T.chained.G_numeric(T.to_chained(Q)), T._beta(Q))
    scale = 1 + np.abs(np.einsum("nij,njk->nik", np.abs(J), np.abs(G)))
    assert np.max(np.abs(pushed - target) / scale) < 1e-10, "dPhi G must equal G_chained(Phi) beta"


def test_push_forward_symbolically_for_the_small_maps():
    for system in (nh.models.unicycle(), nh.models.kinematic_car()):
        T = chained_transform(system)
        assert T.identity_proved, f"{system.name}: the identity should be proved entry by entry"
        lhs = T.jacobian * system.G
        rhs = T.chained.G.xreplace(dict(zip(T.chained_states, T.map))) * T.beta
        assert all(nh.symbolic.is_zero(a - b) for a, b in zip(lhs, rhs)), f"{system.name}: identity fails"


def test_round_trips(transform):
    T = transform
    Q = domain_states(T, 100, seed=2)
    back = T.from_chained(T.to_chained(Q))
    assert np.max(np.abs(back - Q)) < 1e-9, f"q -> x -> q gap {np.max(np.abs(back - Q)):.3g}"
    V = np.random.default_rng(3).uniform(-2, 2, (len(Q), 2))
    again = T.inputs_from_chained(Q, T.inputs_to_chained(Q, V))
    assert np.max(np.abs(again - V) / (1 + np.abs(V))) < 1e-8, "v -> u -> v must be the identity"


def test_batches_and_single_states(transform):
    T = transform
    Q = domain_states(T, 5, seed=4)
    assert T.to_chained(Q).shape == (5, T.system.n), "a batch maps to a batch"
    assert T.to_chained(Q[0]).shape == (T.system.n,), "one state maps to one state"
    assert T.jacobian_at(Q).shape == (5, T.system.n, T.system.n), "batch of Jacobians"
    assert T.inputs_to_chained(Q, [1.0, 0.5]).shape == (5, 2), "one input pairs with a batch of states"
    assert np.asarray(T.in_domain(Q)).shape == (5,), "in_domain gives a mask for a batch"


def test_along_a_motion_the_chained_form_holds():
    """Integrate the car and the chained form side by side with u = beta(q) v: Phi(q(t)) = x(t)."""
    car = nh.models.kinematic_car()
    T = chained_transform(car)
    q0 = np.array([0.0, 0.0, 0.2, 0.1])

    def v_of(t):
        return np.array([1.0 + 0.3 * np.sin(t), 0.4 * np.cos(1.3 * t)])

    run = nh.simulation.simulate(car, q0, 3.0, lambda t, q: v_of(t), rtol=1e-11, atol=1e-12, solver="scipy")
    chained = nh.simulation.simulate(
        T.chained,
        T.to_chained(q0),
        3.0,
        lambda t, x: T.inputs_to_chained(T.from_chained(x), v_of(t)),
        rtol=1e-11,
        atol=1e-12,
        solver="scipy",
    )
    gap = np.max(np.abs(T.to_chained(run.states) - chained.states))
    assert gap < 1e-7, f"expected Phi(q(t)) = x(t) to 1e-7; gap {gap:.3g}"


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000))
def test_hypothesis_random_states_of_the_car(seed):
    T = chained_transform(nh.models.kinematic_car(wheelbase=1.3))
    q = T.sample_states(np.random.default_rng(seed), 1, margin=0.02)
    # the maps carry 1/cos(theta)^3 (and cos(phi)); their round-off grows as the state nears the boundary
    distance = min(np.cos(q[0, 2]), np.cos(q[0, 3]))
    gap = T.push_forward_gap(q)
    assert gap < 1e-13 / distance**3, f"push-forward gap {gap:.3g} at {q[0]} (boundary cosine {distance:.3g})"
    assert np.max(np.abs(T.from_chained(T.to_chained(q)) - q)) < 1e-9, "round trip at a random state"


def test_the_classic_coordinates():
    uni = chained_transform(nh.models.unicycle())
    x, y, th = uni.system.states
    expected = sp.Matrix([th, x * sp.cos(th) + y * sp.sin(th), x * sp.sin(th) - y * sp.cos(th)])
    assert (uni.map - expected).applyfunc(sp.simplify).is_zero_matrix, f"unicycle: got {uni.map.T}"
    assert uni.singular_conditions == (), "the unicycle's chained coordinates are global"
    car = chained_transform(nh.models.kinematic_car())
    assert car.h == tuple(car.system.states[:2]), f"car: expected h1, h2 = x, y; got {car.h}"
    assert set(car.singular_conditions) == {"cos(theta) > 0", "cos(phi) > 0"}, car.singular_conditions


def test_user_supplied_functions_are_verified():
    car = nh.models.kinematic_car()
    x, y, theta, phi = car.states
    T = chained_transform(car, h1=x, h2=y)
    assert T.h == (x, y), "the given h1, h2 are used"
    with pytest.raises(NotConvertibleError) as info:
        chained_transform(car, h1=x, h2=theta)
    assert info.value.condition == "h2", f"expected the h2 condition to fail; got {info.value.condition}"
    with pytest.raises(NotConvertibleError) as info:
        chained_transform(car, h1=phi)
    assert info.value.condition == "Delta0 spans R^n", f"h1 = phi: got {info.value.condition}"
    with pytest.raises(nh.errors.ArgumentError, match="depends on"):
        chained_transform(car, h1=sp.Symbol("w"))


def test_involutive_and_other_unconvertible_systems_name_the_condition():
    a, b, c = sp.symbols("a b c", real=True)
    planar = nh.DriftlessSystem((a, b, c), [[1, 0, 0], [0, 1, 0]], name="planar")
    with pytest.raises(NotConvertibleError, match="involutive") as info:
        chained_transform(planar)
    assert info.value.condition == "Delta0 spans R^n", f"involutive system: got {info.value.condition}"
    assert info.value.condition in CONDITIONS, "the condition is one of CONDITIONS"

    x = sp.symbols("x1:6", real=True)
    cartan = nh.DriftlessSystem(
        x, [[1, 0, -x[1], 0, 0], [0, 1, x[0], x[0] ** 2 / 2, x[0] * x[1]]], name="cartan (2,3,5)"
    )
    with pytest.raises(NotConvertibleError, match=r"growth vector is \(2, 3, 5\)") as info:
        chained_transform(cartan)
    assert info.value.condition == "Delta0 spans R^n", f"(2,3,5) system: got {info.value.condition}"

    three = nh.DriftlessSystem((a, b, c), [[1, 0, 0], [0, 1, 0], [0, 0, 1]], name="three inputs")
    with pytest.raises(NotConvertibleError) as info:
        chained_transform(three)
    assert info.value.condition == "two inputs", f"three inputs: got {info.value.condition}"


def test_outside_the_domain_the_maps_refuse_naming_the_condition():
    T = chained_transform(nh.models.kinematic_car())
    with pytest.raises(nh.SingularConfigurationError, match=r"cos\(theta\) > 0") as info:
        T.to_chained([[0, 0, 0, 0], [0, 0, np.pi / 2, 0]])
    assert info.value.row == 1, f"the error names the bad row; got {info.value.row}"
    assert not T.in_domain([0, 0, 2.0, 0]), "cos(theta) < 0 is outside the domain of the origin"
    margins = T.domain_margins([0, 0, 0, 0])
    assert np.all(margins > 0), f"margins are positive inside: {margins}"


def test_the_transform_is_cached():
    car = nh.models.kinematic_car()
    assert chained_transform(car) is chained_transform(nh.models.kinematic_car()), "built once per system"


@pytest.mark.parametrize(
    "make, order",
    [
        (nh.models.unicycle, (2, 0, 1)),
        (nh.models.unicycle, (1, 2, 0)),
        (lambda: nh.models.kinematic_car(wheelbase=1.3), (2, 3, 1, 0)),
        (lambda: nh.models.car_with_trailer(wheelbase=1.0, hitch=0.8), (4, 0, 2, 3, 1)),
    ],
    ids=["unicycle (theta, x, y)", "unicycle (y, theta, x)", "car (theta, phi, y, x)", "trailer permuted"],
)
def test_any_state_order_gives_the_same_chained_coordinates(make, order):
    """Reordering the states is a relabelling: the permuted system converts, its push-forward holds, and its
    chained coordinates are those of the model as functions of the named states, up to the sign of the
    chain (the search may meet -h2 first: (x1, -x2, ..., -xn) is chained coordinates as well)."""
    model = make()
    T0 = chained_transform(model)
    T = chained_transform(permuted(model, order, f"{model.name} permuted {order}"))
    Q = domain_states(T, 60, seed=11)
    assert len(Q) == 60 and T.push_forward_gap(Q) < 1e-10, f"push-forward gap {T.push_forward_gap(Q):.3g}"
    assert np.max(np.abs(T.from_chained(T.to_chained(Q)) - Q)) < 1e-9, "round trip in the permuted order"
    back = np.empty_like(Q)
    back[:, list(order)] = Q  # the same configurations in the model's order
    x, x0 = T.to_chained(Q), T0.to_chained(back)
    sign = 1.0 if np.allclose(x[:, 1:], x0[:, 1:], atol=1e-10) else -1.0
    same = np.allclose(x[:, 0], x0[:, 0], atol=1e-10) and np.allclose(x[:, 1:], sign * x0[:, 1:], atol=1e-10)
    assert same, "the chained coordinates must not depend on the state order (but for the chain's sign)"


def test_mixed_inputs_get_a_feedback_transformation():
    """Neither input alone drives a generator that the chained form accepts with f2 = the other: the car
    with inputs (v + w, v - w) converts through a feedback, and beta undoes the mixing."""
    car = nh.models.kinematic_car()
    g1, g2 = car.fields
    mixed = nh.DriftlessSystem(car.states, [g1 + g2, g1 - g2], parameters=car.parameters, name="car, mixed")
    T = chained_transform(mixed)
    assert T.choice.startswith("feedback"), f"expected a feedback transformation; got {T.choice!r}"
    Q = domain_states(T, 60, seed=12)
    assert T.push_forward_gap(Q) < 1e-10, f"push-forward gap {T.push_forward_gap(Q):.3g}"
    plain = chained_transform(car)
    assert np.allclose(T.to_chained(Q), plain.to_chained(Q), atol=1e-10), "the same coordinates as the car's"
    V = np.random.default_rng(13).uniform(-1, 1, (len(Q), 2))
    car_inputs = np.column_stack([V[:, 0] + V[:, 1], V[:, 0] - V[:, 1]])  # (v, w) of the plain car
    assert np.allclose(T.inputs_to_chained(Q, V), plain.inputs_to_chained(Q, car_inputs), atol=1e-9), (
        "beta of the mixed inputs must be beta of the car composed with the mixing"
    )
