"""Generated, compiled closed loops: law o input map o plant, with the reference signals included.

:func:`compiled_closed_loop` returns a :class:`CompiledClosedLoop` for a controller, a plant and a
reference (or the origin).  On first use it composes the controller's law (sympy, on the chained state)
with the plant and with the reference's signal expressions, generates three scalar kernels (see
:mod:`nonholonomic.sim.codegen`) and compiles them with numba:

* ``rhs(t, y, p, out)``: the closed-loop derivative (plant and compensator states);
* ``events(t, y, p, out)``: the signed singular quantities of the plant and of the law;
* ``observe(t, y, p, out)``: everything a result reports, in the layout :data:`OBSERVATIONS`;
* ``signals(t, y, p, out)``: the 22 reference signals alone (horizon checks, compensator start values);

and, in a second module compiled on a batch's first use (``rhs_lanes`` and ``batch_outputs`` properties):

* ``rhs_lanes(t, Y, P, OUT)``: ``rhs`` for several rows of a batch at once (columns of ``Y``), for the
  lockstep integrator :mod:`nonholonomic.sim.dop853_lanes`;
* ``batch_outputs(t, y, p, out)``: the chained state, input and x_d alone (what a batch reports).

``p`` holds the controller's gains (saturation levels included) and then the reference's parameters, by
name, so new gains or a new amplitude never recompile.  Kernels are cached on disk; a fresh process that
asks for the same structure loads them without any symbolic work.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cache

import numpy as np
import sympy as sp

from .cache import CompiledKernels, StructureHolder, load_kernels
from .codegen import kernel_source, lane_kernel_source, module_source

__all__ = ["OBSERVATIONS", "CompiledClosedLoop", "LawParameters", "compiled_closed_loop", "structure_key"]

#: Blocks of the ``observe`` kernel's output, in order: name and width.
OBSERVATIONS: tuple[tuple[str, int], ...] = (
    ("chained_state", 6),  # x
    ("chained_input", 4),  # u
    ("signals", 22),  # the reference signals (zeros for point stabilization)
    ("original_state", 6),  # q (phi not wrapped)
    ("original_input", 4),  # v = beta(q)^-1 u
    ("domain", 3),  # cos psi, cos theta, 1 + trace R at q
    ("reference_original_state", 6),  # q_d
    ("reference_original_input", 4),  # v_d
    ("reference_domain", 3),  # the same margins at q_d
)


def _slices() -> dict[str, slice]:
    out, start = {}, 0
    for name, width in OBSERVATIONS:
        out[name] = slice(start, start + width)
        start += width
    return out


OBSERVATION_SLICES: dict[str, slice] = _slices()
N_OBSERVATIONS = sum(width for _, width in OBSERVATIONS)


def structure_key(controller, plant, reference) -> str:
    """What determines the generated code: controller structure, plant and reference expressions.

    Parameters
    ----------
    controller : Controller
        Its ``structure_key`` (class and structure, not gains) counts.
    plant : Plant
        Its ``key`` counts.
    reference : FlatReference or None
        Its expressions count, not its parameter values; None is point stabilization.

    Examples
    --------
    >>> from nonholonomic.control.controllers import ApproximateLinearization
    >>> from nonholonomic.control.trajectories import sinusoid
    >>> from nonholonomic.sim.plants import CHAINED
    >>> key = structure_key(ApproximateLinearization(), CHAINED, sinusoid())
    >>> key.split("|")[:3]
    ['closed-loop', "('nonholonomic.control.controllers.approximate', 'ApproximateLinearization')", 'chained']
    >>> key == structure_key(ApproximateLinearization(poles=[-1.0] * 6), CHAINED, sinusoid(a=2.0))
    True
    >>> structure_key(ApproximateLinearization(), CHAINED, None).endswith("|origin")
    True
    """
    return f"closed-loop|{controller.structure_key!r}|{plant.key}|{reference_key(reference)}"


def reference_key(reference) -> str:
    return "origin" if reference is None else repr(reference.structure_key)


@dataclass(frozen=True)
class LawParameters:
    """The parameter layout of a loop generated from a controller's law: its gains, then the reference's
    parameters (see :func:`law_parameter_vector`).

    Attributes
    ----------
    gain_names : tuple of str
        The gains, by symbol name.
    reference_parameter_names : tuple of str
        The reference's parameters, after the gains.

    Examples
    --------
    Any layout orders a controller's gains and a reference's parameters; here only some of them:

    >>> from nonholonomic.control.controllers import ApproximateLinearization
    >>> from nonholonomic.control.trajectories import sinusoid
    >>> layout = LawParameters(gain_names=("k2", "k1"), reference_parameter_names=("omega",))
    >>> layout.parameter_vector(ApproximateLinearization(poles=[-1.0] * 6), sinusoid(omega=3.0), None)
    array([2., 1., 3.])
    """

    gain_names: tuple[str, ...]
    reference_parameter_names: tuple[str, ...]

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Gains (by symbol name), then the reference's parameters: the names of :meth:`parameter_vector`."""
        return (*self.gain_names, *self.reference_parameter_names)

    def parameter_vector(
        self,
        controller,
        reference,
        reference_parameters: Mapping | None,
        *,
        where: str = "simulate_closed_loop",
        finite: bool = True,
    ) -> np.ndarray:
        """``p``: the controller's gains and the reference's parameters, in the kernels' order.

        Reference parameters are checked like arguments (real numbers; finite unless ``finite=False``, as
        for the rows of a batch, which fail on their own).

        Parameters
        ----------
        controller : Controller
            Gives the gains (by symbol name).
        reference : FlatReference or None
            Gives the default values of the reference's parameters.
        reference_parameters : mapping or None
            Overrides of the reference's parameters, by name.
        where : str, default "simulate_closed_loop"
            The function named in error messages.
        finite : bool, default True
            Refuse non-finite reference parameters.

        Examples
        --------
        >>> import nonholonomic as nh
        >>> a = nh.scenarios.scenario_a()  # the approximate linearization along sinusoid(1, pi)
        >>> loop = compiled_closed_loop(a.controller, nh.sim.CHAINED, a.reference)
        >>> loop.parameter_vector(a.controller, a.reference, {"a": 2.0}).round(4)  # k1..k6, a, omega
        array([2.    , 4.    , 4.    , 4.    , 4.    , 2.    , 2.    , 3.1416])
        >>> loop.parameter_vector(a.controller, a.reference, {"b": 2.0})
        Traceback (most recent call last):
        ...
        nonholonomic.core.errors.ArgumentError: simulate_closed_loop: reference_parameters must be ...
        """
        return law_parameter_vector(
            self, controller, reference, reference_parameters, where=where, finite=finite
        )


@dataclass(frozen=True)
class CompiledClosedLoop(CompiledKernels, LawParameters):
    """The compiled kernels of one closed-loop structure and their layout.

    Attributes
    ----------
    rhs, events, observe, signals : numba functions ``(t, y, p, out) -> None``
        The kernels of the module docstring.
    state_names : tuple of str
        Plant states, then compensator states.
    n_plant : int
        Number of plant states (the compensator's follow).
    event_descriptions, event_kinds : tuple of str
        One per event; kinds are ``"plant"``, ``"law"`` or ``"reference"``.
    gain_names, reference_parameter_names : tuple of str
        The two parts of :attr:`LawParameters.parameter_names` (gains, then the reference's parameters).

    Other Parameters
    ----------------
    _batch : callable
        ``() -> (rhs_lanes, batch_outputs)``: compiles the batch kernels on first use and returns them
        (set by :func:`compiled_closed_loop`; the default builds none).

    Examples
    --------
    Built by :func:`compiled_closed_loop`; a kernel is called as ``kernel(t, y, p, out)``:

    >>> import numpy as np
    >>> import nonholonomic as nh
    >>> a = nh.scenarios.scenario_a()
    >>> loop = compiled_closed_loop(a.controller, nh.sim.CHAINED, a.reference)
    >>> loop.n, loop.n_plant, loop.event_descriptions  # the chained form is defined everywhere
    (6, 6, ())
    >>> p, out = loop.parameter_vector(a.controller, a.reference, None), np.zeros(loop.n)
    >>> loop.rhs(0.0, np.array(a.initial_state), p, out)  # scenario A's start
    >>> out.round(4) + 0.0
    array([-1.    , -8.    , -3.1416, -8.    ,  0.    ,  0.    ])
    >>> loop.batch_outputs is not None  # the batch kernels, compiled when first asked for
    True
    """

    signals: object
    state_names: tuple[str, ...]
    n_plant: int
    event_kinds: tuple[str, ...]
    _batch: Callable[[], tuple] = field(default=lambda: (None, None), repr=False, compare=False)

    @property
    def rhs_lanes(self):
        """``rhs`` on the columns of ``Y`` (rows of a batch); compiled on first use."""
        return self._batch()[0]

    @property
    def batch_outputs(self):
        """What a batch reports at each output time (chained state, input, x_d); compiled on first use."""
        return self._batch()[1]

    @property
    def n(self) -> int:
        """Number of closed-loop states."""
        return len(self.state_names)


def law_parameter_vector(
    loop, controller, reference, reference_parameters: Mapping | None, *, where: str, finite: bool = True
) -> np.ndarray:
    """The controller's gains and the reference's parameters in the order of ``loop``'s kernels.

    ``loop`` is any compiled loop with ``gain_names`` and ``reference_parameter_names``.  Reference
    parameters are checked like arguments (real numbers; finite unless ``finite=False``, as for the rows of
    a batch, which fail on their own).
    """
    from ..core.errors import ArgumentError
    from ..core.validation import check_scalar

    gains = {s.name: float(v) for s, v in controller.gain_values().items()}
    missing = [g for g in loop.gain_names if g not in gains]
    if missing:  # pragma: no cover - the structure key rules this out
        raise ValueError(f"the controller has no gains {missing} expected by its compiled loop")
    values = [gains[g] for g in loop.gain_names]
    if loop.reference_parameter_names:
        ref = {str(k): float(v) for k, v in reference.parameters.items()}
        for key, value in (reference_parameters or {}).items():
            name = str(key)
            if name not in ref:
                expected = f"names of {reference.name}'s parameters {sorted(ref)}"
                raise ArgumentError(where, "reference_parameters", expected, received_text=repr(name))
            ref[name] = check_scalar(value, f"reference_parameters[{name!r}]", where=where, finite=finite)
        values += [ref[name] for name in loop.reference_parameter_names]
    elif reference_parameters:
        names = [str(k) for k in reference_parameters]
        what = "point stabilization has no reference" if reference is None else "it has none"
        raise ArgumentError(where, "reference_parameters", f"empty ({what})", received_text=repr(names))
    return np.array(values, dtype=float)


def _event_kind(description: str) -> str:
    return "reference" if description.startswith("u_d1 = 0") else "law"


@dataclass(frozen=True)
class ComposedLaw:
    """A controller's law on a plant's chained state, with a reference's signals substituted.

    The symbolic step every generated loop (continuous, sampled-data, the torpedo's outer loop) starts
    from; built by :func:`compose_law`.

    Attributes
    ----------
    u : sympy.Matrix
        The chained input in the plant's states, the compensator states, the time and the parameters.
    xi, xi_dot : tuple of sympy.Symbol, sympy.Matrix
        The compensator's states and their derivative (empty for a static law).
    events : list of (sympy.Expr, str, str)
        The law's singular quantities that are not constant: expression, description, kind
        (``"law"`` or ``"reference"``).
    signal_values : sympy.Matrix
        The 22 reference signals (zeros for point stabilization).
    gain_symbols, reference_parameters : tuple of sympy.Symbol
        The kernels' parameters: the gains, then the reference's parameters.
    reference_name : str
        The reference's name, ``"origin"`` for point stabilization (for the generated code's header).
    """

    u: sp.Matrix
    xi: tuple
    xi_dot: sp.Matrix
    events: list
    signal_values: sp.Matrix
    gain_symbols: tuple
    reference_parameters: tuple
    reference_name: str

    @property
    def parameters(self) -> tuple:
        """The gains then the reference's parameters."""
        return (*self.gain_symbols, *self.reference_parameters)

    def parameter_layout(self) -> dict[str, list[str]]:
        """The names of :attr:`parameters` in a layout: ``gain_names``, ``reference_parameter_names``."""
        return {
            "gain_names": [s.name for s in self.gain_symbols],
            "reference_parameter_names": [str(s) for s in self.reference_parameters],
        }

    def state_layout(self, model) -> dict:
        """The loop's states on ``model``'s plant in a layout: ``state_names`` (the plant's, then the
        compensator's), ``n_plant``, and the :meth:`parameter_layout`."""
        return {
            "state_names": [str(s) for s in (*model.states, *self.xi)],
            "n_plant": len(model.states),
            **self.parameter_layout(),
        }


def compose_law(controller, model, reference) -> ComposedLaw:
    """``controller``'s law at ``model``'s chained state along ``reference`` (None: the origin)."""
    from ..control.controllers.base import CHAINED_STATES, SIGNALS
    from ..control.trajectories import SIGNAL_NAMES

    if reference is None:
        signal_values = sp.zeros(len(SIGNAL_NAMES), 1)
        reference_parameters: tuple[sp.Symbol, ...] = ()
    else:
        signal_values = reference.signal_expressions
        reference_parameters = tuple(reference.parameters)
    to_reference = dict(zip([SIGNALS[name] for name in SIGNAL_NAMES], signal_values))
    u_law, xi_dot = controller.law()
    at_plant = dict(zip(CHAINED_STATES, model.chained_state))
    events = []
    for e in controller.events():
        expression = e.expression.xreplace(at_plant).xreplace(to_reference)
        if expression.free_symbols:
            events.append((expression, e.description, _event_kind(e.description)))
    return ComposedLaw(
        u=u_law.xreplace(at_plant).xreplace(to_reference),
        xi=tuple(controller.compensator_symbols),
        xi_dot=xi_dot.xreplace(at_plant).xreplace(to_reference),
        events=events,
        signal_values=signal_values,
        gain_symbols=tuple(controller.gain_values()),
        reference_parameters=reference_parameters,
        reference_name="origin" if reference is None else reference.name,
    )


def _observations(model, u: sp.Matrix, signal_values: sp.Matrix) -> sp.Matrix:
    """The ``observe`` kernel's expressions, in the layout of :data:`OBSERVATIONS`."""
    from ..control.trajectories import SIGNAL_BLOCKS
    from ..forms import auv_chained

    T = auv_chained()
    q = model.original_state
    q_of = dict(zip(T.states, q))
    guards = sp.Matrix([sp.cos(T.states[5]), sp.cos(T.states[4]), 1 + T.rotation.trace()])
    xd = sp.Matrix(signal_values[SIGNAL_BLOCKS["xd"]])
    ud = sp.Matrix(signal_values[SIGNAL_BLOCKS["ud"]])
    inverse = T.inverse_map.xreplace(dict(zip(T.chained_states, xd)))
    qd_of = dict(zip(T.states, inverse))
    return sp.Matrix.vstack(
        model.chained_state.xreplace({}),
        u,
        sp.Matrix(signal_values),
        q,
        T.beta_inverse.xreplace(q_of) * u,
        guards.xreplace(q_of),
        inverse,
        T.beta_inverse.xreplace(qd_of) * ud,
        guards.xreplace(qd_of),
    )


def _generate(controller, plant, reference, batch: bool = False) -> tuple[str, dict]:
    """The generated module: the kernels of one run, or (``batch``) the two a batch adds."""
    from ..control.trajectories import SIGNAL_BLOCKS, TIME

    model = plant.model()
    law = compose_law(controller, model, reference)
    u, xi, xi_dot, signal_values = law.u, law.xi, law.xi_dot, law.signal_values
    velocity = model.velocity.xreplace(dict(zip(model.inputs, u)))
    rhs = sp.Matrix.vstack(velocity, xi_dot) if xi else velocity
    events = [(e.expression, e.description, "plant") for e in model.events] + law.events
    event_matrix = sp.Matrix([e[0] for e in events]) if events else sp.zeros(0, 1)
    arguments = {"time": TIME, "states": (*model.states, *xi), "parameters": law.parameters}
    if batch:  # compiled on a batch's first use only: a single run never pays for them
        xd = sp.Matrix(signal_values[SIGNAL_BLOCKS["xd"]])
        outputs = sp.Matrix.vstack(model.chained_state, u, xd)
        kernels = {
            "rhs_lanes": lane_kernel_source("rhs_lanes", rhs, **arguments),
            "batch_outputs": kernel_source("batch_outputs", outputs, **arguments),
        }
    else:
        kernels = {
            "rhs": kernel_source("rhs", rhs, **arguments),
            "events": kernel_source("events", event_matrix, **arguments),
            "observe": kernel_source("observe", _observations(model, u, signal_values), **arguments),
            "signals": kernel_source("signals", sp.Matrix(signal_values), **arguments),
        }
    source = module_source(
        kernels,
        header=f"Generated by nonholonomic: {controller.name} on the {plant.key} plant "
        f"({law.reference_name}). Do not edit.",
    )
    layout = {
        **law.state_layout(model),
        "event_descriptions": [e[1] for e in events],
        "event_kinds": [e[2] for e in events],
    }
    return source, layout


@cache
def _compiled(key: str, controller: StructureHolder, plant, reference: StructureHolder) -> CompiledClosedLoop:
    build = lambda: _generate(controller(), plant, reference())  # noqa: E731
    kernels = load_kernels(key, build, ("rhs", "events", "observe", "signals"))
    return CompiledClosedLoop(
        **kernels,
        _batch=lambda: _batch_kernels(key, controller, plant, reference),
    )


@cache
def _batch_kernels(key: str, controller: StructureHolder, plant, reference: StructureHolder) -> tuple:
    build = lambda: _generate(controller(), plant, reference(), batch=True)  # noqa: E731
    kernels = load_kernels(key + "|batch", build, ("batch_outputs",), lane_names=("rhs_lanes",))
    return kernels["rhs_lanes"], kernels["batch_outputs"]


def compiled_closed_loop(controller, plant, reference) -> CompiledClosedLoop:
    """The compiled closed loop of ``controller`` on ``plant`` tracking ``reference`` (None: the origin).

    Controllers with the same structure (gains aside) and references with the same expressions
    (parameter values aside) share one compiled closed loop.

    Parameters
    ----------
    controller : Controller
        The feedback law.
    plant : Plant
        The plant (:data:`~nonholonomic.sim.plants.CHAINED`, ``ORIGINAL`` or ``POWER``).
    reference : FlatReference or None
        The reference tracked; None for point stabilization.

    Returns
    -------
    CompiledClosedLoop

    Examples
    --------
    >>> import numpy as np
    >>> from nonholonomic.control.controllers import ApproximateLinearization
    >>> from nonholonomic.control.trajectories import sinusoid
    >>> from nonholonomic.sim.plants import CHAINED
    >>> controller, reference = ApproximateLinearization(), sinusoid(a=1.0, omega=np.pi)
    >>> loop = compiled_closed_loop(controller, CHAINED, reference)
    >>> loop.state_names, loop.parameter_names
    (('x1', 'x2', 'x3', 'x4', 'x5', 'x6'), ('k1', 'k2', 'k3', 'k4', 'k5', 'k6', 'a', 'omega'))
    >>> compiled_closed_loop(ApproximateLinearization(poles=[-1.0] * 6), CHAINED, sinusoid(a=2.0)) is loop
    True
    """
    return _compiled(
        structure_key(controller, plant, reference),
        StructureHolder(repr(controller.structure_key), controller),
        plant,
        StructureHolder(reference_key(reference), reference),
    )

