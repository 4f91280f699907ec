"""Open-loop steering of chained forms, and of every system that converts to one (Murray and Sastry 1993).

:func:`steer` plans inputs that take a system from ``q0`` to ``qf`` in time T.  The plan is made on the
chained form ``x = Phi(q)``, ``u = beta(q) v`` (single generator x1, chains of lengths L_j)

    x1' = u1,   (top of chain j)' = w_j,   (level k of chain j)' = (level k-1) u1,

where, once u1(t) is fixed, every chain is a *linear* system in its own input w_j: its final state is an
affine function of the coefficients of w_j, computed exactly (:class:`~nonholonomic.planning.series.Series`:
polynomials times harmonics, integrated in closed form).  The three methods of :data:`METHODS`:

* ``"sinusoids"`` (Murray-Sastry): first constant inputs bring x1 and the chain tops to their targets; then
  step k = 1, 2, ... uses ``u1 = a sin(omega t)``, ``w_j = b_j cos(k omega t)`` over one period, which
  returns x1 and all levels above k and moves level k by ``b_j (a / 2 omega)^k (2 pi / omega) / k!``
  (levels below k move too, and later steps fix them; :func:`sinusoid_gain`).  ``a`` balances the two
  inputs (``a = |b|``).
* ``"piecewise"``: inputs constant on equal sub-intervals; u1 constant (or out and back when x1 returns to
  its start), the w_j values of minimum norm that land exactly.
* ``"polynomial"``: u1 a polynomial (constant, plus ``(1 - 2t/T)`` when x1 must go out and back), and
  ``w_j(t) = sum_m c_m (s(T) - s(t))^m / m!`` with ``s = int u1``: the minimum-L2 chain inputs for that u1
  (the controllability Gramian of the chain, a polynomial in t).

Steps or segments with nothing to do are skipped.  The plan lands on ``Phi(qf)`` exactly in the chained
coordinates (to round-off); the system's inputs are ``v(t) = beta(q(t))^{-1} u(t)`` along the planned
``q(t) = Phi^{-1}(x(t))``.  Integrating the system with them from q0 lands on qf to integration accuracy
(the tests check 1e-6).  :meth:`Plan.input_expression` gives the same inputs as a sympy column that the
compiled integrator of :func:`nonholonomic.sim.simulation.simulate` accepts; :meth:`Plan.simulate` integrates
the system segment by segment, so that no integrator step straddles a jump of the inputs.

Examples
--------
Parallel parking of the kinematic car: one metre to the left, same heading, straight wheels.

>>> import numpy as np
>>> import nonholonomic as nh
>>> car = nh.models.kinematic_car(wheelbase=1.0)
>>> plan = steer(car, [0, 0, 0, 0], [0, 1.0, 0, 0], 12.0, method="sinusoids")
>>> bool(np.abs(plan.states([12.0])[0] - [0, 1, 0, 0]).max() < 1e-9)
True
>>> run = nh.simulation.simulate(car, [0, 0, 0, 0], 12.0, plan.input_expression(), rtol=1e-10, atol=1e-12)
>>> bool(np.abs(run.states[-1] - [0, 1, 0, 0]).max() < 1e-6)
True
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from ..core.errors import ArgumentError, SingularConfigurationError
from ..core.system import DriftlessSystem
from ..core.validation import check_array, check_choice, check_instance, check_integer, check_scalar
from ..forms.chained import ChainedSystem, ChainStructure
from .series import Series

__all__ = ["METHODS", "IdentityTransform", "Plan", "sinusoid_gain", "steer", "transform_for"]

#: The steering methods of :func:`steer`.
METHODS = ("sinusoids", "piecewise", "polynomial")

_ZERO = 1e-13


# ------------------------------------------------------------------------------------- transforms
class IdentityTransform:
    """The identity map of a chained form onto itself (the protocol of the chained-form transforms).

    Parameters
    ----------
    chained : ChainedSystem
        The chained form; it is both ``system`` and ``chained``, and ``beta_inverse`` is the identity.

    Examples
    --------
    >>> import nonholonomic as nh
    >>> T = IdentityTransform(nh.forms.chained_form((2,)))
    >>> T
    IdentityTransform(chained(2))
    >>> T.to_chained([1.0, 2.0, 3.0])
    array([1., 2., 3.])
    >>> T.beta_inverse
    Matrix([
    [1, 0],
    [0, 1]])
    """

    def __init__(self, chained: ChainedSystem) -> None:
        self.system = chained
        self.chained = chained
        self.beta_inverse = sp.eye(chained.m)

    def to_chained(self, q):
        """``x = q``, as a new float array.

        Parameters
        ----------
        q : array_like
            A state (n,) or states (..., n).

        Examples
        --------
        >>> import nonholonomic as nh
        >>> IdentityTransform(nh.forms.chained_form((2,))).to_chained([[0, 1, 2], [3, 4, 5]])
        array([[0., 1., 2.],
               [3., 4., 5.]])
        """
        return np.array(q, dtype=float)

    def from_chained(self, x, *, guess=None):
        """``q = x``, as a new float array.

        Parameters
        ----------
        x : array_like
            A chained state (n,) or states (..., n).
        guess : optional
            Ignored: the starting point of transforms whose inverse is found by Newton's method.

        Examples
        --------
        >>> import nonholonomic as nh
        >>> IdentityTransform(nh.forms.chained_form((2,))).from_chained([1.0, 2.0, 3.0], guess=None)
        array([1., 2., 3.])
        """
        return np.array(x, dtype=float)

    def inputs_to_chained(self, q, v):
        """``u = v``, broadcast to one row per state of ``q``.

        Parameters
        ----------
        q : array_like
            A state (n,) or states (..., n); only its shape is used.
        v : array_like
            Inputs (m,) or (..., m).

        Examples
        --------
        >>> import numpy as np, nonholonomic as nh
        >>> T = IdentityTransform(nh.forms.chained_form((2,)))
        >>> T.inputs_to_chained(np.zeros((3, 3)), [1.0, 2.0])
        array([[1., 2.],
               [1., 2.],
               [1., 2.]])
        """
        return np.array(
            np.broadcast_to(v, np.broadcast_shapes(np.shape(v), (*np.shape(q)[:-1], self.chained.m))),
            dtype=float,
        )

    def inputs_from_chained(self, q, u):
        """``v = u`` (see :meth:`inputs_to_chained`).

        Parameters
        ----------
        q : array_like
            A state (n,) or states (..., n); only its shape is used.
        u : array_like
            Chained inputs (m,) or (..., m).

        Examples
        --------
        >>> import nonholonomic as nh
        >>> IdentityTransform(nh.forms.chained_form((2,))).inputs_from_chained([0.0, 0.0, 0.0], [1.0, -1.0])
        array([ 1., -1.])
        """
        return self.inputs_to_chained(q, u)

    def check_domain(self, q):
        """``q`` as a float array: the chained coordinates are defined everywhere.

        Parameters
        ----------
        q : array_like
            As for :meth:`to_chained`.

        Examples
        --------
        >>> import nonholonomic as nh
        >>> IdentityTransform(nh.forms.chained_form((2,))).check_domain([1e6, -1e6, 0.0])
        array([ 1000000., -1000000.,        0.])
        """
        return np.asarray(q, dtype=float)

    def __repr__(self) -> str:
        return f"IdentityTransform({self.chained.name})"


def transform_for(system: DriftlessSystem, transform=None):
    """The chained-form transformation :func:`steer` uses for ``system``.

    A :class:`~nonholonomic.forms.ChainedSystem` maps to itself; the AUV model to
    :func:`nonholonomic.forms.auv_chained`; any other two-input system to
    :func:`nonholonomic.forms.chained_transform`.  ``transform`` overrides the choice (it must provide
    ``chained``, ``to_chained``, ``from_chained``, ``inputs_from_chained`` and ``beta_inverse``).

    Parameters
    ----------
    system : DriftlessSystem
        The system to steer.
    transform : optional
        A transformation to use instead; returned unchanged.

    Raises
    ------
    ArgumentError
        For a system with more than two inputs that is neither a chained form nor the AUV.

    Examples
    --------
    >>> import nonholonomic as nh
    >>> transform_for(nh.forms.chained_form((2,)))
    IdentityTransform(chained(2))
    >>> type(transform_for(nh.models.auv())).__name__, type(transform_for(nh.models.kinematic_car())).__name__
    ('AUVChainedTransform', 'ChainedTransform')
    """
    from ..forms import auv_chained, chained_transform

    if transform is not None:
        return transform
    if isinstance(system, ChainedSystem):
        return IdentityTransform(system)
    auv = auv_chained()
    if system is auv.system or (system.name == auv.system.name and system.states == auv.system.states):
        return auv
    if system.m == 2:
        return chained_transform(system)
    raise ArgumentError(
        "steer",
        "system",
        "a chained form, the AUV, or a two-input system that chained_transform converts (or pass transform=)",
        received_text=f"{system.name} with {system.m} inputs",
    )


# ------------------------------------------------------------------------------------- segments
@dataclass
class _Segment:
    start: float
    duration: float
    inputs: list  # Series per chained input: u1, w_1, ..., w_c
    states: list  # Series per chained state
    label: str = ""


def _propagate(structure: ChainStructure, x0: np.ndarray, inputs: Sequence[Series]) -> list[Series]:
    """The chained states over a segment, exactly: x1 = x1(0) + int u1, levels by int (above) u1."""
    omega = inputs[0].omega
    states: list = [None] * structure.n
    states[0] = inputs[0].integral() + float(x0[0])
    u1 = inputs[0]
    for j, chain in enumerate(structure.chains):
        above = inputs[j + 1].integral() + float(x0[chain[0]])
        states[chain[0]] = above
        for index in chain[1:]:
            above = (u1 * above).integral() + float(x0[index])
            states[index] = above
    for i, s in enumerate(states):
        if s is None:  # pragma: no cover - every state belongs to the generator or a chain
            states[i] = Series.constant(float(x0[i]), omega)
    return states


def _chain_response(structure: ChainStructure, j: int, u1: Series, w: Series, duration: float) -> np.ndarray:
    """Final values of chain j (top first) for the input w from a zero chain state."""
    above = w.integral()
    out = [above(duration)]
    for _ in structure.chains[j][1:]:
        above = (u1 * above).integral()
        out.append(above(duration))
    return np.array(out, dtype=float)


def _final(states: Sequence[Series], duration: float) -> np.ndarray:
    return np.array([s(duration) for s in states], dtype=float)


# ------------------------------------------------------------------------------------- methods
def _sinusoids(structure: ChainStructure, x0, xf, T) -> list[_Segment]:
    """Murray-Sastry: constant inputs, then one segment of sinusoids per level of the chains."""
    first_needed = _first_level_to_move(structure, x0, xf)
    if first_needed is None:
        rest = [Series.constant(0.0) for _ in range(structure.m)]
        states = _propagate(structure, x0, [Series.constant(0.0)] * structure.m)
        return [_Segment(0.0, T, rest, states, "rest")]
    steps = list(range(first_needed, max(structure.chain_lengths)))
    duration = T / len(steps)
    segments, x, start = [], np.array(x0, dtype=float), 0.0
    for k in steps:
        if k == 0:
            inputs, label = _constant_inputs(structure, x, xf, duration)
        else:
            inputs, label = _harmonic_inputs(structure, x, xf, k, duration)
        states = _propagate(structure, x, inputs)
        segments.append(_Segment(start, duration, inputs, states, label))
        x = _final(states, duration)
        start += duration
    return segments


def _first_level_to_move(structure: ChainStructure, x0, xf) -> int | None:
    """The lowest chain level (0: x1 and the tops) whose target differs from the start; None: at rest."""
    if abs(xf[0] - x0[0]) > _ZERO or any(abs(xf[c[0]] - x0[c[0]]) > _ZERO for c in structure.chains):
        return 0
    for k in range(1, max(structure.chain_lengths)):
        if any(len(c) > k and abs(xf[c[k]] - x0[c[k]]) > _ZERO for c in structure.chains):
            return k
    return None


def _constant_inputs(structure: ChainStructure, x, xf, duration: float) -> tuple[list, str]:
    """Constant inputs that take x1 and the chain tops to their targets in ``duration``."""
    inputs = [Series.constant((xf[0] - x[0]) / duration)]
    inputs += [Series.constant((xf[c[0]] - x[c[0]]) / duration) for c in structure.chains]
    return inputs, "constant inputs: x1 and the chain tops to their targets"


def _harmonic_inputs(structure: ChainStructure, x, xf, k: int, duration: float) -> tuple[list, str]:
    """``u1 = a sin(w t)``, ``w_j = b_j cos(k w t)``: level k of every chain to its target."""
    omega = 2 * np.pi / duration
    unit_u1 = Series.sine(1.0, omega)
    deltas = np.array([xf[c[k]] - x[c[k]] if len(c) > k else 0.0 for c in structure.chains])
    # effect on level k of b = 1 with a = 1 (it scales as a^k b)
    gain = np.array(
        [
            _chain_response(structure, j, unit_u1, Series.cosine(1.0, omega, k), duration)[k]
            if len(c) > k
            else 0.0
            for j, c in enumerate(structure.chains)
        ]
    )
    reference = np.max(np.abs(gain)) if np.any(gain) else 1.0
    biggest = np.max(np.abs(deltas)) if deltas.size else 0.0
    a = (biggest / reference) ** (1.0 / (k + 1)) if biggest > _ZERO else 0.0
    inputs = [Series.sine(a, omega)]
    for j, c in enumerate(structure.chains):
        b = deltas[j] / (a**k * gain[j]) if (len(c) > k and a > 0 and abs(gain[j]) > 0) else 0.0
        inputs.append(Series.cosine(b, omega, k))
    return inputs, f"sinusoids at harmonic {k}: level {k} of the chains"


def _generator_profile(x0, xf, T, excursion):
    """Net change of x1 and the out-and-back excursion used when x1 returns to its start."""
    delta = float(xf[0] - x0[0])
    if excursion is None:
        excursion = 1.0 if abs(delta) <= 1e-9 * (1.0 + abs(x0[0])) else 0.0
    return delta, float(excursion)


def _solve_chains(structure, x_free_final, xf, responses, where: str) -> list[np.ndarray]:
    """Per chain, the minimum-norm coefficients c with R c = target - free."""
    out = []
    for j, chain in enumerate(structure.chains):
        R = responses[j]  # (L_j, number of coefficients)
        target = np.array([xf[i] - x_free_final[i] for i in chain])
        c, *_ = np.linalg.lstsq(R, target, rcond=None)
        if not np.allclose(R @ c, target, rtol=1e-9, atol=1e-9 * (1 + np.max(np.abs(target)))):
            raise _Unreachable(
                "steer",
                "method",
                "a method whose inputs can reach the target",
                received_text=where,
                detail=f"the chain {j + 1} cannot be steered with these generator inputs; try another "
                "excursion",
            )
        out.append(c)
    return out


def _polynomial(structure: ChainStructure, x0, xf, T, excursion) -> list[_Segment]:
    delta, e = _generator_profile(x0, xf, T, excursion)
    # s(t) = delta t/T + 4 e (t/T)(1 - t/T):  u1 = delta/T + (4e/T)(1 - 2t/T)
    u1 = Series.polynomial([delta / T + 4 * e / T, -8 * e / T**2])
    s = u1.integral()
    S = s(T)
    free = _propagate(structure, x0, [u1] + [Series.constant(0.0)] * len(structure.chains))
    free_final = _final(free, T)
    bases, responses = [], []
    for j, chain in enumerate(structure.chains):
        sigma = Series.constant(S) - s
        basis = [Series.constant(1.0)]
        for m in range(1, len(chain)):
            basis.append(basis[-1] * sigma * (1.0 / m))
        bases.append(basis)
        responses.append(np.column_stack([_chain_response(structure, j, u1, b, T) for b in basis]))
    coefficients = _solve_chains(structure, free_final, xf, responses, "polynomial")
    inputs = [u1]
    for basis, c in zip(bases, coefficients):
        w = Series.constant(0.0)
        for b, ci in zip(basis, c):
            w = w + b * float(ci)
        inputs.append(w)
    label = "polynomial inputs" + (" (x1 out and back)" if e else "")
    return [_Segment(0.0, T, inputs, _propagate(structure, x0, inputs), label)]


def _piecewise(structure: ChainStructure, x0, xf, T, excursion, segments) -> list[_Segment]:
    delta, e = _generator_profile(x0, xf, T, excursion)
    depth = max(structure.chain_lengths)
    count = segments if segments is not None else (2 * depth if e else depth)
    if e and count % 2:
        count += 1
    h = T / count
    u1_values = [
        delta / T + (2 * e / T if (i < count // 2) else -2 * e / T) * (1 if e else 0) for i in range(count)
    ]
    # effect of a unit w on piece i (for every chain): propagate piece by piece from zero
    responses = []
    for chain in structure.chains:
        columns = []
        for piece in range(count):
            z = np.zeros(len(chain))
            for i in range(count):
                w = 1.0 if i == piece else 0.0
                z = _piece_chain(z, u1_values[i], w, h)
            columns.append(z)
        responses.append(np.column_stack(columns))
    # free motion (w = 0) of the whole state
    x = np.array(x0, dtype=float)
    free = x.copy()
    for i in range(count):
        free = _final(
            _propagate(
                structure,
                free,
                [Series.constant(u1_values[i])] + [Series.constant(0.0)] * len(structure.chains),
            ),
            h,
        )
    coefficients = _solve_chains(structure, free, xf, responses, "piecewise")
    out, start = [], 0.0
    for i in range(count):
        inputs = [Series.constant(u1_values[i])] + [Series.constant(float(c[i])) for c in coefficients]
        states = _propagate(structure, x, inputs)
        out.append(_Segment(start, h, inputs, states, f"piece {i + 1} of {count}"))
        x = _final(states, h)
        start += h
    return out


def _piece_chain(z: np.ndarray, u1: float, w: float, h: float) -> np.ndarray:
    """Exact flow of one chain (top first) over time h with constant u1 and w."""
    top = Series.polynomial([z[0], w])
    out = [top(h)]
    above = top
    for k in range(1, len(z)):
        above = (above * u1).integral() + float(z[k])
        out.append(above(h))
    return np.array(out, dtype=float)


# ------------------------------------------------------------------------------------- the plan
@dataclass
class Plan:
    """Inputs that steer ``system`` from ``q0`` to ``qf`` in ``duration`` seconds (made by :func:`steer`).

    Attributes
    ----------
    system : DriftlessSystem
        The system the plan steers.
    transform : object
        The chained-form transformation used (:func:`transform_for`).
    method : str
        One of :data:`METHODS`, or ``"flatness"`` for :func:`nonholonomic.planning.steer_flat`.
    q0, qf : ndarray
        Start and target in the system's coordinates.
    duration : float
        T (s).
    segments : list
        The pieces of the plan in chained coordinates (each with its own exact series).
    curve : object or None
        For plans that are not made of series (:func:`~nonholonomic.planning.steer_flat`): the path in
        chained coordinates that replaces the segments, with methods ``states(t)`` and ``inputs(t)`` (checked
        times in, arrays (len(t), n) and (len(t), m) out) and attributes ``input_column`` (the inputs as a
        sympy column in t, or None), ``trajectory`` and ``flat_system`` (python-control's).

    Examples
    --------
    >>> import nonholonomic as nh
    >>> plan = steer(nh.forms.chained_form((2,)), [0, 0, 0], [0, 0, 1.0], 2.0, method="piecewise")
    >>> plan.method, plan.duration, len(plan.segments)      # x1 out and back: 4 pieces
    ('piecewise', 2.0, 4)
    >>> plan.chained.name
    'chained(2)'
    """

    system: DriftlessSystem
    transform: object
    method: str
    q0: np.ndarray
    qf: np.ndarray
    duration: float
    segments: list = field(repr=False)
    curve: object = field(default=None, repr=False)

    @property
    def chained(self) -> ChainedSystem:
        """The chained form the plan was made on."""
        return self.transform.chained

    @property
    def trajectory(self):
        """python-control's :class:`~control.flatsys.SystemTrajectory` of a flatness plan (else None)."""
        return getattr(self.curve, "trajectory", None)

    @property
    def flat_system(self):
        """python-control's flat system a flatness plan was made on (else None)."""
        return getattr(self.curve, "flat_system", None)

    def _segment_index(self, t: np.ndarray) -> np.ndarray:
        starts = np.array([s.start for s in self.segments])
        return np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(self.segments) - 1)

    def _times(self, t) -> np.ndarray:
        t = check_array(t, "t", where="Plan", ndim=(0, 1))
        t = np.atleast_1d(t)
        if np.any(t < -1e-12) or np.any(t > self.duration * (1 + 1e-12) + 1e-12):
            raise ArgumentError(
                "Plan", "t", f"times in [0, {self.duration:g}]", received_text=f"[{t.min():g}, {t.max():g}]"
            )
        return np.clip(t, 0.0, self.duration)

    def chained_states(self, t) -> np.ndarray:
        """The planned chained state x(t), shape (len(t), n).

        Parameters
        ----------
        t : float or array_like
            Times in ``[0, duration]`` (s).

        Raises
        ------
        ArgumentError
            For a time outside ``[0, duration]``.

        Examples
        --------
        >>> import nonholonomic as nh
        >>> plan = steer(nh.forms.chained_form((2,)), [0, 0, 0], [0, 0, 1.0], 2.0, method="piecewise")
        >>> plan.chained_states([0.0, 1.0, 2.0]).round(6) + 0.0
        array([[0. , 0. , 0. ],
               [1. , 0. , 0.5],
               [0. , 0. , 1. ]])
        """
        return self._piecewise(t, "states", self.chained.n)

    def chained_inputs(self, t) -> np.ndarray:
        """The planned chained input u(t), shape (len(t), m).

        Parameters
        ----------
        t : float or array_like
            As for :meth:`chained_states`.

        Examples
        --------
        >>> import nonholonomic as nh
        >>> plan = steer(nh.forms.chained_form((2,)), [0, 0, 0], [0, 0, 1.0], 2.0, method="piecewise")
        >>> plan.chained_inputs([0.0, 0.75, 1.5])
        array([[ 1.,  2.],
               [ 1., -2.],
               [-1.,  2.]])
        """
        return self._piecewise(t, "inputs", self.chained.m)

    def _piecewise(self, t, kind: str, width: int) -> np.ndarray:
        """The segments' ``kind`` ("states" or "inputs") series at checked times t, or the curve's."""
        t = self._times(t)
        if self.curve is not None:
            return getattr(self.curve, kind)(t)
        index = self._segment_index(t)
        out = np.empty((len(t), width))
        for k, segment in enumerate(self.segments):
            mask = index == k
            if np.any(mask):
                local = t[mask] - segment.start
                out[mask] = np.column_stack([s(local) for s in getattr(segment, kind)])
        return out

    def states(self, t) -> np.ndarray:
        """The planned state q(t) of ``system``, shape (len(t), n).

        Parameters
        ----------
        t : float or array_like
            As for :meth:`chained_states`.

        Examples
        --------
        >>> import nonholonomic as nh
        >>> plan = steer(nh.models.kinematic_car(), [0, 0, 0, 0], [1.0, 0.5, 0, 0], 4.0, method="polynomial")
        >>> plan.states([0.0, 4.0]).round(6) + 0.0
        array([[0. , 0. , 0. , 0. ],
               [1. , 0.5, 0. , 0. ]])
        """
        x = self.chained_states(t)
        q = _from_chained_path(self.transform, x, self.q0)
        # inverse maps return principal angles: shift periodic angles by the 2 pi k that q0 carries
        return q + _angle_offsets(self.transform, q, self.q0)

    def inputs(self, t) -> np.ndarray:
        """The system's inputs v(t) along the plan, shape (len(t), m).

        Parameters
        ----------
        t : float or array_like
            Times in ``[0, duration]`` (s), as for :meth:`chained_states`.

        Examples
        --------
        >>> import nonholonomic as nh
        >>> plan = steer(nh.models.kinematic_car(), [0, 0, 0, 0], [1.0, 0.5, 0, 0], 4.0, method="polynomial")
        >>> plan.inputs([0.0]).round(4)            # (speed, steering rate) of the car at the start
        array([[0.25, 7.5 ]])
        """
        x = self.chained_states(t)
        q = _from_chained_path(self.transform, x, self.q0)
        return np.asarray(self.transform.inputs_from_chained(q, self.chained_inputs(t)), dtype=float).reshape(
            len(x), -1
        )

    def input_function(self, *, on_state: bool = False):
        """The inputs as a callable ``f(t, q)`` for :func:`nonholonomic.sim.simulation.simulate` (scipy path).

        Parameters
        ----------
        on_state : bool, optional
            False (default): ``v(t)`` of :meth:`inputs`, a function of time only (q is ignored).
            True: ``beta(q)^{-1} u(t)``, the same inputs written on the state (as
            :meth:`input_expression`), evaluated with the compiled input map: equal along the plan and
            cheaper.

        Examples
        --------
        >>> import nonholonomic as nh
        >>> plan = steer(nh.forms.chained_form((2,)), [0, 0, 0], [0, 0, 1.0], 2.0, method="piecewise")
        >>> f, g = plan.input_function(), plan.input_function(on_state=True)
        >>> f(0.25, None), g(0.25, np.zeros(3))
        (array([1., 2.]), array([1., 2.]))
        """
        if not on_state:

            def f(t, q):
                return self.inputs([t])[0]

            return f
        inverse = _compiled_beta_inverse(self.transform)
        segments = self.segments
        starts = np.array([s.start for s in segments]) if segments else None

        def chained_u(t):
            if segments:
                k = int(np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(segments) - 1))
                local = t - segments[k].start
                return np.array([float(series(local)) for series in segments[k].inputs])
            return self.chained_inputs([min(max(t, 0.0), self.duration)])[0]

        def g(t, q):
            u = chained_u(float(t))
            return u if inverse is None else inverse(np.asarray(q, dtype=float)) @ u

        return g

    @property
    def breakpoints(self) -> np.ndarray:
        """The times where the inputs may jump: the segments' starts and the end (``[0, T]`` without
        segments)."""
        if not self.segments:
            return np.array([0.0, self.duration])
        return np.array([s.start for s in self.segments] + [self.duration])

    def simulate(
        self,
        *,
        open_loop: bool = False,
        rtol: float = 1e-10,
        atol: float = 1e-12,
        points_per_segment: int = 51,
    ):
        """Integrate ``system`` from q0 with the plan's inputs, one segment at a time.

        The inputs of ``"piecewise"`` plans (and the joins of the sinusoid steps) jump between segments;
        an integrator stepping across a jump loses accuracy there (integrating the trailer's piecewise plan
        in one go with rtol 1e-10 misses qf by up to 1e-6).  Here each segment is integrated by itself
        (scipy's DOP853 through :func:`nonholonomic.sim.simulation.simulate`), so no step straddles a jump.

        Parameters
        ----------
        open_loop : bool
            False (default): the inputs ``beta(q)^{-1} u(t)`` written on the integrated state (as
            :meth:`input_expression`).  True: the inputs ``v(t)`` of :meth:`inputs`, a function of time
            only (the plan's own ``q(t)`` inside), as an actuator would replay them.
        rtol, atol : float
            The integrator's tolerances.
        points_per_segment : int
            Output samples per segment (both ends included).

        Returns
        -------
        SimulationResult
            Over ``[0, T]``; the joins appear once.  A segment that stops early (a singularity) ends the run
            with its status and message.

        Examples
        --------
        >>> import numpy as np, nonholonomic as nh
        >>> car = nh.models.kinematic_car(1.0)
        >>> plan = steer(car, [0, 0, 0, 0], [0, 1.0, 0, 0], 12.0, method="piecewise")
        >>> run = plan.simulate()
        >>> bool(np.abs(run.states[-1] - [0, 1, 0, 0]).max() < 1e-8), float(run.time[-1])
        (True, 12.0)
        """
        from ..sim.simulation import simulate

        where = "Plan.simulate"
        rtol = check_scalar(rtol, "rtol", where=where, positive=True)
        atol = check_scalar(atol, "atol", where=where, positive=True)
        points = check_integer(points_per_segment, "points_per_segment", where=where, minimum=2)
        inverse = _compiled_beta_inverse(self.transform)
        pieces = list(self.segments) or [None]
        q = np.asarray(self.q0, dtype=float)
        runs, starts = [], []
        for segment in pieces:
            start = 0.0 if segment is None else segment.start
            duration = self.duration if segment is None else segment.duration
            law = self._segment_law(segment, start, inverse, open_loop)
            samples = np.linspace(0.0, duration, points)
            run = simulate(
                self.system, q, duration, law, timepts=samples, rtol=rtol, atol=atol, solver="scipy"
            )
            runs.append(run)
            starts.append(start)
            if not run.completed:
                break
            q = run.states[-1]
        return self._joined(runs, starts, len(pieces))

    def _joined(self, runs: list, starts: list[float], count: int):
        """One SimulationResult of the segments' runs (each join once; a run that stopped ends it)."""
        from ..sim.simulation import SimulationResult

        run, start = runs[-1], starts[-1]
        skips = [0] + [1] * (len(runs) - 1)
        message = (
            run.message
            if not run.completed
            else (
                f"completed: the {self.method} plan integrated over {self.duration:g} s, "
                f"{count} segment{'s' if count > 1 else ''} one at a time"
            )
        )
        event = None
        if not run.completed:
            event = start + (run.event_time if run.event_time is not None else run.time[-1])
        return SimulationResult(
            time=np.concatenate([t0 + r.time[k:] for r, t0, k in zip(runs, starts, skips)]),
            states=np.concatenate([r.states[k:] for r, k in zip(runs, skips)]),
            inputs=np.concatenate([r.inputs[k:] for r, k in zip(runs, skips)]),
            status=run.status,
            message=message,
            event_time=event,
            state_names=run.state_names,
            input_names=run.input_names,
            system=self.system,
        )

    def _segment_law(self, segment, start: float, inverse, open_loop: bool):
        """``f(t, q)`` with t the time since the segment's start (its own series: no jump at its end)."""
        if segment is None:  # no closed-form segments (a python-control trajectory)
            return self.input_function(on_state=not open_loop)

        def chained(local):
            return np.array([float(series(local)) for series in segment.inputs])

        if open_loop:

            def law(t, q):  # q only seeds Newton's method where the inverse map is not closed-form
                x = np.array([float(series(t)) for series in segment.states])
                planned = _from_chained_path(self.transform, x[None, :], np.asarray(q, dtype=float))[0]
                return chained(t) if inverse is None else inverse(planned) @ chained(t)

            return law

        def law(t, q):
            return chained(t) if inverse is None else inverse(np.asarray(q, dtype=float)) @ chained(t)

        return law

    def chained_input_expression(self) -> sp.Matrix:
        """The chained inputs u(t) as a sympy column of :data:`nonholonomic.control.trajectories.TIME`
        (Piecewise).

        Raises
        ------
        TypeError
            For a flatness plan on a B-spline basis (no closed form).

        Examples
        --------
        >>> import nonholonomic as nh
        >>> plan = steer(nh.forms.chained_form((2,)), [0, 0, 0], [0, 0, 1.0], 2.0, method="piecewise")
        >>> plan.chained_input_expression()[1]
        Piecewise((2.0, t < 0.5), (-2.0, t < 1.0), (-2.0, t < 1.5), (2.0, True))
        """
        from ..control.trajectories import TIME

        column = getattr(self.curve, "input_column", None)
        if column is not None:
            return column
        if not self.segments:
            raise TypeError("this plan has no closed-form inputs (a python-control B-spline trajectory)")
        rows = []
        for i in range(self.chained.m):
            pieces = []
            for k, segment in enumerate(self.segments):
                expr = (
                    segment.inputs[i].to_sympy(TIME - segment.start)
                    if segment.inputs[i].terms
                    else sp.Integer(0)
                )
                if k == len(self.segments) - 1:
                    pieces.append((expr, True))
                else:
                    pieces.append((expr, TIME < segment.start + segment.duration))
            rows.append(pieces[0][0] if len(pieces) == 1 else sp.Piecewise(*pieces))
        return sp.Matrix(rows)

    def input_expression(self) -> sp.Matrix:
        """The plan's inputs as a sympy column in t and the system's states, for the compiled integrator.

        For a chained form these are u(t).  For a converted system they are ``beta(q)^{-1} u(t)``: equal to
        :meth:`inputs` along the plan, and written on the state so that the integrated system follows its
        chained form exactly (the same open-loop inputs, without the interpolation of q(t)).

        Examples
        --------
        >>> import nonholonomic as nh
        >>> plan = steer(nh.forms.chained_form((2,)), [0, 0, 0], [0, 0, 1.0], 2.0, method="piecewise")
        >>> plan.input_expression() == plan.chained_input_expression()    # a chained form: u(t) itself
        True
        >>> car = nh.models.kinematic_car()
        >>> u = steer(car, [0, 0, 0, 0], [1.0, 0.5, 0, 0], 4.0).input_expression()   # beta(q)^-1 u(t)
        >>> sorted(map(str, u.free_symbols))       # time, the states it needs and the wheelbase l
        ['l', 'phi', 't', 'theta']
        """
        u = self.chained_input_expression()
        if isinstance(self.transform, IdentityTransform):
            return u
        return self.transform.beta_inverse * u

    # ---------------------------------------------------------------- measures
    def _quadrature(self, nodes: int = 48) -> tuple[np.ndarray, np.ndarray]:
        x, w = np.polynomial.legendre.leggauss(nodes)
        times, weights = [], []
        bounds = [(s.start, s.start + s.duration) for s in self.segments] or [(0.0, self.duration)]
        for a, b in bounds:
            times.append(a + (b - a) * (x + 1) / 2)
            weights.append(w * (b - a) / 2)
        return np.concatenate(times), np.concatenate(weights)

    @property
    def l2_norm(self) -> float:
        """``(int_0^T |v(t)|^2 dt)^(1/2)`` of the system's inputs (Gauss-Legendre on each segment)."""
        t, w = self._quadrature()
        v = self.inputs(t)
        return float(np.sqrt(np.sum(w * np.sum(v**2, axis=1))))

    @property
    def peak_input(self) -> float:
        """``max_t max_i |v_i(t)|`` of the system's inputs (on a fine grid)."""
        return float(np.max(np.abs(self.peak_inputs)))

    @property
    def peak_inputs(self) -> np.ndarray:
        """``max_t |v_i(t)|`` for each input."""
        t = np.linspace(0.0, self.duration, 2001)
        return np.max(np.abs(self.inputs(t)), axis=0)

    def landing_error(self) -> float:
        """``max |q(T) - qf|`` of the plan itself (angles as planned).

        Examples
        --------
        >>> import nonholonomic as nh
        >>> plan = steer(nh.forms.chained_form((2,)), [0, 0, 0], [0, 0, 1.0], 2.0, method="piecewise")
        >>> plan.landing_error() < 1e-12
        True
        """
        return float(np.max(np.abs(self.states([self.duration])[0] - self.qf)))

    def summary(self) -> dict:
        """Method, duration, input L2 norm, peak input and the plan's own landing error.

        Examples
        --------
        >>> import nonholonomic as nh
        >>> plan = steer(nh.forms.chained_form((2,)), [0, 0, 0], [0, 0, 1.0], 2.0, method="piecewise")
        >>> s = plan.summary()
        >>> s["method"], s["duration"], round(s["l2_norm"], 6), round(s["peak_input"], 6)   # |v| = sqrt(5)
        ('piecewise', 2.0, 3.162278, 2.0)
        """
        return {
            "method": self.method,
            "duration": self.duration,
            "l2_norm": self.l2_norm,
            "peak_input": self.peak_input,
            "landing_error": self.landing_error(),
        }


def _compiled_beta_inverse(transform):
    """``q -> beta(q)^{-1}`` compiled (None for the identity)."""
    if isinstance(transform, IdentityTransform):
        return None
    compiled = getattr(transform, "_beta_inverse", None)
    if compiled is None:  # pragma: no cover - a user transform: its numeric method
        return lambda q: np.linalg.inv(
            np.asarray(transform.inputs_to_chained(q, np.eye(len(q))[:0]), dtype=float)
        )
    return lambda q: compiled(q)


def _from_chained_path(transform, x: np.ndarray, q0: np.ndarray) -> np.ndarray:
    if getattr(transform, "inverse_map", "absent") is None:  # Newton's method: continue along the path
        out = np.empty_like(x)
        guess = np.asarray(q0, dtype=float)
        for i, row in enumerate(x):
            out[i] = transform.from_chained(row, guess=guess)
            guess = out[i]
        return out
    return np.asarray(transform.from_chained(x), dtype=float).reshape(x.shape)


def _angle_offsets(transform, q: np.ndarray, q0: np.ndarray) -> np.ndarray:
    """Multiples of 2 pi that bring periodic angles back to the branch of q0 (zero for most maps)."""
    try:
        mapped = np.asarray(transform.to_chained(q0), dtype=float)
        back = np.asarray(transform.from_chained(mapped), dtype=float)
    except Exception:
        return np.zeros_like(q)
    shift = np.round((q0 - back) / (2 * np.pi)) * 2 * np.pi
    return np.broadcast_to(shift, q.shape)


def steer(
    system: DriftlessSystem,
    q0,
    qf,
    T: float,
    method: str = "sinusoids",
    *,
    excursion: float | None = None,
    segments: int | None = None,
    transform=None,
) -> Plan:
    """Plan inputs that take ``system`` from ``q0`` to ``qf`` in ``T`` seconds.

    Parameters
    ----------
    system : DriftlessSystem
        A chained form (:func:`nonholonomic.forms.chained_form`), the AUV (:func:`nonholonomic.models.auv`,
        through :func:`nonholonomic.forms.auv_chained`) or any two-input system that
        :func:`nonholonomic.forms.chained_transform` converts.
    q0, qf : array_like, shape (n,)
        Start and target, inside the domain of the chained coordinates.
    T : float
        Duration in seconds.
    method : {"sinusoids", "piecewise", "polynomial"}
        See :data:`METHODS` and the module docstring.
    excursion : float, optional
        For ``"piecewise"`` and ``"polynomial"``: how far x1 goes out (and back) when it must return to its
        start (default 1.0 in the units of x1 when x1 does not change, else 0; also 1.0 when x1 changes too
        little for the generator to steer the chains).
    segments : int, optional
        Number of pieces of ``"piecewise"`` (default: the longest chain, twice that with an excursion).
    transform : optional
        The chained-form transformation to use (default :func:`transform_for`).

    Returns
    -------
    Plan

    Raises
    ------
    SingularConfigurationError
        If q0 or qf is outside the domain of the chained coordinates, or the planned path leaves it.

    Examples
    --------
    >>> import numpy as np, nonholonomic as nh
    >>> plan = steer(nh.forms.chained_form((3,)), [0, 0, 0, 0], [0, 0, 0, 1.0], 3.0, method="polynomial")
    >>> bool(np.abs(plan.chained_states([3.0])[0] - [0, 0, 0, 1]).max() < 1e-10)
    True
    >>> sorted(plan.summary())
    ['duration', 'l2_norm', 'landing_error', 'method', 'peak_input']
    """
    where = "steer"
    check_instance(system, "system", where=where, types=DriftlessSystem)
    method = check_choice(method, "method", where=where, choices=METHODS)
    T = check_scalar(T, "T", where=where, positive=True)
    transform = transform_for(system, transform)
    chained = transform.chained
    structure = getattr(chained, "structure", None)
    if structure is None:
        raise ArgumentError(where, "system", "a system whose chained form knows its chains", system.name)
    q0 = check_array(q0, "q0", where=where, shape=(system.n,))
    qf = check_array(qf, "qf", where=where, shape=(system.n,))
    x0 = np.asarray(transform.to_chained(q0), dtype=float)
    xf = np.asarray(transform.to_chained(qf), dtype=float)
    if excursion is not None:
        excursion = check_scalar(excursion, "excursion", where=where)
    if segments is not None:
        segments = check_integer(segments, "segments", where=where, minimum=max(structure.chain_lengths))
    if method == "sinusoids":
        pieces = _sinusoids(structure, x0, xf, T)
    elif method == "polynomial":
        pieces = _default_excursion(lambda e: _polynomial(structure, x0, xf, T, e), excursion, x0, xf)
    else:
        piecewise = lambda e: _piecewise(structure, x0, xf, T, e, segments)  # noqa: E731
        pieces = _default_excursion(piecewise, excursion, x0, xf)
    plan = Plan(system=system, transform=transform, method=method, q0=q0, qf=qf, duration=T, segments=pieces)
    check_in_domain(plan)
    return plan


class _Unreachable(ArgumentError):
    """The generator inputs cannot steer a chain to its target (the least-squares solve misses it)."""


def _default_excursion(make: Callable[[float | None], list], excursion: float | None, x0, xf) -> list:
    """``make(excursion)``; by default, made again with x1 out and back if x1's straight move cannot reach.

    When x1 changes, the default excursion is 0; a change of x1 far smaller than the chains' targets (1e-8
    against 1) can leave the generator too weak to reach them, and the plan is then made with an excursion
    of 1.  A given excursion, or the default of an x1 that returns to its start (already 1), is not retried.
    """
    if excursion is not None or _generator_profile(x0, xf, 1.0, None)[1]:
        return make(excursion)
    try:
        return make(None)
    except _Unreachable:
        pass  # retried below, outside the handler, so the second error does not carry the first
    return make(1.0)


def check_in_domain(plan: Plan, samples: int = 801) -> None:
    """Refuse a plan whose path leaves the domain of the chained coordinates (shared by both planners).

    Parameters
    ----------
    plan : Plan
        The plan, by any method.
    samples : int, optional
        How many equally spaced times of ``[0, duration]`` are checked.

    Raises
    ------
    SingularConfigurationError
        Naming the method, with the states and the reason of the first point outside the domain.

    Examples
    --------
    >>> import nonholonomic as nh
    >>> plan = steer(nh.forms.chained_form((2,)), [0, 0, 0], [0, 0, 1.0], 2.0, method="piecewise")
    >>> check_in_domain(plan) is None  # a chained form's domain is everything
    True
    """
    t = np.linspace(0.0, plan.duration, samples)
    planner = "steer_flat" if plan.method == "flatness" else "steer"
    try:
        plan.states(t)
    except SingularConfigurationError as error:
        raise SingularConfigurationError(
            f"{planner}: the {plan.method} plan leaves the domain of the chained coordinates ({error}); "
            "try a longer duration, a smaller excursion or another method",
            states=error.states,
            reason=error.reason,
        ) from error


def sinusoid_gain(k: int, a: float, omega: float) -> float:
    """Murray-Sastry: the change of level k in a period of ``u1 = a sin(omega t)``, ``w = cos(k omega t)``.

    Computed exactly by series; it equals ``(a / (2 omega))^k (2 pi / omega) / k!`` (Murray and Sastry 1993).

    Parameters
    ----------
    k : int
        The level (harmonic of w), at least 1.
    a : float
        Amplitude of ``u1``.
    omega : float
        Angular frequency of ``u1`` (rad/s), positive; the period is ``2 pi / omega``.

    Examples
    --------
    >>> import numpy as np
    >>> from math import factorial
    >>> k, a, omega = 2, 0.5, 3.0
    >>> expected = (a / (2 * omega)) ** k * (2 * np.pi / omega) / factorial(k)
    >>> bool(np.isclose(sinusoid_gain(k, a, omega), expected))
    True
    """
    k = check_integer(k, "k", where="sinusoid_gain", minimum=1)
    a = check_scalar(a, "a", where="sinusoid_gain")
    omega = check_scalar(omega, "omega", where="sinusoid_gain", positive=True)
    duration = 2 * np.pi / omega
    structure = ChainStructure((k + 1,))
    return float(
        _chain_response(structure, 0, Series.sine(a, omega), Series.cosine(1.0, omega, k), duration)[k]
    )
