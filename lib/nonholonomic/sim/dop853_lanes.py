"""Batches in lockstep: several rows of a batch advanced by one DOP853 step together ("lanes").

A step of :func:`nonholonomic.sim.dop853.integrate` is latency-bound: each of its twelve stages waits for
the previous stage's right-hand side, and a small closed loop leaves the processor idle most of the time.
Rows of a batch are independent, so :func:`integrate_lanes` advances a group of rows (the lanes) with one
step size: each stage evaluates a *lane kernel* (see :func:`nonholonomic.sim.codegen.lane_kernel_source`)
on all lanes at once, the stage sums run over contiguous lane columns, and the reference's signals, which
depend only on time when the rows share their parameters, are computed once per stage for the group.

The step size is controlled by the largest of the lanes' error norms (each lane's norm is scipy's), so every
lane is integrated at least as accurately as its tolerances ask; the step sequence differs from a row
integrated alone, and the results agree with it to the order of the tolerances, not to round-off.

Anything out of the ordinary is left to the one-row integrator, whose semantics are the reference: a lane
whose start or stage is not finite, whose event margin or divergence bound is crossed, or whose group reaches
the step limit or a step below round-off, is marked in ``redo`` and stops taking part in the group; the
caller integrates those rows again with :func:`nonholonomic.sim.dop853_batch.integrate_batch`.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import types

from .dop853 import (
    A_COLUMNS,
    A_COUNT,
    COMPLETED,
    E3,
    E5,
    JIT_OPTIONS,
    N_EXTENDED,
    N_STAGES,
    POWER,
    STEP_JIT_OPTIONS,
    A,
    B,
    C,
    D,
    Kernel,
    f8,
    initial_step,
    margin_values,
    mat,
    next_step,
)
from .dop853_batch import BATCH_SIGNATURE

__all__ = ["DEFAULT_LANES", "LANE_KERNEL", "LaneKernel", "integrate_lanes"]

#: A lane kernel ``(t, Y (n, lanes), P (n_p, lanes or 1), OUT (n, lanes)) -> None``.
LANE_KERNEL = types.FunctionType(types.void(f8, mat, mat, mat))

#: Rows per group (measured on scenario A: 1 -> 16 lanes cut the time per row 3.4x, 32 lanes 3.9x; wider
#: groups share one step size among more rows, which costs steps when the rows differ).
DEFAULT_LANES = 16


@numba.njit(**STEP_JIT_OPTIONS)
def _stage_state(K, s, y, h, tmp):
    """``tmp = y + h sum_j A[s, j] K[j]`` for every lane (the same sums, in the same order, as one row's)."""
    n, L = y.shape
    for i in range(n):
        for lane in range(L):
            tmp[i, lane] = 0.0
    for q in range(A_COUNT[s]):
        j = A_COLUMNS[s, q]
        a = A[s, j]
        for i in range(n):
            for lane in range(L):
                tmp[i, lane] += K[j, i, lane] * a
    for i in range(n):
        for lane in range(L):
            tmp[i, lane] = y[i, lane] + tmp[i, lane] * h


@numba.njit(**STEP_JIT_OPTIONS)
def _rk_step(rhs, t, y, f, h, P, K, y_new, tmp):
    n, L = y.shape
    for i in range(n):
        for lane in range(L):
            K[0, i, lane] = f[i, lane]
    for s in range(1, N_STAGES):
        _stage_state(K, s, y, h, tmp)
        rhs(t + C[s] * h, tmp, P, K[s])
    for i in range(n):
        for lane in range(L):
            acc = 0.0
            for j in range(N_STAGES):
                acc += K[j, i, lane] * B[j]
            y_new[i, lane] = y[i, lane] + h * acc
    rhs(t + h, y_new, P, K[N_STAGES])


@numba.njit(**STEP_JIT_OPTIONS)
def _error_norms(K, h, y, y_new, rtol, atol, out):
    """Each lane's error norm (scipy's); ``inf`` where the lane's new state or derivative is not finite."""
    n, L = y.shape
    for lane in range(L):
        e5 = 0.0
        e3 = 0.0
        finite = True
        for i in range(n):
            scale = atol + max(abs(y[i, lane]), abs(y_new[i, lane])) * rtol
            a5 = 0.0
            a3 = 0.0
            for j in range(N_STAGES + 1):
                a5 += K[j, i, lane] * E5[j]
                a3 += K[j, i, lane] * E3[j]
            a5 /= scale
            a3 /= scale
            e5 += a5 * a5
            e3 += a3 * a3
            if not math.isfinite(K[N_STAGES, i, lane]):
                finite = False
        if e5 == 0.0 and e3 == 0.0:
            value = 0.0
        else:
            value = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)
        out[lane] = value if (finite and math.isfinite(value)) else np.inf


@numba.njit(**JIT_OPTIONS)
def _dense_coefficients(rhs, t_old, h, y_old, y, f, P, K, F, tmp):
    n, L = y.shape
    for s in range(N_STAGES + 1, N_EXTENDED):
        _stage_state(K, s, y_old, h, tmp)
        rhs(t_old + C[s] * h, tmp, P, K[s])
    for i in range(n):
        for lane in range(L):
            dy = y[i, lane] - y_old[i, lane]
            F[0, i, lane] = dy
            F[1, i, lane] = h * K[0, i, lane] - dy
            F[2, i, lane] = 2.0 * dy - h * (f[i, lane] + K[0, i, lane])
    for k in range(POWER - 3):
        for i in range(n):
            for lane in range(L):
                acc = 0.0
                for j in range(N_EXTENDED):
                    acc += D[k, j] * K[j, i, lane]
                F[3 + k, i, lane] = h * acc


@numba.njit(**STEP_JIT_OPTIONS)
def _dense_eval_lane(t, t_old, h, y_old, F, lane, out):
    x = (t - t_old) / h
    n = y_old.shape[0]
    for i in range(n):
        v = 0.0
        for r in range(POWER):
            v += F[POWER - 1 - r, i, lane]
            if r % 2 == 0:
                v *= x
            else:
                v *= 1.0 - x
        out[i] = v + y_old[i, lane]


@numba.njit(**STEP_JIT_OPTIONS)
def _gather(Y0, P, shared, r0, L):
    """The group's states as columns, and its parameters (one column when the rows share them)."""
    n, n_p = Y0.shape[1], P.shape[1]
    y = np.empty((n, L))
    for lane in range(L):
        for i in range(n):
            y[i, lane] = Y0[r0 + lane, i]
    columns = 1 if shared else L
    Pg = np.empty((n_p, columns))
    for lane in range(columns):
        for j in range(n_p):
            Pg[j, lane] = P[r0 + lane, j]
    return y, Pg


@numba.njit(**STEP_JIT_OPTIONS)
def _retire(lane, r0, active, redo):
    """Leave row ``r0 + lane`` to the one-row integrator; returns 1 (one active lane fewer)."""
    active[lane] = False
    redo[r0 + lane] = True
    return 1


@numba.njit(**STEP_JIT_OPTIONS)
def _start(rhs, events, n_events, t, y, f, P, r0, sides, margin, t_final, max_step, rtol, atol, first_step,
           active, redo, old_values):  # fmt: skip
    """Check each lane's start (finite derivative, event margins); the first step (given, or the smallest of
    the lanes' own first steps)."""
    n, L = y.shape
    column, f_column, tmp, f1 = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    m = max(n_events, 1)
    g, values = np.empty(m), np.empty(m)
    h_abs = np.inf
    for lane in range(L):
        finite = True
        for i in range(n):
            column[i] = y[i, lane]
            f_column[i] = f[i, lane]
            finite = finite and math.isfinite(f_column[i])
        if not finite:
            _retire(lane, r0, active, redo)
            continue
        p_row = P[r0 + lane]
        if n_events > 0:
            margin_values(events, n_events, t, column, p_row, sides[r0 + lane], margin, g, values)
            for k in range(n_events):
                old_values[k, lane] = values[k]
        if first_step <= 0.0:
            h_lane = initial_step(rhs, t, column, f_column, p_row, t_final, max_step, rtol, atol, tmp, f1)
            h_abs = min(h_abs, h_lane)
    return min(first_step, abs(t_final - t)) if first_step > 0.0 else h_abs


@numba.njit(**STEP_JIT_OPTIONS)
def _group_error(errors, active, redo, r0):
    """The largest error norm of the active lanes, after retiring those whose step is not finite."""
    error = 0.0
    retired = 0
    for lane in range(errors.size):
        if active[lane]:
            if errors[lane] == np.inf:
                retired += _retire(lane, r0, active, redo)
            elif errors[lane] > error:
                error = errors[lane]
    return error, retired


@numba.njit(**STEP_JIT_OPTIONS)
def _retire_crossings(events, n_events, t_new, y_new, P, r0, sides, margin, bound, active, redo, old_values):
    """After an accepted step: lanes that crossed an event margin or the divergence bound leave the group."""
    n, L = y_new.shape
    column = np.empty(n)
    m = max(n_events, 1)
    g, values = np.empty(m), np.empty(m)
    retired = 0
    for lane in range(L):
        if not active[lane]:
            continue
        largest = 0.0
        for i in range(n):
            column[i] = y_new[i, lane]
            a = abs(column[i])
            if a > largest or a != a:
                largest = a
        crossed = largest >= bound
        if n_events > 0:
            side = sides[r0 + lane]
            margin_values(events, n_events, t_new, column, P[r0 + lane], side, margin, g, values)
            for k in range(n_events):
                crossed = crossed or (old_values[k, lane] >= 0.0 and values[k] <= 0.0)
                old_values[k, lane] = values[k]
        if crossed:
            retired += _retire(lane, r0, active, redo)
    return retired


@numba.njit(**STEP_JIT_OPTIONS)
def _finish(t, t_final, y, r0, count, n_steps, active, redo, Y_stop, status, n_out, t_stop, event_index,
            steps):  # fmt: skip
    """Results of the lanes that completed; lanes of a group that gave up go to the one-row integrator."""
    n, L = y.shape
    for lane in range(L):
        if not active[lane]:
            continue
        if t < t_final:  # the group gave up (step limit, step below round-off)
            _retire(lane, r0, active, redo)
            continue
        row = r0 + lane
        status[row] = COMPLETED
        n_out[row] = count
        t_stop[row] = t
        event_index[row] = -1
        steps[row] = n_steps
        for i in range(n):
            Y_stop[row, i] = y[i, lane]


@numba.njit(**STEP_JIT_OPTIONS)
def _attempt_steps(rhs_lanes, t, y, f, h_abs, min_step, t_final, Pg, K, y_new, tmp, rtol, atol, errors, r0,
                   active, redo, n_active, n_steps, max_steps):  # fmt: skip
    """Group steps from ``t`` until one is accepted for every active lane (lanes whose step is not finite
    retire on the way).

    Returns ``(accepted, t_new, h, h_abs, n_active, n_steps)``; not ``accepted``: the group gives up (step
    limit, step below round-off) or has no active lane left.
    """
    rejected = False
    while True:
        n_steps += 1
        if h_abs < min_step or n_steps > max_steps:
            return False, t, 0.0, h_abs, n_active, n_steps
        t_new = min(t + h_abs, t_final)
        h = t_new - t
        h_abs = abs(h)
        _rk_step(rhs_lanes, t, y, f, h, Pg, K, y_new, tmp)
        _error_norms(K, h, y, y_new, rtol, atol, errors)
        error, retired = _group_error(errors, active, redo, r0)
        n_active -= retired
        if n_active == 0:
            return False, t_new, h, h_abs, n_active, n_steps
        h_abs = next_step(h_abs, error, rejected)
        if error < 1.0:
            return True, t_new, h, h_abs, n_active, n_steps
        rejected = True


@numba.njit(**STEP_JIT_OPTIONS)
def _start_outputs(t_eval, t, y, r0, Y_out):
    """Rows of ``Y_out`` at the output times at the start (the initial states); returns their number."""
    n, L = y.shape
    count = 0
    while count < t_eval.size and t_eval[count] <= t:
        for lane in range(L):
            for i in range(n):
                Y_out[r0 + lane, count, i] = y[i, lane]
        count += 1
    return count


@numba.njit(**STEP_JIT_OPTIONS)
def _dense_outputs(t_eval, count, t, t_new, h, y, F, r0, active, Y_out):
    """The active lanes' rows of ``Y_out`` at the output times up to ``t_new``; returns the new count."""
    while count < t_eval.size and t_eval[count] <= t_new:
        for lane in range(y.shape[1]):
            if active[lane]:
                _dense_eval_lane(t_eval[count], t, h, y, F, lane, Y_out[r0 + lane, count])
        count += 1
    return count


@numba.njit(**JIT_OPTIONS)
def _integrate_group(
    rhs_lanes, rhs, events, n_events, Y0, P, shared, r0, L, t0, t_final, t_eval, rtol, atol, max_step,
    first_step, sides, margin, bound, max_steps, Y_out, Y_stop, status, n_out, t_stop, event_index, steps,
    redo,
):  # fmt: skip
    """Rows ``r0 .. r0 + L - 1`` as lanes: the loop of :func:`nonholonomic.sim.dop853.integrate`."""
    n = Y0.shape[1]
    y, Pg = _gather(Y0, P, shared, r0, L)
    K = np.empty((N_EXTENDED, n, L))
    F = np.empty((POWER, n, L))
    y_new, f, tmp = np.empty((n, L)), np.empty((n, L)), np.empty((n, L))
    errors = np.empty(L)
    active = np.ones(L, dtype=np.bool_)
    old_values = np.empty((max(n_events, 1), L))
    t = t0
    rhs_lanes(t, y, Pg, f)
    h_abs = _start(
        rhs, events, n_events, t, y, f, P, r0, sides, margin, t_final, max_step, rtol, atol, first_step,
        active, redo, old_values,
    )  # fmt: skip
    n_active = int(np.sum(active))
    count = _start_outputs(t_eval, t, y, r0, Y_out)
    n_steps = 0
    while t < t_final and n_active > 0:
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        h_abs = min(max(h_abs, min_step), max_step)
        accepted, t_new, h, h_abs, n_active, n_steps = _attempt_steps(
            rhs_lanes, t, y, f, h_abs, min_step, t_final, Pg, K, y_new, tmp, rtol, atol, errors, r0, active,
            redo, n_active, n_steps, max_steps,
        )  # fmt: skip
        if not accepted:
            break
        n_active -= _retire_crossings(
            events, n_events, t_new, y_new, P, r0, sides, margin, bound, active, redo, old_values
        )
        if count < t_eval.size and t_eval[count] <= t_new:
            _dense_coefficients(rhs_lanes, t, h, y, y_new, K[N_STAGES], Pg, K, F, tmp)
            count = _dense_outputs(t_eval, count, t, t_new, h, y, F, r0, active, Y_out)
        t = t_new
        for i in range(n):
            for lane in range(L):
                y[i, lane] = y_new[i, lane]
                f[i, lane] = K[N_STAGES, i, lane]
    _finish(
        t, t_final, y, r0, count, n_steps, active, redo, Y_stop, status, n_out, t_stop, event_index, steps
    )


_BATCH = BATCH_SIGNATURE.args
#: :func:`nonholonomic.sim.dop853_batch.integrate_batch`'s arguments with the lane kernel first, whether
#: every row has the same parameters and the lanes per group after ``P``, and ``redo`` (N) last: the rows
#: left to the one-row integrator.
_LANES_SIGNATURE = types.void(
    LANE_KERNEL, *_BATCH[:5], types.boolean, types.int64, *_BATCH[5:], types.boolean[::1]
)


@numba.njit(_LANES_SIGNATURE, parallel=True, **JIT_OPTIONS)
def integrate_lanes(
    rhs_lanes, rhs, events, n_events, Y0, P, shared, lanes, t0, t_final, t_eval, rtol, atol, max_step,
    first_step, sides, margin, bound, max_steps, Y_out, Y_stop, status, n_out, t_stop, event_index, steps,
    redo,
):  # fmt: skip
    """Integrate the rows of ``Y0`` in groups of ``lanes``, groups in parallel; see the module's text.

    Rows that complete get the outputs of :func:`nonholonomic.sim.dop853_batch.integrate_batch`; every
    other row is flagged in ``redo`` (its outputs are left unset) for the one-row integrator.
    """
    N = Y0.shape[0]
    groups = (N + lanes - 1) // lanes
    for group in numba.prange(groups):
        r0 = group * lanes
        L = min(lanes, N - r0)
        _integrate_group(
            rhs_lanes, rhs, events, n_events, Y0, P, shared, r0, L, t0, t_final, t_eval, rtol, atol, max_step,
            first_step, sides, margin, bound, max_steps, Y_out, Y_stop, status, n_out, t_stop, event_index,
            steps, redo,
        )  # fmt: skip



class LaneKernel(Kernel):
    """A generated lane kernel ``(t, Y, P, OUT) -> None`` as a first-class numba function (by address).

    Parameters
    ----------
    dispatcher : numba dispatcher
        A kernel compiled with :data:`nonholonomic.sim.codegen.LANE_KERNEL_SIGNATURE`.

    Examples
    --------
    Three rows of ``y' = -k y`` with a shared ``k``, integrated in one lockstep group:

    >>> import numba, numpy as np, sympy as sp
    >>> from nonholonomic.sim.codegen import LANE_KERNEL_SIGNATURE, KERNEL_SIGNATURE
    >>> from nonholonomic.sim.dop853 import Kernel
    >>> @numba.njit(LANE_KERNEL_SIGNATURE)
    ... def decay_lanes(t, Y, P, OUT):
    ...     for lane in range(Y.shape[1]):
    ...         OUT[0, lane] = -P[0, 0] * Y[0, lane]
    >>> @numba.njit(KERNEL_SIGNATURE)
    ... def decay(t, y, p, out):
    ...     out[0] = -p[0] * y[0]
    >>> @numba.njit(KERNEL_SIGNATURE)
    ... def no_events(t, y, p, out):
    ...     pass
    >>> N, T = 3, 2
    >>> Y0, P = np.array([[1.0], [2.0], [3.0]]), np.ones((N, 1))
    >>> Y, Y_stop, t_stop = np.empty((N, T, 1)), np.empty((N, 1)), np.empty(N)
    >>> status, n_out, event, steps = (np.empty(N, dtype=np.int64) for _ in range(4))
    >>> redo = np.zeros(N, dtype=np.bool_)
    >>> integrate_lanes(LaneKernel(decay_lanes), Kernel(decay), Kernel(no_events), 0, Y0, P, True, 8,
    ...                 0.0, 1.0, np.array([0.0, 1.0]), 1e-10, 1e-12, np.inf, 0.0, np.ones((N, 1)), 1e-3,
    ...                 1e6, 10_000, Y, Y_stop, status, n_out, t_stop, event, steps, redo)
    >>> np.allclose(Y[:, 1, 0], Y0[:, 0] * np.exp(-1.0)), status.tolist(), redo.tolist()
    (True, [0, 0, 0], [False, False, False])
    """

    function_type = LANE_KERNEL
