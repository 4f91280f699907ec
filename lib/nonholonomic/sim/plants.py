"""The plants a chained-form controller can drive: objects, not strings.

A plant says, symbolically, what its state is, how the chained state ``x`` is computed from it, how its
state moves under the chained inputs ``u`` (through the verified input maps), where it is singular, and how
to read the AUV's own state ``q`` and inputs ``v`` from a run.  :data:`CHAINED`, :data:`ORIGINAL` and
:data:`POWER` are the three plants of Chapter 4; :func:`as_plant` also accepts their names.

* ``CHAINED``: the chained form (3.24), ``x' = F(x) u``.
* ``ORIGINAL``: the AUV (3.11), ``q' = G(q) beta(q)^{-1} u`` with u computed at ``x = Phi(q)``.
* ``POWER``: the power form (4.38), ``y' = u, z1' = y1 u2, z2' = y1 u3``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import sympy as sp

__all__ = ["CHAINED", "ORIGINAL", "PLANTS", "POWER", "Plant", "PlantEvent", "PlantModel", "as_plant"]


@dataclass(frozen=True)
class PlantEvent:
    """A singular quantity ``expression`` of the plant (the run stops where it reaches the margin).

    Parameters
    ----------
    expression : sympy.Expr
        The quantity, in the plant's states; the plant is singular where it vanishes.
    description : str
        The sentence a stopped run's message uses.

    Examples
    --------
    >>> [event.description for event in ORIGINAL.model().events][1:]
    ['cos(psi) = 0 (the chained coordinates are undefined)', '1 + trace R = 0 (x6 is undefined)']
    >>> ORIGINAL.model().events[0].expression
    cos(theta)
    """

    expression: sp.Expr
    description: str


@dataclass(frozen=True)
class PlantModel:
    """The symbolic plant, written in the chained symbols ``x1..x6`` (``CHAINED_STATES``).

    Attributes
    ----------
    states : tuple of sympy.Symbol
    chained_state : sympy.Matrix
        ``x`` as a function of the plant state.
    velocity : sympy.Matrix
        The plant's state derivative, linear in the chained-input symbols ``inputs``.
    inputs : tuple of sympy.Symbol
        Placeholders for the chained inputs u1..u4 in ``velocity``.
    original_state : sympy.Matrix
        The AUV state ``q`` as a function of the plant state.
    events : tuple of PlantEvent
        The plant's singular quantities (none for the chained and power forms, defined everywhere).
    state_units : tuple of str
        The unit of each state ("m", "rad" or "" for a dimensionless coordinate), for plot labels.

    Examples
    --------
    >>> model = CHAINED.model()
    >>> model.states, model.state_units
    ((x1, x2, x3, x4, x5, x6), ('m', '', 'm', '', 'm', ''))
    >>> model.velocity.T  # the chained form (3.24) in the placeholder inputs
    Matrix([[_u1, _u2, _u1*x2, _u3, _u1*x4, _u4]])
    """

    states: tuple[sp.Symbol, ...]
    chained_state: sp.Matrix
    velocity: sp.Matrix
    inputs: tuple[sp.Symbol, ...]
    original_state: sp.Matrix
    events: tuple[PlantEvent, ...]
    state_units: tuple[str, ...]


@dataclass(frozen=True)
class Plant:
    """A plant of Chapter 4, named by ``key`` (``"chained"``, ``"original"`` or ``"power"``).

    Parameters
    ----------
    key : str
        The plant's name, which selects its symbolic model.
    description : str
        What it is, for reports.

    Examples
    --------
    >>> str(POWER), POWER.description, as_plant("power") is POWER
    ('power', "the AUV's power form (4.38)", True)
    """

    key: str
    description: str

    def model(self) -> PlantModel:
        """The symbolic plant (derived once per process).

        Examples
        --------
        >>> ORIGINAL.model().states
        (x, y, z, phi, theta, psi)
        >>> ORIGINAL.model() is ORIGINAL.model()
        True
        """
        return _model(self.key)

    def __str__(self) -> str:
        return self.key


CHAINED = Plant("chained", "the AUV's chained form (3.24)")
ORIGINAL = Plant("original", "the AUV (3.11) driven through the input map beta(q)^-1")
POWER = Plant("power", "the AUV's power form (4.38)")
PLANTS: dict[str, Plant] = {p.key: p for p in (CHAINED, ORIGINAL, POWER)}


def as_plant(plant: Plant | str) -> Plant:
    """A :class:`Plant` from a plant or its name.

    Parameters
    ----------
    plant : Plant or str
        A plant, or one of the keys of :data:`PLANTS`.

    Examples
    --------
    >>> as_plant("original") is ORIGINAL
    True
    >>> as_plant("boat")
    Traceback (most recent call last):
    ...
    ValueError: plant must be one of ('chained', 'original', 'power') or a Plant; got 'boat'
    """
    if isinstance(plant, Plant):
        return plant
    if isinstance(plant, str) and plant in PLANTS:
        return PLANTS[plant]
    raise ValueError(f"plant must be one of {tuple(PLANTS)} or a Plant; got {plant!r}")


@cache
def _model(key: str) -> PlantModel:
    from ..control.controllers.base import CHAINED_STATES
    from ..forms import auv_chained, chained_form, chained_to_power, power_form

    by_name = {s.name: s for s in CHAINED_STATES}
    x = sp.Matrix(CHAINED_STATES)
    u = tuple(sp.symbols("_u1:5", real=True))
    T = auv_chained()
    # q as a function of the chained state (the closed-form inverse), in the library's chained symbols
    inverse = T.inverse_map.xreplace({s: by_name[s.name] for s in T.chained_states})
    if key == "chained":
        chained = chained_form((2, 2, 1))
        F = chained.G.xreplace({s: by_name[s.name] for s in chained.states})
        return PlantModel(
            tuple(CHAINED_STATES), x, F * sp.Matrix(u), u, inverse, (), ("m", "", "m", "", "m", "")
        )
    if key == "power":
        P = chained_to_power((2, 2, 1))
        system = power_form((2, 2, 1))
        states = tuple(system.states)
        x_of_state = P.inverse_map.xreplace(dict(zip(P.power.states, states)))
        return PlantModel(
            states,
            x_of_state,
            system.G * sp.Matrix(u),
            u,
            inverse.xreplace(dict(zip(CHAINED_STATES, x_of_state))),
            (),
            ("m", "", "", "", "m", "m"),
        )
    states = tuple(T.states)
    _, _, _, phi, theta, psi = states
    events = (
        PlantEvent(sp.cos(theta), "cos(theta) = 0 (gimbal lock: the AUV model is undefined)"),
        PlantEvent(sp.cos(psi), "cos(psi) = 0 (the chained coordinates are undefined)"),
        PlantEvent(1 + T.rotation.trace(), "1 + trace R = 0 (x6 is undefined)"),
    )
    return PlantModel(
        states,
        T.map,
        T.system.G * T.beta_inverse * sp.Matrix(u),
        u,
        sp.Matrix(states),
        events,
        ("m", "m", "m", "rad", "rad", "rad"),
    )
