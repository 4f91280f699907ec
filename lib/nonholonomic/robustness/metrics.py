"""Per-run measures of a closed loop's performance, from its error norm and its applied inputs.

All functions take the sample times ``t`` (K + 1,), the error norms ``e`` (N, K + 1) and, for the input
measures, the applied inputs ``w`` (N, K, m) held over each interval; they return one value per run.

* :func:`ultimate_bound`: ``sup |e|`` over the last ``tail`` fraction of the horizon;
* :func:`time_to_epsilon`: the first sample time after which ``|e| <= eps`` for good (``inf``: never);
* :func:`decay_rate`: ``-d log|e| / dt`` fitted by least squares over the transient (until ``|e|`` first
  reaches twice the ultimate bound);
* :func:`integral_square_error` (ISE): ``int |e|^2 dt`` (trapezoids);
* :func:`peak_input`, :func:`rms_input`: ``max_k max_i |w_i|`` and ``sqrt(mean_k sum_i w_i^2)``;
* :func:`total_variation`: ``sum_k sum_i |w_{k+1,i} - w_{k,i}|``, the chattering of a held input.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "METRICS",
    "decay_rate",
    "integral_square_error",
    "metrics",
    "peak_input",
    "rms_input",
    "time_to_epsilon",
    "total_variation",
    "ultimate_bound",
]

#: Names of :func:`metrics`' entries, in order.
METRICS = (
    "ultimate_bound",
    "time_to_epsilon",
    "decay_rate",
    "ise",
    "peak_input",
    "rms_input",
    "total_variation",
)


def _times_and_errors(t, e, where: str) -> tuple[np.ndarray, np.ndarray]:
    """``t`` a finite increasing grid of at least two times; ``e`` (N, len(t)) real, non-negative, no NaN.

    An error norm may be ``+inf`` (a run that stopped: :func:`~nonholonomic.robustness.monte_carlo` marks
    its samples after the stop so), never NaN or negative.
    """
    from ..core.errors import ArgumentError
    from ..core.validation import check_array, check_time_grid

    t = check_time_grid(t, "t", where=where, start=None, min_size=2)
    e = np.atleast_2d(check_array(e, "e", where=where, ndim=(1, 2), finite=False))
    if e.shape[1] != t.size:
        raise ArgumentError(where, "e", f"one error norm per time of t: shape (N, {t.size})",
                            received_text=f"shape {np.shape(e)}")  # fmt: skip
    if np.isnan(e).any() or (e < 0).any():
        bad = np.argwhere(np.isnan(e) | (e < 0))[0]
        raise ArgumentError(
            where, "e", "error norms (non-negative, +inf only after a stop, never NaN)",
            received_text=f"{e[tuple(bad)]} at index {tuple(int(i) for i in bad)}",
        )  # fmt: skip
    return t, e


def _tail(tail, where: str) -> float:
    from ..core.validation import check_scalar

    return check_scalar(tail, "tail", where=where, positive=True, high=1.0, expected="a fraction in (0, 1]")


def _inputs(w, where: str, rows: int | None = None, samples: int | None = None) -> np.ndarray:
    from ..core.errors import ArgumentError
    from ..core.validation import check_array

    w = check_array(w, "w", where=where, ndim=3)
    if w.shape[1] == 0 or w.shape[2] == 0:
        raise ArgumentError(
            where, "w", "inputs of shape (N, K, m) with K, m >= 1", received_text=f"shape {w.shape}"
        )
    if (rows is not None and w.shape[0] != rows) or (samples is not None and w.shape[1] != samples):
        raise ArgumentError(
            where, "w", f"one row per run of e and one input per interval of t: shape ({rows}, {samples}, m)",
            received_text=f"shape {w.shape}",
        )  # fmt: skip
    return w


def _tail_start(t: np.ndarray, tail: float) -> int:
    return int(np.searchsorted(t, t[-1] - tail * (t[-1] - t[0]) - 1e-12 * max(1.0, abs(t[-1]))))


def ultimate_bound(t: np.ndarray, e: np.ndarray, tail: float = 0.25) -> np.ndarray:
    """``max |e|`` over the last ``tail`` of the horizon, per run.

    Parameters
    ----------
    t, e : arrays
        The sample times and error norms of the module docstring.
    tail : float
        The final fraction of the horizon.

    Returns
    -------
    (N,) array
        The bound of each run.

    Examples
    --------
    >>> t = np.linspace(0, 4, 5)
    >>> ultimate_bound(t, np.array([[4.0, 3, 2, 1, 0.5]]), tail=0.25)
    array([1.])
    """
    where = "ultimate_bound"
    t, e = _times_and_errors(t, e, where)
    return np.max(e[:, _tail_start(t, _tail(tail, where)) :], axis=1)


def time_to_epsilon(t: np.ndarray, e: np.ndarray, eps: float) -> np.ndarray:
    """The first sample time from which ``|e| <= eps`` to the end (``inf`` if it ends above ``eps``).

    Parameters
    ----------
    t, e : arrays
        The sample times and error norms of the module docstring.
    eps : float
        The level.

    Returns
    -------
    (N,) array
        A sample time per run, ``inf`` where the run ends above ``eps``.

    Examples
    --------
    >>> t = np.arange(5.0)
    >>> time_to_epsilon(t, np.array([[3.0, 0.5, 2, 0.5, 0.1], [3, 2, 2, 2, 2]]), 1.0)
    array([ 3., inf])
    """
    from ..core.validation import check_scalar

    t, e = _times_and_errors(t, e, "time_to_epsilon")
    eps = check_scalar(eps, "eps", where="time_to_epsilon", positive=True)
    above = e > eps
    out = np.full(e.shape[0], np.inf)
    for r in range(e.shape[0]):
        if not above[r, -1]:
            idx = np.nonzero(above[r])[0]
            out[r] = t[0] if idx.size == 0 else t[idx[-1] + 1]
    return out


def decay_rate(t: np.ndarray, e: np.ndarray, tail: float = 0.25) -> np.ndarray:
    """``-slope`` of ``log |e|`` against ``t`` over the transient (least squares); NaN under 3 points.

    The transient runs from the start to the first sample where ``|e|`` reaches twice the ultimate bound
    (the whole horizon if it never does).

    Parameters
    ----------
    t, e : arrays
        The sample times and error norms of the module docstring.
    tail : float
        The final fraction of the horizon of the ultimate bound.

    Returns
    -------
    (N,) array
        The rate (1/s) of each run, NaN for a transient of fewer than 3 positive samples.

    Examples
    --------
    >>> t = np.linspace(0, 10, 101)
    >>> float(np.round(decay_rate(t, np.exp(-0.7 * t)[None, :] + 1e-12)[0], 3))
    0.7
    """
    t, e = _times_and_errors(t, e, "decay_rate")
    bound = ultimate_bound(t, e, _tail(tail, "decay_rate"))
    out = np.full(e.shape[0], np.nan)
    for r in range(e.shape[0]):
        below = np.nonzero(e[r] <= 2 * bound[r])[0]
        stop = below[0] if below.size else e.shape[1]
        stop = max(stop, 1)
        window = slice(0, stop + 1)
        y = e[r, window]
        ok = np.isfinite(y) & (y > 0)
        if np.count_nonzero(ok) >= 3:
            out[r] = -np.polyfit(t[window][ok], np.log(y[ok]), 1)[0]
    return out


def integral_square_error(t: np.ndarray, e: np.ndarray) -> np.ndarray:
    """``int |e|^2 dt`` by trapezoids, per run.

    Parameters
    ----------
    t, e : arrays
        The sample times and error norms of the module docstring.

    Returns
    -------
    (N,) array
        In the units of ``e`` squared times seconds.

    Examples
    --------
    >>> integral_square_error(np.array([0.0, 1.0, 2.0]), np.array([[1.0, 1.0, 1.0]]))
    array([2.])
    """
    t, e = _times_and_errors(t, e, "integral_square_error")
    with np.errstate(invalid="ignore"):  # an infinite error (a stopped run) integrates to inf
        return np.trapezoid(e**2, t, axis=1)


def peak_input(w: np.ndarray) -> np.ndarray:
    """``max |w_i|`` over samples and inputs, per run.

    Parameters
    ----------
    w : array
        The applied inputs of the module docstring.

    Returns
    -------
    (N,) array

    Examples
    --------
    >>> peak_input(np.array([[[1.0, -3.0], [0.5, 2.0]]]))
    array([3.])
    """
    return np.max(np.abs(_inputs(w, "peak_input")), axis=(1, 2))


def rms_input(w: np.ndarray) -> np.ndarray:
    """``sqrt(mean_k |w_k|^2)`` (the Euclidean norm over inputs), per run.

    Parameters
    ----------
    w : (N, K, m) array
        The applied inputs, as in :func:`peak_input`.

    Returns
    -------
    (N,) array
        The root mean square over the K intervals (each of the same length).

    Examples
    --------
    >>> rms_input(np.array([[[3.0, 4.0], [3.0, 4.0]]]))
    array([5.])
    """
    w = _inputs(w, "rms_input")
    return np.sqrt(np.mean(np.sum(w**2, axis=2), axis=1))


def total_variation(w: np.ndarray) -> np.ndarray:
    """``sum_k sum_i |w_{k+1,i} - w_{k,i}|``, per run (chattering).

    Parameters
    ----------
    w : (N, K, m) array
        Held inputs; ``K - 1`` jumps per run and input are summed.

    Returns
    -------
    (N,) array
        Zero for a constant input.

    Examples
    --------
    >>> total_variation(np.array([[[0.0], [1.0], [0.0], [1.0]]]))
    array([3.])
    """
    return np.sum(np.abs(np.diff(_inputs(w, "total_variation"), axis=1)), axis=(1, 2))


def metrics(t: np.ndarray, e: np.ndarray, w: np.ndarray, *, eps: float, tail: float = 0.25) -> dict:
    """Every measure of this module, by the names of :data:`METRICS` (arrays of one value per run).

    Parameters
    ----------
    t, e, w : arrays
        The samples of the module docstring.
    eps : float
        The level of ``time_to_epsilon``.
    tail : float
        As for :func:`ultimate_bound`.

    Returns
    -------
    dict of str to (N,) array

    Examples
    --------
    >>> t = np.linspace(0.0, 4.0, 5)
    >>> m = metrics(t, np.array([[4.0, 2, 1, 0.5, 0.25]]), np.ones((1, 4, 2)), eps=1.0)
    >>> sorted(m) == sorted(METRICS), float(m["time_to_epsilon"][0]), float(m["total_variation"][0])
    (True, 2.0, 0.0)
    """
    from ..core.validation import check_scalar

    t, e = _times_and_errors(t, e, "metrics")
    _inputs(w, "metrics", rows=e.shape[0], samples=t.size - 1)
    check_scalar(eps, "eps", where="metrics", positive=True)
    _tail(tail, "metrics")
    return {
        "ultimate_bound": ultimate_bound(t, e, tail),
        "time_to_epsilon": time_to_epsilon(t, e, eps),
        "decay_rate": decay_rate(t, e, tail),
        "ise": integral_square_error(t, e),
        "peak_input": peak_input(w),
        "rms_input": rms_input(w),
        "total_variation": total_variation(w),
    }
