"""A compiled Dormand-Prince 8(5,3) integrator with dense output and terminal events (numba).

The method is scipy's ``DOP853`` step for step: the coefficient tables are read from
:mod:`scipy.integrate._ivp.dop853_coefficients`, the error norm is scipy's (the 5th- and 3rd-order
estimates blended as in Hairer's DOP853), and the step-size control is scipy's (safety 0.9, factors in
[0.2, 10], exponent -1/8, no growth after a rejection, the empirical first step of Hairer, Norsett and
Wanner, Sec. II.4).  Output times are served from the 7th-degree dense output of the step that contains
them, so results agree with :func:`scipy.integrate.solve_ivp` (``method="DOP853"``, ``t_eval``) to
round-off of the order of the tolerances.

What this integrator adds, and why it never hangs:

* **Terminal events** ``side_k * g_k(t, y) - margin <= 0``: a run stops where the signed singular quantity
  ``g_k`` (its sign at the start is ``side_k``) reaches the margin on its own side; the time is located by
  bisection on the dense output to round-off.
* **Divergence**: ``max_i |y_i|`` reaching ``bound`` stops the run (located the same way).
* **Non-finite derivatives**: a step whose stages are not finite is rejected and shortened; if the step
  falls below round-off the run stops with status ``NONFINITE`` at the last good state.  A non-finite
  derivative at the start stops it at once.
* **A step-count limit** (accepted plus rejected steps) ends runaway runs.

The right-hand side and the event function are first-class numba functions of the fixed signature
``(t, y, p, out) -> None`` (see :mod:`nonholonomic.sim.codegen`), so this module is compiled once, cached
on disk by numba, and serves every generated closed loop.  :mod:`nonholonomic.sim.dop853_batch` runs many rows
(each with its own initial state and parameter vector) in parallel with ``numba.prange``.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import types
from scipy.integrate._ivp import dop853_coefficients as _coefficients

__all__ = [
    "COMPLETED",
    "DIVERGED",
    "EVENT",
    "NONFINITE",
    "STEP_LIMIT",
    "TOO_SMALL",
    "evaluate_along",
    "integrate",
]

#: Status codes returned by :func:`integrate` (mapped to :class:`nonholonomic.sim.Status`).
COMPLETED, EVENT, DIVERGED, NONFINITE, STEP_LIMIT, TOO_SMALL = 0, 1, 2, 3, 4, 5

# Package-internal (not in __all__): the tableau, numba types, jit options and step helpers below are
# shared with dop853_batch, dop853_lanes and sampled, which import them by these names.
N_STAGES = _coefficients.N_STAGES  # 12
N_EXTENDED = _coefficients.N_STAGES_EXTENDED  # 16
POWER = _coefficients.INTERPOLATOR_POWER  # 7
A = np.ascontiguousarray(_coefficients.A, dtype=np.float64)
B = np.ascontiguousarray(_coefficients.B, dtype=np.float64)
C = np.ascontiguousarray(_coefficients.C, dtype=np.float64)
E3 = np.ascontiguousarray(_coefficients.E3, dtype=np.float64)
E5 = np.ascontiguousarray(_coefficients.E5, dtype=np.float64)
D = np.ascontiguousarray(_coefficients.D, dtype=np.float64)
# the nonzero columns of each row of A (50 of the 66 coefficients of the 12 stages are nonzero)
A_COUNT = np.array([np.count_nonzero(row) for row in A], dtype=np.int64)
A_COLUMNS = np.zeros(A.shape, dtype=np.int64)
for _row in range(A.shape[0]):
    A_COLUMNS[_row, : A_COUNT[_row]] = np.flatnonzero(A[_row])

_SAFETY = 0.9
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
_EXPONENT = -1.0 / 8.0  # -1 / (error estimator order 7 + 1)
_EPS = np.finfo(float).eps

f8 = types.float64
vec = types.float64[::1]
mat = types.float64[:, ::1]
KERNEL = types.FunctionType(types.void(f8, vec, vec, vec))
JIT_OPTIONS = {"cache": True, "nogil": True, "error_model": "numpy"}
# The stepper's small helpers are inlined into the step loop: a call with array arguments costs more than the
# work it does (about 30 % of a step).  No fastmath: the results round exactly as scipy's arithmetic does.
STEP_JIT_OPTIONS = {**JIT_OPTIONS, "inline": "always"}


@numba.njit(**STEP_JIT_OPTIONS)
def _all_finite(a: np.ndarray) -> bool:
    for v in a:
        if not math.isfinite(v):
            return False
    return True


@numba.njit(**JIT_OPTIONS)
def _rms(a, scale):
    s = 0.0
    for i in range(a.size):
        s += (a[i] / scale[i]) ** 2
    return math.sqrt(s / a.size)


@numba.njit(**JIT_OPTIONS)
def initial_step(rhs, t0, y0, f0, p, t_final, max_step, rtol, atol, tmp, f1):
    n = y0.size
    interval = abs(t_final - t0)
    if interval == 0.0:
        return 0.0
    scale = np.empty(n)
    for i in range(n):
        scale[i] = atol + abs(y0[i]) * rtol
    d0 = _rms(y0, scale)
    d1 = _rms(f0, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    for i in range(n):
        tmp[i] = y0[i] + h0 * f0[i]
    rhs(t0 + h0, tmp, p, f1)
    s = 0.0
    for i in range(n):
        s += ((f1[i] - f0[i]) / scale[i]) ** 2
    d2 = math.sqrt(s / n) / h0
    if not math.isfinite(d2):
        return h0  # the derivative is not finite near t0: start small, the step loop decides
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h0, h1, interval, max_step)


@numba.njit(**STEP_JIT_OPTIONS)
def _stage_state(K, s, y, h, tmp):
    """``tmp = y + h sum_j A[s, j] K[j]`` over the nonzero coefficients of stage ``s``."""
    n = y.size
    for i in range(n):
        tmp[i] = 0.0
    for q in range(A_COUNT[s]):
        j = A_COLUMNS[s, q]
        a = A[s, j]
        for i in range(n):
            tmp[i] += K[j, i] * a
    for i in range(n):
        tmp[i] = y[i] + tmp[i] * h


@numba.njit(**STEP_JIT_OPTIONS)
def _rk_step(rhs, t, y, f, h, p, K, y_new, tmp):
    """One DOP853 step; K[12] receives f(t + h, y_new)."""
    n = y.size
    for i in range(n):
        K[0, i] = f[i]
    for s in range(1, N_STAGES):
        _stage_state(K, s, y, h, tmp)
        rhs(t + C[s] * h, tmp, p, K[s])
    for i in range(n):
        acc = 0.0
        for j in range(N_STAGES):
            acc += K[j, i] * B[j]
        y_new[i] = y[i] + h * acc
    rhs(t + h, y_new, p, K[N_STAGES])


@numba.njit(**STEP_JIT_OPTIONS)
def _error_norm(K, h, y, y_new, rtol, atol):
    n = y.size
    e5 = 0.0
    e3 = 0.0
    for i in range(n):
        scale = atol + max(abs(y[i]), abs(y_new[i])) * rtol
        a5 = 0.0
        a3 = 0.0
        for j in range(N_STAGES + 1):
            a5 += K[j, i] * E5[j]
            a3 += K[j, i] * E3[j]
        a5 /= scale
        a3 /= scale
        e5 += a5 * a5
        e3 += a3 * a3
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)


@numba.njit(**JIT_OPTIONS)
def _dense_coefficients(rhs, t_old, h, y_old, y, f, p, K, F, tmp):
    """The interpolant of the last step (scipy's DOP853 dense output): three more stages."""
    n = y.size
    for s in range(N_STAGES + 1, N_EXTENDED):
        _stage_state(K, s, y_old, h, tmp)
        rhs(t_old + C[s] * h, tmp, p, K[s])
    for i in range(n):
        dy = y[i] - y_old[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (f[i] + K[0, i])
    for k in range(POWER - 3):
        for i in range(n):
            acc = 0.0
            for j in range(N_EXTENDED):
                acc += D[k, j] * K[j, i]
            F[3 + k, i] = h * acc


@numba.njit(**STEP_JIT_OPTIONS)
def _dense_eval(t, t_old, h, y_old, F, out):
    x = (t - t_old) / h
    n = y_old.size
    for i in range(n):
        v = 0.0
        for r in range(POWER):
            v += F[POWER - 1 - r, i]
            if r % 2 == 0:
                v *= x
            else:
                v *= 1.0 - x
        out[i] = v + y_old[i]


@numba.njit(**STEP_JIT_OPTIONS)
def margin_values(events, n_events, t, y, p, sides, margin, g, out):
    """``side_k g_k - margin`` (events) and ``bound``-style values are positive while the run is safe."""
    if n_events > 0:
        events(t, y, p, g)
        for k in range(n_events):
            out[k] = sides[k] * g[k] - margin


@numba.njit(**STEP_JIT_OPTIONS)
def _max_abs(y):
    m = 0.0
    for v in y:
        a = abs(v)
        if a > m or a != a:
            m = a
    return m


@numba.njit(**JIT_OPTIONS)
def _locate(events, n_events, which, t_old, t_new, h, y_old, F, p, sides, margin, bound, tmp, g, values):
    """Bisection on the dense output for the crossing of event ``which`` (``n_events``: divergence)."""
    lo = t_old
    hi = t_new
    for _ in range(200):
        if hi - lo <= 4.0 * _EPS * max(abs(lo), abs(hi), 1.0):
            break
        mid = 0.5 * (lo + hi)
        _dense_eval(mid, t_old, h, y_old, F, tmp)
        if which < n_events:
            margin_values(events, n_events, mid, tmp, p, sides, margin, g, values)
            v = values[which]
        else:
            v = bound - _max_abs(tmp)
        if v > 0.0:
            lo = mid
        else:
            hi = mid
    return hi


@numba.njit(**STEP_JIT_OPTIONS)
def next_step(h_abs, error, rejected):
    """scipy's step-size update after an error norm ``error`` (no growth right after a rejection)."""
    if error < 1.0:
        factor = _MAX_FACTOR if error == 0.0 else min(_MAX_FACTOR, _SAFETY * error**_EXPONENT)
        return h_abs * (min(1.0, factor) if rejected else factor)
    return h_abs * max(_MIN_FACTOR, _SAFETY * error**_EXPONENT)


INTEGRATE_SIGNATURE = types.Tuple((types.int64, types.int64, f8, types.int64, types.int64))(
    KERNEL,  # rhs
    KERNEL,  # events
    types.int64,  # number of events
    vec,  # y0
    vec,  # p
    f8,  # t0
    f8,  # t_final
    vec,  # t_eval (sorted, inside [t0, t_final])
    f8,  # rtol
    f8,  # atol
    f8,  # max_step
    f8,  # first_step (0: choose)
    vec,  # sides of the events (+1 or -1)
    f8,  # margin
    f8,  # divergence bound
    types.int64,  # step limit
    mat,  # y_out (len(t_eval), n)
    vec,  # y_stop (n): the state where the run ended
)


@numba.njit(INTEGRATE_SIGNATURE, **JIT_OPTIONS)
def integrate(
    rhs, events, n_events, y0, p, t0, t_final, t_eval, rtol, atol, max_step, first_step, sides, margin, bound,
    max_steps, y_out, y_stop,
):  # fmt: skip
    """Integrate ``y' = rhs(t, y, p)`` from ``t0`` to ``t_final``.

    Returns ``(status, n_out, t_stop, event_index, n_steps)``: the status code, the number of rows of
    ``y_out`` written (output times up to the end of the run), the time at which the run ended, the
    index of the event that stopped it (``n_events`` for divergence, -1 otherwise) and the number of
    attempted steps.  ``y_stop`` receives the state at ``t_stop``.

    One function on purpose: moving its step attempts, event search or output serving into inlined
    helpers (a few one-line ones among them) measurably slowed the sampled-data loops, whose runs are one or
    two steps long (3-7 % on 256 Monte-Carlo runs), and the step attempts alone a batch (7-11 %).  The one
    helper it calls, scipy's step-size rule :func:`next_step` (shared with the lanes), measured neutral.
    """
    n = y0.size
    n_eval = t_eval.size
    K = np.empty((N_EXTENDED, n))
    F = np.empty((POWER, n))
    y = y0.copy()
    y_new = np.empty(n)
    f = np.empty(n)
    tmp = np.empty(n)
    f1 = np.empty(n)
    g = np.empty(max(n_events, 1))
    h_old_vals = np.empty(max(n_events, 1))
    h_new_vals = np.empty(max(n_events, 1))
    scratch = np.empty(max(n_events, 1))
    t = t0
    h = 0.0
    t_new = t0
    i_eval = 0
    n_out = 0
    n_steps = 0
    rhs(t, y, p, f)
    if not _all_finite(f):
        y_stop[:] = y
        return NONFINITE, n_out, t, -1, n_steps
    margin_values(events, n_events, t, y, p, sides, margin, g, h_old_vals)
    # output times at the start
    while i_eval < n_eval and t_eval[i_eval] <= t:
        y_out[n_out, :] = y
        n_out += 1
        i_eval += 1
    if first_step > 0.0:
        h_abs = min(first_step, abs(t_final - t0))
    else:
        h_abs = initial_step(rhs, t, y, f, p, t_final, max_step, rtol, atol, tmp, f1)
    while t < t_final:
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        rejected = False
        nonfinite = False
        while True:
            if h_abs < min_step:
                y_stop[:] = y
                return (NONFINITE if nonfinite else TOO_SMALL), n_out, t, -1, n_steps
            n_steps += 1
            if n_steps > max_steps:
                y_stop[:] = y
                return STEP_LIMIT, n_out, t, -1, n_steps
            t_new = t + h_abs
            if t_new > t_final:
                t_new = t_final
            h = t_new - t
            h_abs = abs(h)
            _rk_step(rhs, t, y, f, h, p, K, y_new, tmp)
            error = _error_norm(K, h, y, y_new, rtol, atol)
            if not math.isfinite(error) or not _all_finite(K[N_STAGES]):
                nonfinite = True
                h_abs *= _MIN_FACTOR
                rejected = True
                continue
            nonfinite = False
            accepted = error < 1.0
            h_abs = next_step(h_abs, error, rejected)
            if accepted:
                break
            rejected = True
        # the step [t, t_new] is accepted; K[12] = f(t_new, y_new)
        dense_ready = False
        stop_which = -1
        t_stop = t_new
        if n_events > 0:
            margin_values(events, n_events, t_new, y_new, p, sides, margin, g, h_new_vals)
            for k in range(n_events):
                if h_old_vals[k] >= 0.0 and h_new_vals[k] <= 0.0:
                    if not dense_ready:
                        _dense_coefficients(rhs, t, h, y, y_new, K[N_STAGES], p, K, F, tmp)
                        dense_ready = True
                    root = _locate(
                        events, n_events, k, t, t_new, h, y, F, p, sides, margin, bound, tmp, g, scratch
                    )
                    if stop_which < 0 or root < t_stop:
                        stop_which = k
                        t_stop = root
        if _max_abs(y_new) >= bound:
            if not dense_ready:
                _dense_coefficients(rhs, t, h, y, y_new, K[N_STAGES], p, K, F, tmp)
                dense_ready = True
            root = _locate(
                events, n_events, n_events, t, t_new, h, y, F, p, sides, margin, bound, tmp, g, scratch
            )
            if stop_which < 0 or root < t_stop:
                stop_which = n_events
                t_stop = root
        if stop_which >= 0:
            while i_eval < n_eval and t_eval[i_eval] <= t_stop:
                _dense_eval(t_eval[i_eval], t, h, y, F, y_out[n_out])
                n_out += 1
                i_eval += 1
            _dense_eval(t_stop, t, h, y, F, y_stop)
            status = EVENT if stop_which < n_events else DIVERGED
            return status, n_out, t_stop, stop_which, n_steps
        if i_eval < n_eval and t_eval[i_eval] <= t_new:
            if not dense_ready:
                _dense_coefficients(rhs, t, h, y, y_new, K[N_STAGES], p, K, F, tmp)
                dense_ready = True
            while i_eval < n_eval and t_eval[i_eval] <= t_new:
                _dense_eval(t_eval[i_eval], t, h, y, F, y_out[n_out])
                n_out += 1
                i_eval += 1
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
            f[i] = K[N_STAGES, i]
        for k in range(n_events):
            h_old_vals[k] = h_new_vals[k]
    y_stop[:] = y
    return COMPLETED, n_out, t, -1, n_steps


@numba.njit(types.void(KERNEL, vec, mat, vec, mat), **JIT_OPTIONS)
def evaluate_along(kernel, t, Y, p, out):
    """``out[i] = kernel(t[i], Y[i], p)`` for every output time (post-processing a run)."""
    for i in range(t.size):
        kernel(t[i], Y[i], p, out[i])


class Kernel(types.WrapperAddressProtocol):
    """A generated kernel ``(t, y, p, out) -> None`` that numba functions take as a first-class function.

    The machine address is looked up once (passing the numba dispatcher itself would look it up at every
    call); calling the object from Python calls the compiled kernel.
    """

    #: the numba function type the kernel is passed as
    function_type = KERNEL

    def __init__(self, dispatcher) -> None:
        from numba.experimental.function_type import _get_wrapper_address

        self.dispatcher = dispatcher
        self._signature = self.function_type.signature
        self._address = _get_wrapper_address(dispatcher, self._signature)

    def __wrapper_address__(self) -> int:
        return self._address

    def signature(self):
        return self._signature

    def __call__(self, t, y, p, out) -> None:
        self.dispatcher(t, y, p, out)
