"""Figures of the robustness laboratory (matplotlib is imported when a function is called)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .attraction import AttractionMap
from .sweeps import Sweep

__all__ = ["plot_attraction", "plot_robustness", "plot_sweeps"]

_AXIS_LABELS = {
    "noise": "measurement noise σ (m, rad)",
    "saturation": "actuator limit L (m/s, rad/s)",
    "period": "sample period h (s)",
    "delay": "delay (samples)",
    "gain": "actuator gain",
    "gain_spread": "relative gain spread",
}
_ERROR_LABELS = {"chained": "|x - x_d|", "original": "|q - q_d| (m, rad)", "position": "|p - p_d| (m)"}


def plot_sweeps(sweeps: Mapping[str, Sweep], *, metric: str = "ultimate_bound", ax=None, logx: bool = True):
    """One curve per controller: ``metric`` against the swept level, on log axes.

    Levels where no run completed are left out of the curve and marked with a cross above it; a
    controller none of whose runs completed gets a legend entry that says so.

    Parameters
    ----------
    sweeps : mapping of str to Sweep
        Curve labels and their sweeps (of one parameter).
    metric : str
        A measure of :data:`~nonholonomic.robustness.METRICS`.
    ax : matplotlib Axes, optional
    logx : bool
        A logarithmic level axis (default True).

    Examples
    --------
    >>> from nonholonomic.robustness import book_cases, sweep
    >>> a = book_cases(["A"])["A"].with_(t_final=4.0)
    >>> ax = plot_sweeps({"A": sweep(a, "noise", [0.01, 0.1], runs=2)})
    >>> ax.get_xscale(), ax.get_yscale()
    ('log', 'log')
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6.4, 4.0))
    parameter = None
    for label, s in sweeps.items():
        parameter, error = s.parameter, s.case.error
        y = s.metric(metric)
        ok = np.isfinite(y) & (y > 0)
        x = np.asarray(s.levels, dtype=float)
        if not ok.any():  # every run stopped at every level: a legend entry says so
            ax.plot([], [], "x", label=f"{label.split(':')[0]}: every run stopped")
            continue
        (line,) = ax.plot(x[ok], y[ok], marker="o", label=label)
        if np.any(~ok):
            top = np.max(y[ok])
            ax.plot(x[~ok], np.full(np.count_nonzero(~ok), top * 2), "x", color=line.get_color())
    if logx:
        ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(_AXIS_LABELS.get(parameter, parameter))
    name = metric.replace("_", " ")
    ax.set_ylabel(f"{name} of {_ERROR_LABELS.get(error, error)}" if metric == "ultimate_bound" else name)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    return ax


def plot_attraction(m: AttractionMap, *, ax=None):
    """The grid of offsets: converged (filled squares) or not (open squares).

    Parameters
    ----------
    m : AttractionMap
    ax : matplotlib Axes, optional

    Examples
    --------
    >>> from nonholonomic.robustness import attraction_map, book_cases
    >>> a = book_cases(["A"])["A"].with_(t_final=4.0)
    >>> ax = plot_attraction(attraction_map(a, ("y", "psi"), ([0.0, 1.0], [0.0, 0.5]), tolerance=1.0))
    >>> ax.get_xlabel()
    'offset in y (m)'
    """
    import matplotlib.pyplot as plt

    from ..book.plotting import BOOK_COLORS

    if ax is None:
        _, ax = plt.subplots(figsize=(5.6, 4.4))
    A, B = np.meshgrid(m.values[0], m.values[1], indexing="ij")
    c = m.converged
    label = f"converged (bound <= {m.tolerance:g})"
    ax.scatter(A[c], B[c], color=BOOK_COLORS[0], marker="s", s=60, label=label)
    ax.scatter(
        A[~c], B[~c], facecolors="none", edgecolors=BOOK_COLORS[1], marker="s", s=60, label="not converged"
    )
    for axis, name, unit in ((ax.xaxis, m.axes[0], m.units[0]), (ax.yaxis, m.axes[1], m.units[1])):
        axis.set_label_text(f"offset in {name}" + (f" ({unit})" if unit else ""))
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.15), ncol=2, frameon=False)
    return ax


def plot_robustness(sweeps: Mapping[str, dict]):
    """Two panels, one curve per controller: the ultimate bound against noise and against saturation.

    ``sweeps`` maps a controller's key to ``{"case", "nominal", "noise", "saturation"}`` (the layout of
    :func:`nonholonomic.book.reproduce.robustness_section`'s input); the noise-free floor of each controller
    is drawn dashed in its colour.

    Parameters
    ----------
    sweeps : mapping
        Per controller key, ``{"case": RobustnessCase, "nominal": SampledRuns, "noise": Sweep,
        "saturation": Sweep}``.

    Examples
    --------
    >>> from nonholonomic.robustness import book_cases, sweep
    >>> a = book_cases(["A"])["A"].with_(t_final=3.0)
    >>> entry = {"case": a, "nominal": a.run(), "noise": sweep(a, "noise", [0.01, 0.03], runs=1),
    ...          "saturation": sweep(a, "saturation", [2.0, 20.0], runs=1)}
    >>> len(plot_robustness({"A": entry}).axes)
    2
    """
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(11.5, 4.2), layout="constrained")
    for entry in sweeps.values():
        label = entry["case"].label
        before = len(left.lines)
        plot_sweeps({label: entry["noise"]}, ax=left)
        floor = entry["nominal"].summary()["ultimate_bound"]
        curve = left.lines[before] if len(left.lines) > before else None
        if floor and curve is not None and len(curve.get_xdata()):
            left.axhline(floor, color=curve.get_color(), ls="--", lw=1)
        plot_sweeps({label: entry["saturation"]}, ax=right)
    left.get_legend().remove()
    stopped = [h for h in left.get_legend_handles_labels()[0] if "every run stopped" in h.get_label()]
    if stopped:  # the controllers without a curve say why
        left.legend(handles=stopped, loc="center left", frameon=False, fontsize="small")
    left.set_title("noise (dashed: the noise-free sampled loop)")
    right.set_title("actuator saturation (noise-free)")
    right.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    fig.suptitle("Ultimate bound of each controller of the book on the AUV")
    return fig
