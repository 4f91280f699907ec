"""Kinematic controllers on the dynamic torpedo: outer kinematic law, inner loop, one compiled closed loop.

The outer loop is any chapter-4 controller (:mod:`nonholonomic.control.controllers`) evaluated at the
torpedo's
measured pose ``eta`` as if it were the kinematic AUV's state ``q``: its chained input ``u`` goes through
the input map ``beta(q)^-1`` to the commanded kinematic inputs ``(v, omega_x, omega_y, omega_z)``.  The
inner loop (:mod:`~nonholonomic.dynamics.inner_loop`) turns them into fin and propeller commands, and the
torpedo's dynamics (:func:`~nonholonomic.dynamics.rhs.torpedo_model`) close the loop.

Everything runs in one compiled kernel.  The outer law is generated from sympy exactly as the kinematic
closed loops are (:mod:`nonholonomic.sim.closed_loop_kernels`), as a kernel ``command(t, y, p, out)``
that returns the commanded inputs for the measured state and time; the composition with the inner loop
and the model is a short template in the same generated module, cached on disk.

State of the loop: the torpedo's 17 states, the controller's compensator (dynamic extension: 2), the
inner loop's 4 integrators.  Parameters: the torpedo's vector (offset 0, as
:func:`~nonholonomic.dynamics.rhs.parameter_vector`), the inner loop's, then the controller's gains and
the reference's parameters.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import sympy as sp

from ..sim.cache import CompiledKernels
from ..sim.closed_loop_kernels import LawParameters
from .inner_loop import N_INNER
from .rhs import N_PARAMETERS, N_STATES

__all__ = ["OBSERVATION_NAMES", "CompiledKinematicLoop", "compiled_kinematic_loop"]

#: What the ``observe`` kernel reports, in order.
OBSERVATION_NAMES = (
    "v_c", "wx_c", "wy_c", "wz_c",
    "cmd_top", "cmd_bottom", "cmd_starboard", "cmd_port", "cmd_rpm", "saturated",
    "x_d", "y_d", "z_d", "phi_d", "theta_d", "psi_d", "v_d", "wx_d", "wy_d", "wz_d",
)  # fmt: skip
INNER_OFFSET = N_PARAMETERS
OUTER_OFFSET = N_PARAMETERS + N_INNER

_TEMPLATE = """
from nonholonomic.dynamics.inner_loop import inner_commands
from nonholonomic.dynamics.rhs import torpedo_model

_Z = {z}  # first inner-loop integrator


@numba.njit("{signature}", cache=True, fastmath=False, error_model="numpy")
def rhs(t, y, p, out):
    # out is scratch for the commanded inputs before it receives the derivative
    command(t, y, p, out)
    c0, c1, c2, c3 = out[0], out[1], out[2], out[3]
{read_xi}
    k = inner_commands(y, p, {inner}, c0, c1, c2, c3, y[_Z], y[_Z + 1], y[_Z + 2], y[_Z + 3])
    torpedo_model(y, p, k[0], k[1], k[2], k[3], k[4], out)
{write_xi}
    out[_Z] = k[5]
    out[_Z + 1] = k[6]
    out[_Z + 2] = k[7]
    out[_Z + 3] = k[8]


@numba.njit("{signature}", cache=True, fastmath=False, error_model="numpy")
def observe(t, y, p, out):
    reference(t, y, p, out)
    r0, r1, r2, r3, r4 = out[0], out[1], out[2], out[3], out[4]
    r5, r6, r7, r8, r9 = out[5], out[6], out[7], out[8], out[9]
    command(t, y, p, out)
    c0, c1, c2, c3 = out[0], out[1], out[2], out[3]
    k = inner_commands(y, p, {inner}, c0, c1, c2, c3, y[_Z], y[_Z + 1], y[_Z + 2], y[_Z + 3])
    out[0], out[1], out[2], out[3] = c0, c1, c2, c3
    out[4], out[5], out[6], out[7], out[8], out[9] = k[0], k[1], k[2], k[3], k[4], k[9]
    out[10], out[11], out[12], out[13], out[14] = r0, r1, r2, r3, r4
    out[15], out[16], out[17], out[18], out[19] = r5, r6, r7, r8, r9
"""


@dataclass(frozen=True)
class CompiledKinematicLoop(CompiledKernels, LawParameters):
    """The kernels of one outer-law structure on the torpedo, and their layout.

    Built by :func:`compiled_kinematic_loop`.  The state of the loop is the torpedo's 17 states, the
    controller's compensator and the inner loop's 4 integrators (:attr:`n` in all); the parameter vector
    is the torpedo's, the inner loop's, the gains, then the reference's parameters.

    Parameters
    ----------
    rhs : Kernel
        ``rhs(t, y, p, out)``: the closed loop's derivative.
    events : Kernel
        ``events(t, y, p, out)``: the singular quantities of the plant and the law (stop at zero).
    observe : Kernel
        ``observe(t, y, p, out)``: the signals of :data:`OBSERVATION_NAMES`.
    command : Kernel
        ``command(t, y, p, out)``: the outer law alone (the commanded ``(v, omega_x, omega_y, omega_z)``
        then the compensator's derivative, at the loop's state); the sampled-data loop of
        :mod:`~nonholonomic.dynamics.sampled_loop` evaluates it at the samples.
    n_compensator : int
        Number of compensator states of the outer law.
    gain_names : tuple of str
        Names of the controller's gains, in the order of the parameter vector.
    reference_parameter_names : tuple of str
        Names of the reference's parameters, after the gains.
    event_descriptions : tuple of str
        What each event means, in the order of ``events``.

    Examples
    --------
    >>> import nonholonomic as nh
    >>> from nonholonomic.dynamics import torpedo_reference
    >>> law = nh.controllers.ApproximateLinearization(poles=[-0.5] * 6)
    >>> loop = compiled_kinematic_loop(law, torpedo_reference(1.5, 3.0, 60.0))
    >>> loop.n, loop.n_compensator, loop.gain_names
    (21, 0, ('k1', 'k2', 'k3', 'k4', 'k5', 'k6'))
    >>> loop.reference_parameter_names
    ('V', 'a', 'lam', 'depth')
    >>> loop.event_descriptions[-1]
    'u_d1 = 0 (the scheduled gains k3/u_d1, k5/u_d1 blow up)'
    """

    command: object
    n_compensator: int

    @property
    def n(self) -> int:
        """Number of states of the loop."""
        return N_STATES + self.n_compensator + 4


def _generate(controller, reference) -> tuple[str, dict]:
    from ..control.trajectories import SIGNAL_BLOCKS, TIME
    from ..forms import auv_chained
    from ..sim.cache import library_fingerprint
    from ..sim.closed_loop_kernels import compose_law
    from ..sim.codegen import KERNEL_SIGNATURE, kernel_source, module_source
    from ..sim.plants import ORIGINAL

    model = ORIGINAL.model()
    T = auv_chained()
    law = compose_law(controller, model, reference)
    u, xi, xi_dot, signal_values = law.u, law.xi, law.xi_dot, law.signal_values
    v = T.beta_inverse * u  # the plant's states are T.states
    events = [(e.expression, e.description) for e in model.events] + [e[:2] for e in law.events]
    xd = sp.Matrix(signal_values[SIGNAL_BLOCKS["xd"]])
    ud = sp.Matrix(signal_values[SIGNAL_BLOCKS["ud"]])
    qd = T.inverse_map.xreplace(dict(zip(T.chained_states, xd)))
    vd = T.beta_inverse.xreplace(dict(zip(T.states, qd))) * ud
    # the loop's state: the torpedo's 17 (eta = q first), the compensator, 4 integrators
    placeholders = tuple(sp.Symbol(f"_s{i}", real=True) for i in range(6, N_STATES))
    states = (*model.states, *placeholders, *xi)
    unused = tuple(sp.Symbol(f"_p{i}", real=True) for i in range(OUTER_OFFSET))
    parameters = (*unused, *law.parameters)
    command = sp.Matrix.vstack(v, xi_dot) if xi else v
    event_matrix = sp.Matrix([e[0] for e in events]) if events else sp.zeros(0, 1)
    kernels = {
        "command": kernel_source("command", command, time=TIME, states=states, parameters=parameters),
        "events": kernel_source("events", event_matrix, time=TIME, states=states, parameters=parameters),
        "reference": kernel_source(
            "reference", sp.Matrix.vstack(qd, vd), time=TIME, states=states, parameters=parameters
        ),
    }
    header = (
        f"Generated by nonholonomic: {controller.name} on the dynamic torpedo ({law.reference_name}); "
        f"library {library_fingerprint()}. Do not edit."
    )
    z = N_STATES + len(xi)
    template = _TEMPLATE.format(
        z=z,
        signature=KERNEL_SIGNATURE,
        inner=INNER_OFFSET,
        read_xi="\n".join(f"    x{i} = out[{4 + i}]" for i in range(len(xi))) or "    pass",
        write_xi="\n".join(f"    out[{N_STATES + i}] = x{i}" for i in range(len(xi))) or "    pass",
    )
    source = module_source(kernels, header=header) + template
    layout = {
        "n_compensator": len(xi),
        **law.parameter_layout(),
        "event_descriptions": [e[1] for e in events],
    }
    return source, layout


@cache
def _compiled(key: str, holder) -> CompiledKinematicLoop:
    from ..sim.cache import load_kernels

    controller, reference = holder.value
    names = ("rhs", "events", "observe", "command")
    kernels = load_kernels(key, lambda: _generate(controller, reference), names)
    return CompiledKinematicLoop(**kernels)


def compiled_kinematic_loop(controller, reference) -> CompiledKinematicLoop:
    """The compiled loop of ``controller`` (outer) tracking ``reference`` (None: the origin) on the torpedo.

    Controllers of the same structure (gains aside) and references with the same expressions share one
    compiled loop.  The generated code is cached on disk (:mod:`nonholonomic.sim.cache`), so only the first
    call of a structure compiles.

    Parameters
    ----------
    controller : Controller
        The outer law (any of :mod:`nonholonomic.control.controllers`).
    reference : FlatReference or None
        The reference it tracks; None for point stabilization at the origin.  Only symbolic references
        can be compiled.

    Returns
    -------
    CompiledKinematicLoop

    Examples
    --------
    >>> import nonholonomic as nh
    >>> from nonholonomic.dynamics import torpedo_reference
    >>> slow = nh.controllers.ApproximateLinearization(poles=[-0.5] * 6)
    >>> fast = nh.controllers.ApproximateLinearization(poles=[-2.0] * 6)
    >>> ref = torpedo_reference(1.5, 3.0, 60.0)
    >>> compiled_kinematic_loop(slow, ref) is compiled_kinematic_loop(fast, ref)   # gains are parameters
    True
    """
    ref_key = "origin" if reference is None else repr(reference.structure_key)
    key = f"torpedo-kinematic-loop|{controller.structure_key!r}|{ref_key}"
    from ..sim.cache import StructureHolder

    return _compiled(key, StructureHolder(key, (controller, reference)))
