"""The compiled sampled-data loop: measure, compute, hold, integrate; many rows in parallel.

At the sample instants ``t_k = k h`` (k = 0 .. K-1) a digital controller

1. reads the measurement ``m_k = y(t_{k-d}) + n_{k-d}`` of the first ``n_measured`` plant states (``d``
   samples of delay; before the first ``d`` samples it reads the initial measurement ``m_0``), where ``n``
   is the noise given per row and sample (the kinematic plants: every state; the torpedo of
   :mod:`nonholonomic.dynamics`: its 17 states, not the inner loop's integrators);
2. evaluates its law (the generated ``law`` kernel of :mod:`nonholonomic.sim.sampled_kernels`) at
   ``(t_k, m_k, xi_k)``: the commanded input ``w_k`` and the compensator's derivative;
3. applies ``sat_L(g * w_k)`` (actuator gain error ``g``, then the actuator's limit ``L``, componentwise)
   and holds it over ``[t_k, t_k + h)`` (zero-order hold): the plant's parameter vector is the row's
   ``plant_parameters`` with the four held inputs written at ``input_offset`` (the kinematic plants:
   ``(w, current)`` at offset 0), and the plant is integrated by the compiled DOP853 of
   :mod:`nonholonomic.sim.dop853` with the plant's terminal events;
4. advances its compensator by one forward-Euler step, ``xi_{k+1} = xi_k + h xi'_k`` (the discrete
   compensator a digital implementation runs).

A row stops, with its own code, where the plant meets a singularity or diverges (integrator codes), where
the law's singular quantity at the measurement is within the margin (:data:`LAW_EVENT`) or where the law
returns a non-finite input (:data:`LAW_NONFINITE`).  Rows run on all cores (``numba.prange``); nothing
but compiled code runs inside the loop.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import types

from .dop853 import COMPLETED, JIT_OPTIONS, KERNEL, STEP_JIT_OPTIONS, f8, integrate, mat, vec

__all__ = ["LAW_EVENT", "LAW_NONFINITE", "sampled_batch"]

#: Codes of rows stopped by the law (beside the integrator's codes of :mod:`nonholonomic.sim.dop853`).
LAW_EVENT, LAW_NONFINITE = 10, 11

_cube = types.float64[:, :, ::1]
_SIGNATURE = types.void(
    KERNEL,  # law
    KERNEL,  # law events
    types.int64,  # number of law events
    KERNEL,  # plant
    KERNEL,  # plant events
    types.int64,  # number of plant events
    types.int64,  # n_plant
    types.int64,  # n_measured: the law reads plant states 0 .. n_measured - 1, then the compensator
    mat,  # S0 (N, n): plant then compensator states
    mat,  # P_law (N, n_p): the law's parameters (gains then reference parameters)
    mat,  # plant_parameters (N, m): the plant's parameter vector, the held input aside
    types.int64,  # input_offset: where the held input goes in the plant's parameter vector
    _cube,  # noise (N, K, n_measured)
    mat,  # gain (N, 4)
    mat,  # level (N, 4)
    f8,  # h
    types.int64,  # delay (samples)
    f8,  # rtol
    f8,  # atol
    mat,  # plant event sides (N, n_plant_events or 1)
    f8,  # margin
    f8,  # bound
    types.int64,  # step limit per interval
    _cube,  # Y (N, K + 1, n): states at the samples (frozen after a stop)
    _cube,  # W (N, K, 4): applied inputs (zero after a stop)
    types.int64[::1],  # code (N)
    types.int64[::1],  # samples completed (N)
    vec,  # t_stop (N)
    types.int64[::1],  # event index (N)
)


_STEP = STEP_JIT_OPTIONS


@numba.njit(**_STEP)
def _measure(Y, noise, row, k, delay, n_measured, n_plant, z):
    """``z``: the plant state measured ``delay`` samples ago (with its noise), then the compensator now."""
    j = k - delay if k >= delay else 0
    for i in range(n_measured):
        z[i] = Y[row, j, i] + noise[row, j, i]
    for i in range(z.size - n_measured):
        z[n_measured + i] = Y[row, k, n_plant + i]


@numba.njit(**_STEP)
def _law_stop(law_events, n_law_events, t, z, p, margin, g, out):
    """``(code, event)`` of a law that cannot be applied at the sample: a singular quantity within the
    margin (``LAW_EVENT``) or a non-finite output (``LAW_NONFINITE``); ``(COMPLETED, -1)`` otherwise."""
    if n_law_events > 0:
        law_events(t, z, p, g)
        for e in range(n_law_events):
            if not (abs(g[e]) > margin):
                return LAW_EVENT, e
    for i in range(out.size):
        if not math.isfinite(out[i]):
            return LAW_NONFINITE, -1
    return COMPLETED, -1


@numba.njit(**_STEP)
def _hold(out, gain, level, row, k, input_offset, pp, W):
    """The applied input (the law's, times the actuator gain, clipped at the level) into the plant's
    parameters ``pp`` and the record ``W[row, k]``."""
    for i in range(4):
        w = gain[row, i] * out[i]
        if w > level[row, i]:
            w = level[row, i]
        elif w < -level[row, i]:
            w = -level[row, i]
        pp[input_offset + i] = w
        W[row, k, i] = w


@numba.njit(**_STEP)
def _freeze(Y, W, row, done):
    """After a stop at sample ``done``: the state stays, the applied input is zero."""
    for k in range(done, W.shape[1]):
        for i in range(Y.shape[2]):
            Y[row, k + 1, i] = Y[row, done, i]
        for i in range(4):
            W[row, k, i] = 0.0


@numba.njit(_SIGNATURE, parallel=True, **JIT_OPTIONS)
def sampled_batch(
    law, law_events, n_law_events, plant, plant_events, n_plant_events, n_plant, n_measured, S0, P_law,
    plant_parameters, input_offset, noise, gain, level, h, delay, rtol, atol, sides, margin, bound,
    max_steps, Y, W, code, done, t_stop, event,
):  # fmt: skip
    """The sampled-data loop of the module docstring for every row of ``S0``."""
    N, n = S0.shape
    K = W.shape[1]
    n_compensator = n - n_plant
    for row in numba.prange(N):
        z = np.empty(n_measured + n_compensator)
        out = np.empty(n_compensator + 4)
        g = np.empty(max(n_law_events, 1))
        pp = plant_parameters[row].copy()
        y = np.empty(n_plant)
        y_stop = np.empty(n_plant)
        y_eval = np.empty((1, n_plant))
        t_eval = np.empty(1)
        for i in range(n):
            Y[row, 0, i] = S0[row, i]
        code[row], done[row], t_stop[row], event[row] = COMPLETED, K, K * h, -1
        for k in range(K):
            t = k * h
            _measure(Y, noise, row, k, delay, n_measured, n_plant, z)
            law(t, z, P_law[row], out)
            stop, which = _law_stop(law_events, n_law_events, t, z, P_law[row], margin, g, out)
            if stop != COMPLETED:
                code[row], event[row], done[row], t_stop[row] = stop, which, k, t
                break
            _hold(out, gain, level, row, k, input_offset, pp, W)
            for i in range(n_plant):
                y[i] = Y[row, k, i]
            t_eval[0] = t + h
            status, _, ts, which, _ = integrate(
                plant, plant_events, n_plant_events, y, pp, t, t + h, t_eval, rtol, atol, np.inf, h,
                sides[row], margin, bound, max_steps, y_eval, y_stop,
            )  # fmt: skip
            if status != COMPLETED:
                code[row], event[row], done[row], t_stop[row] = status, which, k, ts
                break
            for i in range(n_plant):
                Y[row, k + 1, i] = y_stop[i]
            for i in range(n_plant, n):
                Y[row, k + 1, i] = Y[row, k, i] + h * out[4 + i - n_plant]
        _freeze(Y, W, row, done[row])
