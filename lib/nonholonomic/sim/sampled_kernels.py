"""Generated kernels of a *sampled-data* loop: the controller's law and the plant, kept apart.

The continuous closed loop of :mod:`nonholonomic.sim.closed_loop_kernels` composes law and plant into one
right-hand side.  A digital controller does not: at each sample it reads a (noisy, possibly delayed)
measurement, computes an input and holds it while the plant moves.  :func:`compiled_sampled_loop` returns
the compiled pieces that loop needs:

* ``law(t, z, p, out)``: ``z`` = measured plant state then compensator state; ``out`` = the plant's
  *physical* input (``v = beta(q)^-1 u`` for the original AUV, ``u`` for the chained and power plants),
  then the compensator's derivative.  ``p`` = the controller's gains then the reference's parameters
  (the layout of :class:`~nonholonomic.sim.closed_loop_kernels.CompiledClosedLoop`).
* ``law_events(t, z, p, out)``: the law's singular quantities at the measurement (``zeta1 = 0``...).
* ``plant(t, y, p, out)``: ``y`` = plant state; ``p`` = the applied input (4 entries) then the current
  ``(c_x, c_y, c_z)`` (a world-frame velocity added to the original AUV's position; unused for the
  chained and power plants, which have no world frame).
* ``plant_events(t, y, p, out)``: the plant's singular quantities (cos theta, cos psi, 1 + trace R).

Like every generated kernel they are cached on disk and shared by structure (gains, reference parameters,
inputs and currents are parameters, never compiled in).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import sympy as sp

from .cache import StructureHolder, load_kernels
from .closed_loop_kernels import LawParameters, compose_law, reference_key
from .codegen import kernel_source, module_source

__all__ = ["N_INPUTS", "PLANT_PARAMETERS", "CompiledSampledLoop", "compiled_sampled_loop"]

#: Every plant of the book has four inputs.
N_INPUTS = 4
#: The plant kernel's parameters: the held input, then the current.
PLANT_PARAMETERS = ("w1", "w2", "w3", "w4", "c_x", "c_y", "c_z")


@dataclass(frozen=True)
class CompiledSampledLoop(LawParameters):
    """The compiled kernels of one sampled-data loop structure and their layout.

    Parameters
    ----------
    law, law_events, plant, plant_events : Kernel
        The compiled kernels of the module docstring.
    plant_key : str
    n_plant, n_compensator : int
        Numbers of plant and compensator states.
    state_names, input_names : tuple of str
        Plant then compensator states; the plant's physical inputs.
    gain_names, reference_parameter_names : tuple of str
        The law's parameter layout (gains, then the reference's parameters).
    law_event_descriptions, law_event_kinds, plant_event_descriptions : tuple of str
        What each singular quantity means (kinds: ``"law"`` or ``"reference"``).

    Examples
    --------
    The law reads the measured state and returns the input it holds; at scenario A's start it is the
    chained input of the continuous loop:

    >>> import numpy as np
    >>> import nonholonomic as nh
    >>> a = nh.scenarios.scenario_a()
    >>> loop = compiled_sampled_loop(a.controller, nh.sim.CHAINED, a.reference)
    >>> loop.n, loop.plant_event_descriptions, loop.input_names
    (6, (), ('u1', 'u2', 'u3', 'u4'))
    >>> u = np.empty(4)
    >>> loop.law(0.0, np.array(a.initial_state), loop.parameter_vector(a.controller, a.reference, None), u)
    >>> u
    array([-1., -8., -8.,  0.])
    """

    law: object
    law_events: object
    plant: object
    plant_events: object
    plant_key: str
    n_plant: int
    n_compensator: int
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    law_event_descriptions: tuple[str, ...]
    law_event_kinds: tuple[str, ...]
    plant_event_descriptions: tuple[str, ...]

    @property
    def n(self) -> int:
        return self.n_plant + self.n_compensator


def _plant_side(plant, model, u: sp.Matrix, w: sp.Matrix, current: sp.Matrix) -> tuple:
    """``(physical, velocity, input_names)``: the law's chained input ``u`` as the plant's physical input,
    the plant's velocity under the held input ``w`` and the current, and the physical inputs' names."""
    if plant.key != "original":
        return u, model.velocity.xreplace(dict(zip(model.inputs, w))), ("u1", "u2", "u3", "u4")
    from ..forms import auv_chained

    T = auv_chained()  # the original plant's states are T.states
    velocity = T.system.G * w + sp.Matrix.vstack(current, sp.zeros(3, 1))
    return T.beta_inverse * u, velocity, ("v", "wx", "wy", "wz")


def _generate(controller, plant, reference) -> tuple[str, dict]:
    """The generated module of the four kernels of the module docstring, and its layout."""
    from ..control.trajectories import TIME

    model = plant.model()
    law = compose_law(controller, model, reference)
    w = sp.Matrix(sp.symbols("w1:5", real=True))
    current = sp.Matrix(sp.symbols("c_x c_y c_z", real=True))
    physical, velocity, input_names = _plant_side(plant, model, law.u, w, current)
    law_out = sp.Matrix.vstack(physical, law.xi_dot) if law.xi else physical
    law_events = sp.Matrix([e[0] for e in law.events]) if law.events else sp.zeros(0, 1)
    plant_events = sp.Matrix([e.expression for e in model.events]) if model.events else sp.zeros(0, 1)
    at_law = {"time": TIME, "states": (*model.states, *law.xi), "parameters": law.parameters}
    at_plant = {"time": None, "states": model.states, "parameters": (*w, *current)}
    kernels = {
        "law": kernel_source("law", law_out, **at_law),
        "law_events": kernel_source("law_events", law_events, **at_law),
        "plant": kernel_source("plant", velocity, **at_plant),
        "plant_events": kernel_source("plant_events", plant_events, **at_plant),
    }
    source = module_source(
        kernels,
        header=f"Generated by nonholonomic: sampled-data {controller.name} on the {plant.key} plant "
        f"({law.reference_name}). Do not edit.",
    )
    layout = {
        **law.state_layout(model),
        "n_compensator": len(law.xi),
        "input_names": list(input_names),
        "law_event_descriptions": [e[1] for e in law.events],
        "law_event_kinds": [e[2] for e in law.events],
        "plant_event_descriptions": [e.description for e in model.events],
    }
    return source, layout


@cache
def _compiled(
    key: str, controller: StructureHolder, plant, reference: StructureHolder
) -> CompiledSampledLoop:
    build = lambda: _generate(controller(), plant, reference())  # noqa: E731
    kernels = load_kernels(key, build, ("law", "law_events", "plant", "plant_events"))
    return CompiledSampledLoop(plant_key=plant.key, **kernels)


def compiled_sampled_loop(controller, plant, reference) -> CompiledSampledLoop:
    """The compiled sampled-data kernels of ``controller`` on ``plant`` tracking ``reference`` (None: origin).

    Parameters
    ----------
    controller : Controller
    plant : Plant
    reference : FlatReference or None

    Examples
    --------
    >>> from nonholonomic.control.controllers import DynamicExtension
    >>> from nonholonomic.sim import ORIGINAL
    >>> from nonholonomic.control.trajectories import sinusoid
    >>> loop = compiled_sampled_loop(DynamicExtension(), ORIGINAL, sinusoid())
    >>> loop.n_plant, loop.n_compensator, loop.input_names
    (6, 2, ('v', 'wx', 'wy', 'wz'))
    """
    ref_key = reference_key(reference)
    key = f"sampled-loop|{controller.structure_key!r}|{plant.key}|{ref_key}"
    controller_holder = StructureHolder(repr(controller.structure_key), controller)
    return _compiled(key, controller_holder, plant, StructureHolder(ref_key, reference))
