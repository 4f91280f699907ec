"""Live explorers for the notebooks: sliders that redraw one figure in place.

An :class:`Explorer` owns one matplotlib figure and a set of ipywidgets controls.  Whenever a
control changes, the figure is redrawn and the output area is replaced (``clear_output(wait=True)``),
so the reader sees one figure that follows the sliders.  Two ways to redraw:

* ``draw`` alone: the axes are cleared and ``draw`` rebuilds the picture (simple, and fine for light
  figures);
* ``draw`` and ``update``: ``draw`` builds the artists once and returns the ones that will change; every
  later change calls ``update(artists, **values)``, which only sets new data on them.  The layout and a
  picture of everything else (axes, ticks, labels, grid) are made once; a redraw then renders only the
  returned artists over that picture (blitting) and encodes a PNG: a few milliseconds instead of a full
  render, which is what makes an explorer feel live.  So in this mode the axes' limits and labels stay
  fixed: set them in ``draw``, and return every artist ``update`` changes (lines, texts, collections).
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
from IPython.display import Image, clear_output, display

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
        self._png: bytes | None = None
        self._background = None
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
        """Current control values by name.

        Examples
        --------
        >>> import ipywidgets as widgets
        >>> controls = {"k": widgets.FloatSlider(value=1.0), "n": widgets.IntSlider(value=3)}
        >>> Explorer(lambda fig, axes, k, n: None, controls).values()
        {'k': 1.0, 'n': 3}
        """
        return {name: control.value for name, control in self.controls.items()}

    def set(self, **values) -> None:
        """Set control values (as a reader would by dragging) and redraw.

        Parameters
        ----------
        **values
            New values by control name; an unknown name is refused with an
            :class:`~nonholonomic.core.errors.ArgumentTypeError` naming it (nothing is changed).

        Examples
        --------
        >>> import ipywidgets as widgets
        >>> def draw(fig, axes, k):
        ...     axes[0].plot([0, 1], [0, k])
        >>> ex = Explorer(draw, {"k": widgets.FloatSlider(value=1.0, min=0.0, max=2.0, step=0.5)})
        >>> ex.set(k=1.5)
        >>> ex.values(), ex.axes[0].get_lines()[0].get_ydata().tolist()
        ({'k': 1.5}, [0.0, 1.5])
        >>> ex.set(slope=1.0)
        Traceback (most recent call last):
        ...
        nonholonomic.core.errors.ArgumentTypeError: Explorer.set: slope is not a keyword of the explorer's ...
        """
        from ..core.validation import check_keywords

        values = check_keywords(values, self.controls, where="Explorer.set", of="the explorer's controls")
        for name, value in values.items():
            self.controls[name].value = value

    def redraw(self) -> None:
        """Redraw with the current values (``update`` in place if given, else clear and ``draw``).

        Examples
        --------
        >>> import ipywidgets as widgets
        >>> slider = widgets.FloatSlider(value=1.0, max=2.0)
        >>> ex = Explorer(lambda fig, axes, k: axes[0].plot([0, 1], [0, k]), {"k": slider})
        >>> slider.value = 0.5  # a change of a control redraws by itself
        >>> ex.axes[0].get_lines()[0].get_ydata().tolist()
        [0.0, 0.5]
        >>> ex.redraw()  # the same values: the same picture, rebuilt
        >>> len(ex.axes[0].get_lines())
        1
        """
        with plt.rc_context(book_style()):
            if self.update is not None and self._built:
                self.update(self._artists, **self.values())
                self._png = self._blit()
            else:
                for ax in self.axes:
                    ax.clear()
                self._artists = self.draw(self.figure, self.axes, **self.values())
                self._png = None
                if self.update is not None:
                    self._save_background()
                    self._png = self._blit()
        if get_ipython() is None:  # plain Python (doctests, scripts): nothing to display into
            return
        with self.output, plt.rc_context(book_style()):  # ticks and grid are made at render time
            clear_output(wait=True)
            if self._png is not None:
                display(Image(data=self._png, format="png"))
            else:
                display(self.figure)

    def _moving(self) -> list:
        """The artists ``draw`` returned (an artist, or a list, tuple or dict of them)."""
        artists = self._artists
        if isinstance(artists, dict):
            artists = list(artists.values())
        elif not isinstance(artists, (list, tuple)):
            artists = [artists]
        flat = []
        for a in artists:
            flat.extend(a if isinstance(a, (list, tuple)) else [a])
        return [a for a in flat if hasattr(a, "draw") and hasattr(a, "set_visible")]

    def _save_background(self) -> None:
        """Lay the figure out once, then keep that layout and a picture of everything that does not move."""
        canvas = self.figure.canvas
        if not hasattr(canvas, "copy_from_bbox"):  # a figure without a drawing canvas yet: give it Agg
            from matplotlib.backends.backend_agg import FigureCanvasAgg

            canvas = FigureCanvasAgg(self.figure)
        canvas.draw()
        self.figure.set_layout_engine("none")
        moving = self._moving()
        for artist in moving:
            artist.set_visible(False)
        canvas.draw()
        self._background = canvas.copy_from_bbox(self.figure.bbox)
        for artist in moving:
            artist.set_visible(True)
        self._built = True

    def _blit(self) -> bytes:
        """Render only the moving artists over the saved background; return the picture as PNG bytes."""
        from PIL import Image as PILImage

        canvas = self.figure.canvas
        canvas.restore_region(self._background)
        for artist in self._moving():
            self.figure.draw_artist(artist)
        buffer = io.BytesIO()
        size = canvas.get_width_height()
        picture = PILImage.frombuffer("RGBA", size, canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
        picture.save(buffer, format="png", compress_level=1)
        return buffer.getvalue()

    def image(self) -> bytes:
        """The current figure as PNG bytes (to check that a change redrew it).

        Examples
        --------
        >>> import ipywidgets as widgets
        >>> ex = Explorer(lambda fig, axes, k: axes[0].plot([0, k]), {"k": widgets.FloatSlider(value=1.0)})
        >>> ex.image()[:8] == b"\\x89PNG\\r\\n\\x1a\\n"
        True
        """
        if self._png is not None:
            return self._png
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
