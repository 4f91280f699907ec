"""The dynamic extension of the chained form (seed §4.4) and the error dynamics it makes linear.

:func:`extended_system` is the one place the extended field is built: the chained form (3.24) with
``u1 = zeta1``, ``u4 = zeta2`` and the integrators ``zeta1' = r1``, ``zeta2' = r4`` (4.26).
:class:`~nonholonomic.control.controllers.DynamicExtension` derives its decoupling matrix (4.27) from it.
With
the law (4.29) each output error obeys ``e'' + kv e' + kp e = 0``; :func:`pd_response` solves it in
closed form, :func:`predicted_zeta1` is the compensator state it predicts (zeta1 = u1 must stay away
from 0), and :func:`zeta1_minimum` its smallest value.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp

from .base import CHAINED_STATES, chained_field

__all__ = ["extended_system", "output_derivatives", "pd_response", "predicted_zeta1", "zeta1_minimum"]


@cache
def extended_system() -> tuple[tuple[sp.Symbol, ...], tuple[sp.Symbol, ...], sp.Matrix]:
    """Symbols and field of the chained form extended by the integrators ``zeta1' = r1, zeta2' = r4``.

    Returns
    -------
    state : tuple
        ``(x1, ..., x6, zeta1, zeta2)`` (the chained symbols of :mod:`nonholonomic.control.controllers`).
    inputs : tuple
        The new inputs ``(r1, u2, u3, r4)``.
    field : sympy.Matrix
        ``(zeta1, u2, x2 zeta1, u3, x4 zeta1, zeta2, r1, r4)``: the chained form with ``u1 = zeta1``,
        ``u4 = zeta2``.

    Examples
    --------
    >>> state, inputs, field = extended_system()
    >>> [str(s) for s in state[6:]], [str(u) for u in inputs]
    (['zeta1', 'zeta2'], ['r1', 'u2', 'u3', 'r4'])
    >>> field.T
    Matrix([[zeta1, u2, x2*zeta1, u3, x4*zeta1, zeta2, r1, r4]])
    """
    zeta1, zeta2 = sp.symbols("zeta1 zeta2", real=True)
    r1, u2, u3, r4 = sp.symbols("r1 u2 u3 r4", real=True)
    plant = chained_field() * sp.Matrix([zeta1, u2, u3, zeta2])  # u1 = zeta1, u4 = zeta2
    return (*CHAINED_STATES, zeta1, zeta2), (r1, u2, u3, r4), sp.Matrix([*plant, r1, r4])


@cache
def output_derivatives() -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """The outputs ``z = (x1, x3, x5, x6)`` and their first two derivatives along the extended field.

    Returns
    -------
    tuple of sympy.Matrix
        ``z``, ``z'`` (free of the inputs) and ``z''`` (affine in ``(r1, u2, u3, r4)``, expanded).

    Examples
    --------
    >>> z, zdot, zddot = output_derivatives()
    >>> zdot.T
    Matrix([[zeta1, x2*zeta1, x4*zeta1, zeta2]])
    """
    from .dynamic import DynamicExtension

    state, _, field = extended_system()
    z = DynamicExtension.outputs()
    zdot = z.jacobian(state) * field
    zddot = zdot.jacobian(state) * field
    return z, zdot, zddot.applyfunc(sp.expand)


def pd_response(times, e0: float, de0: float, kp: float, kv: float) -> tuple[np.ndarray, np.ndarray]:
    """``(e(t), e'(t))`` of ``e'' + kv e' + kp e = 0`` from ``(e0, de0)``, in closed form (vectorized).

    Uses ``exp(A t) = exp(mu t) (cosh(d t) I + sinh(d t)/d (A - mu I))`` for the companion matrix ``A``,
    with ``mu = -kv/2`` and ``d = sqrt(mu^2 - kp)`` (complex for complex poles; ``sinh(d t)/d -> t`` for a
    double pole).

    Parameters
    ----------
    times : array_like
        The times.
    e0, de0 : float
        The initial error and its rate.
    kp, kv : float
        The gains (poles: the roots of ``s^2 + kv s + kp``).

    Returns
    -------
    tuple of numpy.ndarray
        ``e(t)`` and ``e'(t)``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.array([0.0, 0.5, 1.0])
    >>> e, de = pd_response(t, 1.0, 0.0, 4.0, 4.0)  # double pole at -2: e = (1 + 2t) exp(-2t)
    >>> bool(np.allclose(e, (1 + 2 * t) * np.exp(-2 * t)) and np.allclose(de, -4 * t * np.exp(-2 * t)))
    True
    """
    t = np.asarray(times, dtype=float)
    mu = -kv / 2
    d = np.lib.scimath.sqrt(mu**2 - kp)
    cosh = np.cosh(d * t)
    sinh_over_d = t * np.ones_like(cosh) if abs(d) < 1e-9 else np.sinh(d * t) / d
    growth = np.exp(mu * t)
    # A - mu I = [[-mu, 1], [-kp, -kv - mu]]
    e = growth * (cosh * e0 + sinh_over_d * (-mu * e0 + de0))
    de = growth * (cosh * de0 + sinh_over_d * (-kp * e0 + (-kv - mu) * de0))
    return np.real(e), np.real(de)


def predicted_zeta1(times, d: float, v: float, kp: float, kv: float) -> np.ndarray:
    """``zeta1(t) = x_d1' + e1'(t)`` predicted by ``e1'' + kv e1' + kp e1 = 0`` (for ``x_d1' = 1``).

    Parameters
    ----------
    times : array_like
        The times.
    d : float
        The initial output error ``x1(0) - x_d1(0)``.
    v : float
        Its rate ``zeta1(0) - x_d1'(0)``.
    kp, kv : float
        The gains of the first output.

    Returns
    -------
    numpy.ndarray
        The predicted ``zeta1`` at each of ``times``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 3, 3001)
    >>> zeta1 = predicted_zeta1(t, 1.0, 0.0, 4.0, 4.0)  # scenario B: e1 = (1 + 2t) exp(-2t)
    >>> round(float(zeta1.min()), 6), round(float(t[zeta1.argmin()]), 3), round(1 - 2 / np.e, 6)
    (0.264241, 0.5, 0.264241)
    """
    return 1.0 + pd_response(times, d, v, kp, kv)[1]


def zeta1_minimum(d: float, v: float, kp: float, kv: float, t_final: float = 20.0) -> tuple[float, float]:
    """Minimum of the predicted ``zeta1`` (:func:`predicted_zeta1`) over ``[0, t_final]`` and its time.

    Parameters
    ----------
    d, v : float
        The initial output error and its rate (see :func:`predicted_zeta1`).
    kp, kv : float
        The gains.
    t_final : float, optional
        The horizon (default 20 s).

    Returns
    -------
    tuple of float
        The minimum and the time it is reached.

    Examples
    --------
    >>> value, when = zeta1_minimum(1.0, 0.0, 4.0, 4.0)
    >>> round(value, 4), round(when, 3)
    (0.2642, 0.5)
    """
    times = np.linspace(0.0, t_final, 20001)
    zeta1 = predicted_zeta1(times, d, v, kp, kv)
    k = int(np.argmin(zeta1))
    return float(zeta1[k]), float(times[k])
