"""Convergence diagnostics: when does a signal settle, and is its decay exponential or algebraic?

:func:`settling_time` is the time from which a magnitude stays below a level; :func:`period_envelope`
is the largest magnitude over each period of an oscillation (what a figure of a fast oscillation over a
long run shows as a band). :func:`fit_decay` fits ``log|e|`` against ``t`` (exponential:
``|e| ~ exp(-lambda t)``) and against ``log t`` (algebraic: ``|e| ~ t^(-p)``) over a window and reports
both slopes with their coefficients of determination.  Smooth time-varying feedback of a driftless
system cannot be exponentially stabilizing in the usual sense; its decay is algebraic (seed ref. [3]),
which the fit makes visible.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..core.errors import ArgumentError
from ..core.validation import check_array, check_scalar, check_time_grid

__all__ = ["DecayFit", "fit_decay", "period_envelope", "settling_time", "time_to_fraction"]


@dataclass(frozen=True)
class DecayFit:
    """Result of :func:`fit_decay`.

    Attributes
    ----------
    window : (float, float)
        The time window fitted.
    exponential_rate : float
        ``lambda`` in ``|e| ~ exp(-lambda t)`` (positive for decay).
    exponential_r2 : float
        R^2 of the log-linear fit.
    algebraic_exponent : float
        ``p`` in ``|e| ~ t^(-p)`` (positive for decay).
    algebraic_r2 : float
        R^2 of the log-log fit.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 20, 201)
    >>> fit = fit_decay(t, 3 * np.exp(-2 * t))
    >>> round(fit.exponential_rate, 6), round(fit.exponential_r2, 6), fit.window
    (2.0, 1.0, (10.0, 20.0))
    """

    window: tuple[float, float]
    exponential_rate: float
    exponential_r2: float
    algebraic_exponent: float
    algebraic_r2: float

    @property
    def better(self) -> str:
        """``"exponential"`` or ``"algebraic"``: whichever fit explains more of the variance."""
        return "exponential" if self.exponential_r2 >= self.algebraic_r2 else "algebraic"

    def as_dict(self) -> dict:
        """The fields as a JSON-ready dictionary, with ``window`` as a list and the ``better`` verdict.

        Examples
        --------
        >>> fit = DecayFit((1.0, 2.0), 0.1, 0.5, 1.5, 0.9)
        >>> fit.as_dict()["window"], fit.as_dict()["better"]
        ([1.0, 2.0], 'algebraic')
        """
        return {**asdict(self), "window": list(self.window), "better": self.better}


def _r2(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    slope, intercept = np.polyfit(x, y, 1)
    residual = y - (slope * x + intercept)
    total = np.sum((y - y.mean()) ** 2)
    return float(slope), float(1.0 - np.sum(residual**2) / total) if total > 0 else 1.0


def fit_decay(time, values, *, window: tuple[float, float] | None = None) -> DecayFit:
    """Fit exponential and algebraic decay laws to positive ``values`` over ``window``.

    Parameters
    ----------
    time, values : arrays of the same length
        ``values`` are magnitudes (for example a norm); non-positive ones are ignored.
    window : (t0, t1), optional
        Default: the second half of the run (transients excluded), with ``t0 > 0``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 50, 501)
    >>> fit_decay(t, np.exp(-0.5 * t)).better
    'exponential'
    >>> fit = fit_decay(t, (1 + t) ** -0.5)
    >>> fit.better, round(fit.algebraic_exponent, 2)
    ('algebraic', 0.49)
    """
    where = "fit_decay"
    t = check_time_grid(time, "time", where=where, start=None, min_size=3)
    v = check_array(values, "values", where=where, shape=(len(t),), finite=False)
    if window is None:
        window = (max(t[-1] / 2, t[t > 0][0] if np.any(t > 0) else 1.0), float(t[-1]))
    w = check_array(window, "window", where=where, shape=(2,))
    t0, t1 = float(w[0]), float(w[1])
    if not (0 < t0 < t1):
        raise ArgumentError(where, "window", "(t0, t1) with 0 < t0 < t1", window)
    keep = (t >= t0) & (t <= t1) & (v > 0) & np.isfinite(v)
    if np.count_nonzero(keep) < 3:
        raise ArgumentError(where, "values", "at least three positive, finite samples in the window", window)
    log_v = np.log(v[keep])
    rate, r2_exp = _r2(t[keep], log_v)
    exponent, r2_alg = _r2(np.log(t[keep]), log_v)
    return DecayFit((t0, t1), -rate, r2_exp, -exponent, r2_alg)


def _magnitudes(time, values, *, where: str) -> tuple[np.ndarray, np.ndarray]:
    """Checked sample times (T,) and, per time, the largest magnitude of ``values`` (T,) or (T, k)."""
    t = check_time_grid(time, "time", where=where, start=None)
    v = check_array(values, "values", where=where, ndim=(1, 2), finite=False)
    if len(v) != len(t):
        raise ArgumentError(where, "values", f"{len(t)} rows (one per time)", received_text=f"{len(v)}")
    return t, np.abs(v).reshape(len(t), -1).max(axis=1)


def settling_time(time, values, level: float) -> float | None:
    """The time from which ``|values|`` stays at or below ``level``; None if the last sample is above it.

    Parameters
    ----------
    time : (T,) array
        Increasing sample times.
    values : (T,) or (T, k) array
        Magnitudes or signed signals; with several columns, the largest magnitude per time counts.
    level : float
        The non-negative threshold; NaN samples count as above it.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 10, 101)
    >>> settling_time(t, np.exp(-t), 0.01)
    4.7
    >>> settling_time(t, np.cos(t), 0.5) is None
    True
    >>> settling_time(t, 0.0 * t, 0.5)
    0.0
    """
    t, v = _magnitudes(time, values, where="settling_time")
    level = check_scalar(level, "level", where="settling_time", nonnegative=True)
    above = np.nonzero(~(v <= level))[0]  # NaN counts as above
    if above.size == 0:
        return float(t[0])
    if above[-1] == len(t) - 1:
        return None
    return float(t[above[-1] + 1])


def time_to_fraction(time, values, fraction: float) -> float | None:
    """The time from which ``|values|`` stays at or below ``fraction`` of its first value (None if never).

    Parameters
    ----------
    time : (T,) array
        Increasing sample times.
    values : (T,) array
        The signal; its first magnitude ``|values[0]|`` is the reference.
    fraction : float
        Positive fraction of ``|values[0]|``; the level is ``fraction * |values[0]|`` and the answer is
        :func:`settling_time` at that level.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 10, 1001)
    >>> time_to_fraction(t, 2 * np.exp(-t), 1e-3)
    6.91
    >>> time_to_fraction(t, 1 + 0 * t, 0.5) is None
    True
    """
    t = check_time_grid(time, "time", where="time_to_fraction", start=None)
    v = check_array(values, "values", where="time_to_fraction", shape=(len(t),), finite=False)
    fraction = check_scalar(fraction, "fraction", where="time_to_fraction", positive=True)
    return settling_time(t, v, fraction * abs(float(v[0])))


def period_envelope(time, values, period: float = 2 * np.pi) -> tuple[np.ndarray, np.ndarray]:
    """The largest ``|values|`` over each whole period ``[k T, (k + 1) T)``, and the periods' midpoints.

    Parameters
    ----------
    time : (N,) array
        Increasing sample times; periods are counted from ``time[0]``.
    values : (N,) or (N, k) array
        The signal; with several columns, the largest magnitude per time counts.
    period : float, default 2 pi
        The period ``T`` (positive).  An incomplete last period is dropped (if the run is shorter than
        one period, the single partial period is kept).

    Returns
    -------
    middle, peak : (P,) arrays
        The midpoint time of each period and the largest magnitude within it.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 4 * np.pi, 2001)
    >>> middle, peak = period_envelope(t, np.exp(-t / 10) * np.sin(t))
    >>> np.round(middle / np.pi, 3).tolist(), bool(peak[0] > peak[1] > 0.2)
    ([1.0, 3.0], True)
    """
    t, v = _magnitudes(time, values, where="period_envelope")
    period = check_scalar(period, "period", where="period_envelope", positive=True)
    index = np.floor((t - t[0]) / period + 1e-12).astype(int)
    whole = int(np.floor((t[-1] - t[0]) / period + 1e-12))
    keep = index < max(whole, 1)
    peak = np.zeros(max(whole, 1))
    np.maximum.at(peak, index[keep], v[keep])
    middle = t[0] + (np.arange(len(peak)) + 0.5) * period
    return middle, peak
