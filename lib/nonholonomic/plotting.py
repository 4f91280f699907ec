"""The book's figure conventions: labelled axes with units, legends, one style for all.

Figures are drawn on an opaque white background so that they read the same in JupyterLab's
light and dark themes; the colour cycle is the colour-blind-safe Okabe-Ito palette.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np

from .system import DriftlessSystem

__all__ = ["BOOK_COLORS", "book_style", "plot_planar_path", "plot_signals"]

#: Okabe-Ito colours (readable for colour-blind readers, on white).
BOOK_COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")


def book_style() -> dict:
    """Matplotlib rc settings of the book (use with ``plt.rc_context(book_style())``).

    Examples
    --------
    >>> style = book_style()
    >>> style["figure.facecolor"]
    'white'
    """
    return {
        "figure.facecolor": "white",
        "axes.facecolor": "white",
        "savefig.facecolor": "white",
        "axes.edgecolor": "#333333",
        "axes.labelcolor": "#111111",
        "xtick.color": "#333333",
        "ytick.color": "#333333",
        "text.color": "#111111",
        "axes.grid": True,
        "grid.alpha": 0.3,
        "axes.prop_cycle": mpl.cycler(color=list(BOOK_COLORS)),
        "figure.dpi": 100,
        "legend.framealpha": 0.9,
        "figure.constrained_layout.use": True,
    }


def plot_signals(
    time: np.ndarray,
    values: np.ndarray,
    names: Sequence[str],
    *,
    system: DriftlessSystem | None = None,
    ax=None,
    ylabel: str | None = None,
    title: str | None = None,
    linestyle: str = "-",
):
    """Plot signals (columns of ``values``) against time with a legend and units.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 1, 5)
    >>> ax = plot_signals(t, np.c_[t, t**2], ["a", "b"], ylabel="value [m]")
    >>> ax.get_xlabel()
    'time [s]'
    """
    values = np.asarray(values, dtype=float).reshape(len(time), -1)
    if values.shape[1] != len(names):
        raise ValueError(f"{len(names)} names for {values.shape[1]} signals")
    with plt.rc_context(book_style()):
        if ax is None:
            _, ax = plt.subplots(figsize=(7, 3.2))
        for k, name in enumerate(names):
            label = system.label(name) if system is not None else name
            ax.plot(time, values[:, k], linestyle, label=label)
        ax.set_xlabel("time [s]")
        if ylabel is not None:
            ax.set_ylabel(ylabel)
        if title:
            ax.set_title(title)
        ax.legend(loc="best")
    return ax


def plot_planar_path(states: np.ndarray, *, ax=None, label: str = "path", title: str | None = None):
    """Plot the (x, y) path of a planar robot (first two states) with start and end marks.

    Examples
    --------
    >>> import numpy as np
    >>> ax = plot_planar_path(np.c_[np.linspace(0, 1, 10), np.zeros(10)])
    >>> ax.get_xlabel(), ax.get_ylabel()
    ('x [m]', 'y [m]')
    """
    states = np.asarray(states, dtype=float)
    with plt.rc_context(book_style()):
        if ax is None:
            _, ax = plt.subplots(figsize=(4.5, 4.5))
        (line,) = ax.plot(states[:, 0], states[:, 1], label=label)
        ax.plot(*states[0, :2], "o", color=line.get_color(), label=f"{label}: start")
        ax.plot(*states[-1, :2], "s", color=line.get_color(), label=f"{label}: end")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal", adjustable="datalim")
        if title:
            ax.set_title(title)
        ax.legend(loc="best")
    return ax
