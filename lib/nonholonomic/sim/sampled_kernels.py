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

from .cache import load_or_build
from .closed_loop_kernels import _Holder, _reference_key
from .codegen import kernel_source, module_source

__all__ = ["N_INPUTS", "PLANT_PARAMETERS", "CompiledSampledLoop", "compiled_sampled_loop"]

#: Every plant of the book has four inputs.
N_INPUTS = 4
#: The plant kernel's parameters: the held input, then the current.
PLANT_PARAMETERS = ("w1", "w2", "w3", "w4", "c_x", "c_y", "c_z")


@dataclass(frozen=True)
class CompiledSampledLoop:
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
    >>> from nonholonomic.control.controllers import ApproximateLinearization
    >>> from nonholonomic.sim import CHAINED
    >>> from nonholonomic.control.trajectories import sinusoid
    >>> loop = compiled_sampled_loop(ApproximateLinearization(), CHAINED, sinusoid())
    >>> loop.n, loop.plant_event_descriptions
    (6, ())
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
    gain_names: tuple[str, ...]
    reference_parameter_names: tuple[str, ...]
    law_event_descriptions: tuple[str, ...]
    law_event_kinds: tuple[str, ...]
    plant_event_descriptions: tuple[str, ...]

    @property
    def n(self) -> int:
        return self.n_plant + self.n_compensator


def _generate(controller, plant, reference) -> tuple[str, dict]:
    from ..control.controllers.base import CHAINED_STATES, SIGNALS
    from ..control.trajectories import SIGNAL_NAMES, TIME
    from ..forms import auv_chained
    from .closed_loop_kernels import _event_kind

    model = plant.model()
    signal_symbols = [SIGNALS[name] for name in SIGNAL_NAMES]
    if reference is None:
        signal_values = sp.zeros(len(SIGNAL_NAMES), 1)
        reference_parameters: tuple[sp.Symbol, ...] = ()
    else:
        signal_values = reference.signal_expressions
        reference_parameters = tuple(reference.parameters)
    to_reference = dict(zip(signal_symbols, signal_values))
    u_law, xi_dot = controller.law()
    xi = controller.compensator_symbols
    at_plant = dict(zip(CHAINED_STATES, model.chained_state))
    u = u_law.xreplace(at_plant).xreplace(to_reference)
    xi_dot = xi_dot.xreplace(at_plant).xreplace(to_reference)
    w = sp.Matrix(sp.symbols("w1:5", real=True))
    current = sp.Matrix(sp.symbols("c_x c_y c_z", real=True))
    if plant.key == "original":
        T = auv_chained()
        physical = T.beta_inverse * u  # the plant's states are T.states
        velocity = T.system.G * w + sp.Matrix.vstack(current, sp.zeros(3, 1))
        input_names = ("v", "wx", "wy", "wz")
    else:
        physical = u
        velocity = model.velocity.xreplace(dict(zip(model.inputs, w)))
        input_names = ("u1", "u2", "u3", "u4")
    law_out = sp.Matrix.vstack(physical, xi_dot) if xi else physical
    law_events = []
    for e in controller.events():
        expression = e.expression.xreplace(at_plant).xreplace(to_reference)
        if expression.free_symbols:
            law_events.append((expression, e.description, _event_kind(e.description)))
    gain_symbols = tuple(controller.gain_values())
    parameters = (*gain_symbols, *reference_parameters)
    states = (*model.states, *xi)
    plant_parameters = (*w, *current)
    law_event_matrix = sp.Matrix([e[0] for e in law_events]) if law_events else sp.zeros(0, 1)
    plant_event_matrix = sp.Matrix([e.expression for e in model.events]) if model.events else sp.zeros(0, 1)
    kernels = {
        "law": kernel_source("law", law_out, time=TIME, states=states, parameters=parameters),
        "law_events": kernel_source(
            "law_events", law_event_matrix, time=TIME, states=states, parameters=parameters
        ),
        "plant": kernel_source(
            "plant", velocity, time=None, states=model.states, parameters=plant_parameters
        ),
        "plant_events": kernel_source(
            "plant_events", plant_event_matrix, time=None, states=model.states, parameters=plant_parameters
        ),
    }
    source = module_source(
        kernels,
        header=f"Generated by nonholonomic: sampled-data {controller.name} on the {plant.key} plant "
        f"({'origin' if reference is None else reference.name}). Do not edit.",
    )
    layout = {
        "state_names": [str(s) for s in states],
        "n_plant": len(model.states),
        "n_compensator": len(xi),
        "input_names": list(input_names),
        "gain_names": [s.name for s in gain_symbols],
        "reference_parameter_names": [str(s) for s in reference_parameters],
        "law_event_descriptions": [e[1] for e in law_events],
        "law_event_kinds": [e[2] for e in law_events],
        "plant_event_descriptions": [e.description for e in model.events],
    }
    return source, layout


@cache
def _compiled(key: str, controller_factory, plant, reference_factory) -> CompiledSampledLoop:
    from .dop853 import Kernel

    module, layout = load_or_build(key, lambda: _generate(controller_factory(), plant, reference_factory()))
    return CompiledSampledLoop(
        law=Kernel(module.law),
        law_events=Kernel(module.law_events),
        plant=Kernel(module.plant),
        plant_events=Kernel(module.plant_events),
        plant_key=plant.key,
        n_plant=int(layout["n_plant"]),
        n_compensator=int(layout["n_compensator"]),
        state_names=tuple(layout["state_names"]),
        input_names=tuple(layout["input_names"]),
        gain_names=tuple(layout["gain_names"]),
        reference_parameter_names=tuple(layout["reference_parameter_names"]),
        law_event_descriptions=tuple(layout["law_event_descriptions"]),
        law_event_kinds=tuple(layout["law_event_kinds"]),
        plant_event_descriptions=tuple(layout["plant_event_descriptions"]),
    )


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
    ref_key = _reference_key(reference)
    key = f"sampled-loop|{controller.structure_key!r}|{plant.key}|{ref_key}"
    return _compiled(
        key, _Holder(repr(controller.structure_key), controller), plant, _Holder(ref_key, reference)
    )
