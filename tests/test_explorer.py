"""The explorer's in-place mode draws the same picture as a full redraw, only faster."""

from __future__ import annotations

import io

import ipywidgets as widgets
import matplotlib
import numpy as np
from PIL import Image

import nonholonomic as nh

matplotlib.use("Agg")


def _pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)


def _explorer(update: bool):
    t = np.linspace(0.0, 10.0, 201)

    def draw(fig, axes, k):
        (line,) = axes[0].semilogy(t, np.exp(-k * t) + 1e-6, label="e(t)")
        axes[0].set_ylim(1e-7, 10.0)
        axes[0].set_xlabel("time [s]")
        axes[0].legend(loc="upper right")
        label = axes[0].text(0.05, 0.05, f"k = {k:.2f}", transform=axes[0].transAxes)
        return [line, label]

    def move(artists, k):
        artists[0].set_ydata(np.exp(-k * t) + 1e-6)
        artists[1].set_text(f"k = {k:.2f}")

    slider = widgets.FloatSlider(value=1.0, min=0.1, max=3.0, step=0.1)
    return nh.widgets.Explorer(draw, {"k": slider}, update=move if update else None)


def test_in_place_updates_draw_what_a_full_redraw_draws():
    live, full = _explorer(update=True), _explorer(update=False)
    for k in (2.0, 0.5):
        live.set(k=k)
        full.set(k=k)
        a, b = _pixels(live.image()), _pixels(full.image())
        assert a.shape == b.shape
        # the same picture up to antialiasing at a few edges
        assert np.mean(np.abs(a - b) > 40) < 0.002, np.mean(np.abs(a - b) > 40)
    first = live.image()
    live.set(k=3.0)
    assert live.image() != first, "the in-place update did not change the picture"
