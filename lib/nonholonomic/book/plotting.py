"""The book's figure conventions: labelled axes with units, legends, one style for all.

Figures are drawn on an opaque white background so that they read the same in JupyterLab's
light and dark themes; the colour cycle is the colour-blind-safe Okabe-Ito palette.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.legend import Legend

from ..core.system import DriftlessSystem
from ..core.validation import check_keywords

__all__ = [
    "BOOK_COLORS",
    "HIDDEN_STYLE",
    "book_style",
    "coinciding_columns",
    "legend_outside",
    "plot_planar_path",
    "plot_signals",
]

#: Okabe-Ito colours (readable for colour-blind readers, on white).
BOOK_COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")

#: The line style of a curve drawn over an equal one (dotted, so that both colours show).
HIDDEN_STYLE = (0, (1.2, 2.4))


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


def coinciding_columns(values, *, groups: Sequence | None = None, rtol: float = 1e-6) -> list[int | None]:
    """For each column of ``values``, the index of an earlier column it equals, or None.

    Two columns are equal when they differ nowhere by more than ``rtol`` times the largest magnitude in
    ``values`` (non-finite entries must sit at the same places). With ``groups`` (one label per column)
    only columns of the same group are compared. Figures use it to say which curves lie on top of others.

    Parameters
    ----------
    values : (T, k) array_like
        The columns to compare (a 1-D array is one column).
    groups : sequence, optional
        One label per column; only columns with equal labels are compared.
    rtol : float, default 1e-6
        Tolerance relative to the largest finite magnitude in ``values``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 1, 5)
    >>> coinciding_columns(np.c_[t, t**2, t, 0 * t, 0 * t])
    [None, None, 0, None, 3]
    >>> coinciding_columns(np.c_[t, t], groups=["desired", "actual"])
    [None, None]
    """
    values = np.asarray(values, dtype=float)
    values = values.reshape(len(values), -1)
    finite = np.isfinite(values)
    scale = float(np.max(np.abs(values[finite]))) if finite.any() else 0.0
    tolerance = rtol * max(scale, 1e-300)
    groups = [None] * values.shape[1] if groups is None else list(groups)
    if len(groups) != values.shape[1]:
        raise ValueError(f"{len(groups)} group labels for {values.shape[1]} columns")
    out: list[int | None] = []
    for k in range(values.shape[1]):
        match = None
        for j in range(k):
            if out[j] is not None or groups[j] != groups[k]:
                continue
            same_places = np.array_equal(finite[:, j], finite[:, k])
            both = finite[:, j] & finite[:, k]
            if same_places and (
                not both.any() or np.max(np.abs(values[both, j] - values[both, k])) <= tolerance
            ):
                match = j
                break
        out.append(match)
    return out


def legend_outside(ax, handles=None, **options):
    """A legend to the right of the axes (it never covers data); ``options`` go to ``ax.legend``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes.
    handles : sequence of artists, optional
        The entries (default: every labelled artist of ``ax``).
    **options
        Passed to :meth:`matplotlib.axes.Axes.legend`, overriding the placement and the small font.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots()
    >>> _ = ax.plot([0, 1], [0, 1], label="a")
    >>> legend_outside(ax).get_bbox_to_anchor() is not None
    True
    >>> plt.close(fig)
    """
    options = check_keywords(options, Legend, where="legend_outside", exclude=("parent", "handles"))
    settings = dict(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize="small")
    settings.update(options)
    if handles is not None:
        return ax.legend(handles=handles, **settings)
    return ax.legend(**settings)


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
    """Plot signals (columns of ``values``) against time with a legend outside the axes and units.

    A signal equal to an earlier one (:func:`coinciding_columns`) is drawn dotted over it, and its legend
    entry says which one it equals.

    Parameters
    ----------
    time : (T,) array_like
        Times in seconds.
    values : (T, k) array_like
        One column per signal.
    names : sequence of str
        One name per column.
    system : DriftlessSystem, optional
        When given, legend labels come from ``system.label(name)`` (with units).
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new 7 x 3.2 in figure).
    ylabel, title : str, optional
        The vertical axis label and the title.
    linestyle : str, default "-"
        Line style of the signals not equal to an earlier one.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on, one line per column of ``values``.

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
        labels = [system.label(name) if system is not None else name for name in names]
        equal_to = coinciding_columns(values)
        for k, label in enumerate(labels):
            color = BOOK_COLORS[k % len(BOOK_COLORS)]
            if equal_to[k] is None:
                ax.plot(time, values[:, k], linestyle, color=color, label=label)
            else:
                ax.plot(
                    time,
                    values[:, k],
                    linestyle=HIDDEN_STYLE,
                    lw=2.2,
                    color=color,
                    label=f"{label} = {labels[equal_to[k]]} (dotted over it)",
                )
        ax.set_xlabel("time [s]")
        if ylabel is not None:
            ax.set_ylabel(ylabel)
        if title:
            ax.set_title(title)
        legend_outside(ax)
    return ax


def plot_planar_path(states: np.ndarray, *, ax=None, label: str = "path", title: str | None = None):
    """Plot the (x, y) path of a planar robot (first two states) with start and end marks.

    Parameters
    ----------
    states : (T, n) array_like
        States whose first two columns are x and y in metres.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new square figure).
    label : str, default "path"
        Legend label; the start and end marks are labelled after it.
    title : str, optional
        The title.

    Returns
    -------
    matplotlib.axes.Axes
        The axes, with equal scales on x and y.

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
