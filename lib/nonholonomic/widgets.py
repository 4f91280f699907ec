"""Live explorers for the notebooks: sliders that redraw one figure in place.

An :class:`Explorer` owns one matplotlib figure and a set of ipywidgets controls.  Whenever a
control changes, the figure is redrawn and the output area is replaced (``clear_output(wait=True)``),
so the reader sees one figure that follows the sliders.  Two ways to redraw:

* ``draw`` alone: the axes are cleared and ``draw`` rebuilds the picture (simple, and fine for light
  figures);
* ``draw`` and ``update``: ``draw`` builds the artists once and returns them; every later change calls
  ``update(artists, **values)``, which only sets new data on them.  The layout is computed once and then
  frozen, so a redraw costs one render of the figure and nothing else (what makes an explorer feel live).
  It works with the default inline backend (no ipympl needed).  Its display
bundle also carries the current figure as ``image/png``, so a static HTML export shows the figure the
explorer drew when the notebook ran.
"""

from __future__ import annotations

import base64
import io
from collections.abc import Callable, Mapping

import ipywidgets as widgets
import matplotlib.pyplot as plt
from IPython import get_ipython
from IPython.display import clear_output, display

from .plotting import book_style

__all__ = ["Explorer"]


def _snap_to_step(control) -> None:
    """Put a slider's initial value on its step grid (the browser would round it and send it back)."""
    step = getattr(control, "step", None)
    low = getattr(control, "min", None)
    if (
        not isinstance(step, (int, float))
        or not step
        or low is None
        or not isinstance(control.value, (int, float))
    ):
        return
    snapped = low + round((control.value - low) / step) * step
    snapped = min(max(snapped, low), control.max)
    if isinstance(control.value, float):
        snapped = float(round(snapped, 12))
    if snapped != control.value:
        control.value = snapped


class Explorer:
    """One figure redrawn whenever a control changes.

    Parameters
    ----------
    draw : callable ``(figure, axes, **values) -> None``
        Draws on the (already cleared) axes; ``values`` maps control names to their values.
    controls : mapping of str to ipywidgets.ValueWidget
        The controls, by the keyword name ``draw`` receives.  Give them ranges that cannot
        produce invalid parameters.
    nrows, ncols, figsize : figure layout
    title : str, optional
        A heading shown above the controls.
    subplot_kw : dict, optional
        Passed to :func:`matplotlib.pyplot.subplots` (for example ``{"projection": "3d"}``).
    update : callable ``(artists, **values) -> None``, optional
        Updates the artists that ``draw`` returned (``line.set_data`` and the like) instead of rebuilding
        the figure; see the module docstring.

    Examples
    --------
    >>> import ipywidgets as widgets
    >>> def draw(fig, axes, k):
    ...     axes[0].plot([0, 1], [0, k], label=f"slope {k}")
    ...     axes[0].legend()
    >>> ex = Explorer(draw, {"k": widgets.FloatSlider(value=1.0, min=0.0, max=2.0)})
    >>> before = ex.image()
    >>> ex.set(k=2.0)
    >>> ex.values()
    {'k': 2.0}
    >>> ex.image() != before
    True

    Updating artists in place:

    >>> def build(fig, axes, k):
    ...     (line,) = axes[0].plot([0, 1], [0, k])
    ...     axes[0].set_ylim(0, 2)
    ...     return line
    >>> def update(line, k):
    ...     line.set_ydata([0, k])
    >>> live = Explorer(build, {"k": widgets.FloatSlider(value=1.0, min=0.0, max=2.0)}, update=update)
    >>> first = live.image()
    >>> live.set(k=0.5)
    >>> live.image() != first
    True
    """

    def __init__(
        self,
        draw: Callable[..., None],
        controls: Mapping[str, widgets.ValueWidget],
        *,
        nrows: int = 1,
        ncols: int = 1,
        figsize: tuple[float, float] = (8.0, 4.0),
        title: str | None = None,
        subplot_kw: dict | None = None,
        update: Callable[..., None] | None = None,
    ) -> None:
        self.draw = draw
        self.update = update
        self._artists = None
        self._built = False
        self.controls = dict(controls)
        for control in self.controls.values():
            _snap_to_step(control)
        with plt.rc_context(book_style()):
            self.figure, axes = plt.subplots(
                nrows, ncols, figsize=figsize, squeeze=False, subplot_kw=subplot_kw
            )
        plt.close(self.figure)  # shown only through the output widget, never twice
        self.axes = list(axes.ravel())
        self.output = widgets.Output()
        for control in self.controls.values():
            control.observe(self._on_change, names="value")
        header = [widgets.HTML(f"<b>{title}</b>")] if title else []
        self.widget = widgets.VBox(
            [
                *header,
                widgets.HBox(list(self.controls.values()), layout={"flex_flow": "row wrap"}),
                self.output,
            ]
        )
        self.redraw()

    def values(self) -> dict:
        """Current control values by name."""
        return {name: control.value for name, control in self.controls.items()}

    def set(self, **values) -> None:
        """Set control values (as a reader would by dragging) and redraw."""
        unknown = set(values) - set(self.controls)
        if unknown:
            raise KeyError(f"no controls named {sorted(unknown)}; have {sorted(self.controls)}")
        for name, value in values.items():
            self.controls[name].value = value

    def redraw(self) -> None:
        """Redraw with the current values (``update`` in place if given, else clear and ``draw``)."""
        with plt.rc_context(book_style()):
            if self.update is not None and self._built:
                self.update(self._artists, **self.values())
            else:
                for ax in self.axes:
                    ax.clear()
                self._artists = self.draw(self.figure, self.axes, **self.values())
                if self.update is not None:
                    self.figure.canvas.draw()  # lay the figure out once, then keep that layout
                    self.figure.set_layout_engine("none")
                    self._built = True
        if get_ipython() is None:  # plain Python (doctests, scripts): nothing to display into
            return
        with self.output, plt.rc_context(book_style()):  # ticks and grid are made at render time
            clear_output(wait=True)
            display(self.figure)

    def image(self) -> bytes:
        """The current figure as PNG bytes (to check that a change redrew it)."""
        buffer = io.BytesIO()
        with plt.rc_context(book_style()):
            self.figure.savefig(buffer, format="png")
        return buffer.getvalue()

    def _on_change(self, change) -> None:
        self.redraw()

    def _repr_mimebundle_(self, include=None, exclude=None) -> dict:
        """The live widget, plus its current figure as a PNG for static views (HTML export)."""
        bundle = dict(self.widget._repr_mimebundle_(include=include, exclude=exclude) or {})
        bundle["image/png"] = base64.b64encode(self.image()).decode("ascii")
        return bundle
