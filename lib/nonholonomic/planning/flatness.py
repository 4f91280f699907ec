"""Flatness-based point-to-point planning through python-control's ``flatsys`` (chained and power forms).

A single-generator chained form is differentially flat with outputs ``y1 = x1`` and, for each chain, its
last level ``y_(j+1) = x_j^(L_j - 1)``: going up a chain, each level is the derivative of the one below
divided by ``u1 = y1'``,

    x_j^(k-1) = (d/dt x_j^k) / y1',        w_j = d/dt x_j^0,

defined wherever ``u1 != 0``.  :func:`flat_system` builds a :class:`control.flatsys.FlatSystem` with
these maps (derived once with sympy, evaluated vectorized): every output carries the same flag length
``max(L_j) + 1`` (python-control stacks the flags into one array).  Its ``forward`` map computes the flag
from a state and an input *with zero input derivatives* (the inputs are taken to be constant at the two
end points, as python-control's own examples do).  A power form (:func:`nonholonomic.forms.power_form`)
gets the same adapter through the global chained <-> power map (the inputs are unchanged).

So ``control.flatsys.point_to_point(flat_system(chained), timepts, x0, u0, xf, uf, basis=..., cost=...,
constraints=...)`` works on the book's normal forms with any of python-control's bases, costs and
constraints; :func:`steer_flat` wraps it for any system :func:`nonholonomic.planning.steer` accepts and
returns a :class:`~nonholonomic.planning.Plan`.

Examples
--------
>>> import numpy as np, control.flatsys as fs
>>> import nonholonomic as nh
>>> flat = flat_system(nh.forms.chained_form((3,)))
>>> x0, xf = np.zeros(4), np.array([2.0, 0.0, 0.0, 1.0])
>>> traj = fs.point_to_point(flat, 2.0, x0, [1.0, 0.0], xf, [1.0, 0.0], basis=fs.PolyFamily(8))
>>> x, u = traj.eval([0.0, 2.0])
>>> bool(np.allclose(x[:, -1], xf))
True
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp

from ..core.errors import ArgumentError
from ..core.validation import check_array, check_scalar
from ..forms.chained import ChainedSystem, ChainStructure
from ..forms.power import PowerSystem, chained_to_power
from .steering import Plan, check_in_domain, transform_for

__all__ = ["flat_system", "steer_flat"]


@cache
def _chain_maps(length: int, flag: int):
    """Lambdified maps of one chain: flag jets (a of y1, b of the chain's output) -> (levels top first, w)."""
    a, b, expressions = _chain_expressions(length, flag)
    return sp.lambdify((a, b), expressions, modules="numpy")


@cache
def _chain_expressions(length: int, flag: int):
    """The chain's levels (top first) and input w as sympy expressions of the flag jets a (of y1) and b."""
    a = sp.symbols(f"a0:{flag}", real=True)
    b = sp.symbols(f"b0:{flag}", real=True)

    def D(expr):
        return sum(sp.diff(expr, a[i]) * a[i + 1] for i in range(flag - 1)) + sum(
            sp.diff(expr, b[i]) * b[i + 1] for i in range(flag - 1)
        )

    levels = [b[0]]  # bottom first
    for _ in range(length - 1):
        levels.append(sp.cancel(D(levels[-1]) / a[1]))
    w = sp.cancel(D(levels[-1]))
    top_first = list(reversed(levels))
    return a, b, [*top_first, w]


def flat_system(system, *, name: str | None = None):
    """The :class:`control.flatsys.FlatSystem` of a chained form or a power form.

    Parameters
    ----------
    system : ChainedSystem or PowerSystem
        Built by :func:`nonholonomic.forms.chained_form` or :func:`nonholonomic.forms.power_form`.
    name : str, optional
        python-control's system name (default ``"<system name> (flat)"``).

    Returns
    -------
    control.flatsys.FlatSystem
        Flat outputs ``x1`` and each chain's last level (for a power form: those of the chained form it
        maps to); ``updfcn`` is the system's own right-hand side, so it also simulates.

    Examples
    --------
    >>> import numpy as np, nonholonomic as nh
    >>> flat = flat_system(nh.forms.power_form((2, 2, 1)))
    >>> flat.nstates, flat.ninputs, flat.noutputs
    (6, 4, 4)
    >>> zflag = flat.forward(np.arange(6.0), [1.0, 0.5, -0.5, 0.2])
    >>> x, u = flat.reverse(zflag)
    >>> bool(np.allclose(x, np.arange(6.0)) and np.allclose(u, [1.0, 0.5, -0.5, 0.2]))
    True
    >>> chain = nh.forms.chained_form((2,))
    >>> flat_system(chain).name, flat_system(chain, name="car").name
    ('chained(2) (flat)', 'car')
    """
    import control.flatsys as fs

    if not isinstance(system, (ChainedSystem, PowerSystem)):
        raise ArgumentError(
            "flat_system",
            "system",
            "a chained form (nh.forms.chained_form) or a power form (nh.forms.power_form)",
            received_text=getattr(system, "name", type(system).__name__),
        )
    maps = _FlatMaps(system)
    structure = maps.structure
    flat = fs.FlatSystem(
        maps.forward,
        maps.reverse,
        maps.update,
        inputs=list(system.inputs),
        outputs=[f"y{i + 1}" for i in range(structure.m)],
        states=list(system.state_names),
        name=name or f"{system.name} (flat)",
    )
    flat.structure = structure
    flat.flag_length = maps.flag
    flat.reverse_chained = maps.reverse_chained
    return flat


class _FlatMaps:
    """The flat maps of a chained or power form: state and input <-> flags of the flat outputs."""

    def __init__(self, system: ChainedSystem | PowerSystem) -> None:
        self.system = system
        self.structure: ChainStructure = system.structure
        lengths = self.structure.chain_lengths
        self.power = chained_to_power(lengths) if isinstance(system, PowerSystem) else None
        self.flag = max(lengths) + 1
        self.maps = [_chain_maps(length, self.flag) for length in lengths]

    def forward(self, x, u, params=None) -> list[np.ndarray]:
        """The flags of the outputs at state x and input u (input derivatives taken as zero)."""
        flag = self.flag
        xc = self._to_chained(np.asarray(x, dtype=float))
        u = np.asarray(u, dtype=float)
        u1 = u[0]
        flags = [np.zeros(flag)]
        flags[0][0], flags[0][1] = xc[0], u1
        for j, chain in enumerate(self.structure.chains):
            z = np.zeros(flag)
            length = len(chain)
            for k in range(length):  # y^(k) = level (L-1-k) * u1^k
                z[k] = xc[chain[length - 1 - k]] * u1**k
            z[length] = u[j + 1] * u1 ** (length - 1)
            flags.append(z)
        return flags

    def reverse(self, zflag, params=None) -> tuple[np.ndarray, np.ndarray]:
        """The state (in the system's own coordinates) and input of the flags."""
        states, inputs = self.reverse_chained(zflag)
        return self._from_chained(states), inputs

    def reverse_chained(self, zflag) -> tuple[np.ndarray, np.ndarray]:
        """The chained state and input of the flags (vectorized over times)."""
        structure = self.structure
        a = [np.asarray(v, dtype=float) for v in zflag[0]]
        x = np.empty((structure.n, *np.shape(a[0])))
        u = np.empty((structure.m, *np.shape(a[0])))
        x[0], u[0] = a[0], a[1]
        for j, chain in enumerate(structure.chains):
            values = self.maps[j](a, [np.asarray(v, dtype=float) for v in zflag[j + 1]])
            for index, value in zip(chain, values[:-1]):
                x[index] = value
            u[j + 1] = values[-1]
        return x, u

    def update(self, t, x, u, params=None) -> np.ndarray:
        """The system's own right-hand side (so the flat system also simulates)."""
        return self.system.rhs(np.asarray(x, dtype=float), np.asarray(u, dtype=float))

    def _to_chained(self, x):
        """A state in chained coordinates."""
        return self.power.from_power(x) if self.power is not None else np.asarray(x, dtype=float)

    def _from_chained(self, x):
        """A chained state in the system's own coordinates."""
        return self.power.to_power(x) if self.power is not None else x


def _evaluate(flat, traj, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """States and inputs of a python-control trajectory at many times, vectorized (chained coordinates)."""
    zflag = []
    for i in range(flat.ninputs):
        rows = []
        for k in range(flat.flag_length):
            value = np.zeros_like(t)
            for j, c in enumerate(traj.coeffs[i]):
                value = value + c * np.asarray(traj.basis.eval_deriv(j, k, t, var=i), dtype=float)
            rows.append(value)
        zflag.append(rows)
    x, u = flat.reverse_chained(zflag)
    return x.T, u.T


def _polynomial_outputs(flat, traj, basis, T: float):
    """The flat outputs as numpy polynomials (python-control's polynomial and Bezier bases), or None."""
    import control.flatsys as fs

    if not isinstance(basis, (fs.PolyFamily, fs.BezierFamily)):
        return None
    out = []
    for i in range(flat.ninputs):
        count = basis.var_ncoefs(i)

        def value(t, i=i):
            return sum(
                c * np.asarray(basis.eval_deriv(j, 0, t, var=i), dtype=float)
                for j, c in enumerate(traj.coeffs[i])
            )

        nodes = T * (1 - np.cos(np.pi * (np.arange(count + 2) + 0.5) / (count + 2))) / 2
        P = np.polynomial.Polynomial.fit(nodes, value(nodes), count - 1, domain=[0.0, T])
        check = np.linspace(0, T, 7)
        exact = value(check)
        if not np.allclose(P(check), exact, rtol=1e-9, atol=1e-9 * (1 + np.max(np.abs(exact)))):
            return None
        out.append(P)
    return out


def _input_column(flat, polynomials) -> sp.Matrix:
    """The chained inputs as sympy expressions of time (for the compiled integrator)."""
    from ..control.trajectories import TIME

    structure = flat.structure
    z = []
    for P in polynomials:
        a, b = P.domain
        s = (2 * TIME - (a + b)) / (b - a)  # numpy's window [-1, 1]
        z.append(sum(sp.Float(c) * s**k for k, c in enumerate(P.coef)))
    jets = [[sp.diff(e, TIME, k) for k in range(flat.flag_length)] for e in z]
    column = [jets[0][1]]
    for j, chain in enumerate(structure.chains):
        a, b, expressions = _chain_expressions(len(chain), flat.flag_length)
        column.append(expressions[-1].xreplace({**dict(zip(a, jets[0])), **dict(zip(b, jets[j + 1]))}))
    return sp.Matrix(column)


def steer_flat(
    system,
    q0,
    qf,
    T: float,
    *,
    v0=None,
    vf=None,
    basis=None,
    cost=None,
    constraints=None,
    timepts=None,
    transform=None,
) -> Plan:
    """Flatness-based point-to-point planning with :func:`control.flatsys.point_to_point`.

    The problem is posed on the chained form of ``system`` (see :func:`nonholonomic.planning.transform_for`)
    and solved by python-control; the returned :class:`~nonholonomic.planning.Plan` maps it back.

    Parameters
    ----------
    system, q0, qf, T
        As for :func:`nonholonomic.planning.steer`.
    v0, vf : array_like, optional
        The system's inputs at the two ends (default: those giving the chained inputs ``(dx1 / T, 0, ...)``).
        The flat parametrization needs ``u1 != 0``: x1 must move.
    basis : control.flatsys.BasisFamily, optional
        Default ``PolyFamily(2 * (max chain length + 1))``.
    cost, constraints
        ``integral_cost`` and ``trajectory_constraints`` of :func:`control.flatsys.point_to_point`, written on
        the
        chained state and input.
    timepts : array_like, optional
        Collocation times for the cost and constraints (default 30 points on [0, T]).
    transform : optional
        The chained-form transformation to use (default :func:`nonholonomic.planning.transform_for`).

    Returns
    -------
    Plan
        ``method == "flatness"``; ``plan.trajectory`` is python-control's :class:`SystemTrajectory`.

    Examples
    --------
    A lane change of the car at cruising speed: 4 m forward, 1 m to the left, in 4 s.

    >>> import numpy as np, nonholonomic as nh
    >>> car = nh.models.kinematic_car()
    >>> plan = steer_flat(car, [0, 0, 0, 0], [4.0, 1.0, 0, 0], 4.0)
    >>> bool(np.abs(plan.states([4.0])[0] - [4, 1, 0, 0]).max() < 1e-9)
    True
    """
    import control.flatsys as fs

    where = "steer_flat"
    T = check_scalar(T, "T", where=where, positive=True)
    transform = transform_for(system, transform)
    flat = flat_system(transform.chained)
    q0 = check_array(q0, "q0", where=where, shape=(system.n,))
    qf = check_array(qf, "qf", where=where, shape=(system.n,))
    x0, xf, u0, uf = _end_points(transform, q0, qf, v0, vf, T, where)
    if basis is None:
        basis = fs.PolyFamily(2 * flat.flag_length, T)
    if timepts is None:
        timepts = np.linspace(0.0, T, 30)
    timepts = np.asarray(timepts, dtype=float)
    traj = fs.point_to_point(
        flat, timepts, x0, u0, xf, uf, basis=basis, integral_cost=cost, trajectory_constraints=constraints
    )
    polynomials = _polynomial_outputs(flat, traj, basis, T)
    plan = Plan(
        system=system,
        transform=transform,
        method="flatness",
        q0=q0,
        qf=qf,
        duration=T,
        segments=[],
        curve=_FlatCurve(flat, traj, polynomials),
    )
    check_in_domain(plan)
    return plan


def _end_points(transform, q0, qf, v0, vf, T: float, where: str) -> tuple[np.ndarray, ...]:
    """Chained states and inputs at both ends (refused unless u1 != 0 at both: x1 must move)."""
    x0 = np.asarray(transform.to_chained(q0), dtype=float)
    xf = np.asarray(transform.to_chained(qf), dtype=float)
    default = np.zeros(transform.chained.m)
    default[0] = (xf[0] - x0[0]) / T
    u0 = default if v0 is None else np.asarray(transform.inputs_to_chained(q0, v0), dtype=float)
    uf = default if vf is None else np.asarray(transform.inputs_to_chained(qf, vf), dtype=float)
    if abs(u0[0]) < 1e-9 or abs(uf[0]) < 1e-9:
        raise ArgumentError(
            where,
            "v0, vf",
            "inputs with u1 != 0 at both ends (the flat outputs need x1 to move: u1 = x1')",
            received_text=f"u1 = {u0[0]:g} at the start and {uf[0]:g} at the end",
        )
    return x0, xf, u0, uf


class _FlatCurve:
    """A flat trajectory as a plan's curve (:class:`Plan`): chained states and inputs at many times.

    Evaluated with numpy polynomials when the basis is one, else through python-control's trajectory.
    """

    def __init__(self, flat, traj, polynomials) -> None:
        self.flat_system, self.trajectory, self.polynomials = flat, traj, polynomials
        self.input_column = None if polynomials is None else _input_column(flat, polynomials)

    def __call__(self, t) -> tuple[np.ndarray, np.ndarray]:
        """States (N, n) and inputs (N, m) at the times t."""
        t = np.asarray(t, dtype=float)
        if self.polynomials is None:  # another basis (B-splines): evaluate python-control's trajectory
            return _evaluate(self.flat_system, self.trajectory, t)
        length = self.flat_system.flag_length
        zflag = [[P.deriv(k)(t) if k else P(t) for k in range(length)] for P in self.polynomials]
        x, u = self.flat_system.reverse_chained(zflag)
        return x.T, u.T

    def states(self, t) -> np.ndarray:
        """The chained states at the times t."""
        return self(t)[0]

    def inputs(self, t) -> np.ndarray:
        """The chained inputs at the times t."""
        return self(t)[1]
