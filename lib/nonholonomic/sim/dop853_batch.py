"""Batches on all cores: :func:`integrate` of :mod:`nonholonomic.sim.dop853` for many rows at once.

Kept apart from the single-run integrator so that a process that never runs a batch never compiles (or
loads) the parallel code.  Each row has its own initial state, parameter vector and step control; a row
that fails (singular, diverged, non-finite, step limit) never affects the others.
"""

from __future__ import annotations

import inspect

import numba
import numpy as np
from numba import types

from .dop853 import INTEGRATE_SIGNATURE, JIT_OPTIONS, KERNEL, f8, integrate, mat, vec

__all__ = ["evaluate_rows", "integrate_batch", "observe_rows"]


#: Arguments of :func:`integrate` that a batch gives per row (a row of a matrix, a matrix of a cube): the
#: initial state, the parameters, the events' sides, the output states and the final state.
_PER_ROW = ("y0", "p", "sides", "y_out", "y_stop")
#: The per-row results of a batch: status, n_out, t_stop, event index, steps (each of length N).
_ROW_RESULTS = (types.int64[::1], types.int64[::1], vec, types.int64[::1], types.int64[::1])


def _batched_arguments() -> list:
    """The argument types of :func:`integrate` with a leading row axis on the per-row arguments."""
    names = inspect.signature(integrate.py_func).parameters
    more = {vec: mat, mat: types.float64[:, :, ::1]}
    return [more[a] if name in _PER_ROW else a for name, a in zip(names, INTEGRATE_SIGNATURE.args)]


#: :func:`integrate`'s arguments for N rows, then the rows' results.
BATCH_SIGNATURE = types.void(*_batched_arguments(), *_ROW_RESULTS)


@numba.njit(BATCH_SIGNATURE, parallel=True, **JIT_OPTIONS)
def integrate_batch(
    rhs, events, n_events, Y0, P, t0, t_final, t_eval, rtol, atol, max_step, first_step, sides, margin, bound,
    max_steps, Y_out, Y_stop, status, n_out, t_stop, event_index, steps,
):  # fmt: skip
    """:func:`integrate` for every row of ``Y0`` (with parameters ``P[row]``), rows in parallel."""
    for row in numba.prange(Y0.shape[0]):
        s, m, ts, k, ns = integrate(
            rhs, events, n_events, Y0[row], P[row], t0, t_final, t_eval, rtol, atol, max_step, first_step,
            sides[row], margin, bound, max_steps, Y_out[row], Y_stop[row],
        )  # fmt: skip
        status[row] = s
        n_out[row] = m
        t_stop[row] = ts
        event_index[row] = k
        steps[row] = ns


@numba.njit(types.void(KERNEL, f8, mat, mat, mat), parallel=True, **JIT_OPTIONS)
def evaluate_rows(kernel, t, Y, P, out):
    """``out[r] = kernel(t, Y[r], P[r])`` for every row (event sides, initial signals of a batch)."""
    for r in numba.prange(Y.shape[0]):
        kernel(t, Y[r], P[r], out[r])


@numba.njit(
    types.void(
        KERNEL, types.int64, vec, types.float64[:, :, ::1], mat, types.int64[::1], types.float64[:, :, ::1]
    ),
    parallel=True,
    **JIT_OPTIONS,
)
def observe_rows(kernel, n_outputs, t, Y, P, columns, out):
    """``out[r, i] = kernel(t[i], Y[r, i], P[r])[columns]`` for every row and output time."""
    for r in numba.prange(Y.shape[0]):
        scratch = np.empty(n_outputs)
        for i in range(t.size):
            kernel(t[i], Y[r, i], P[r], scratch)
            for j in range(columns.size):
                out[r, i, j] = scratch[columns[j]]
