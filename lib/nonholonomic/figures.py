"""The seed's figures 4.1-4.34, drawn from closed-loop results.

Each figure number maps to a :class:`FigureSpec`: which scenario it belongs to (A: figures 4.1-4.12,
B: 4.13-4.24, C: 4.25-4.34), what it shows, and a function that draws it on one axes.  The seed's
colour legend (x1 blue, x2 green, ...) is replaced by the book's colour-blind-safe palette and explicit
legends; "actual" is dashed and "desired" solid, as in the seed.

Examples
--------
>>> sorted(FIGURES)[:3], len(FIGURES)
(['4.1', '4.10', '4.11'], 34)
>>> FIGURES["4.5"].caption
'tracking errors in x, y, z'
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np

from .closed_loop import ClosedLoopResult
from .plotting import BOOK_COLORS, book_style

__all__ = ["FIGURES", "FigureSpec", "draw_figure", "figure_file_name", "make_figure"]

_CHAINED = [f"x{i}" for i in range(1, 7)]
_INPUTS_U = [f"u{i}" for i in range(1, 5)]
_POSITION = ["x", "y", "z"]
_ANGLES = [("psi", 5), ("theta", 4), ("phi", 3)]  # the seed plots psi, theta, phi in this order
_V = [("v1 = v", "m/s"), ("v2 = wx", "rad/s"), ("v3 = wy", "rad/s"), ("v4 = wz", "rad/s")]


@dataclass(frozen=True)
class FigureSpec:
    """One of the seed's figures."""

    number: str
    scenario: str
    caption: str
    draw: Callable[[plt.Axes, ClosedLoopResult], None]


def _need(values, what: str):
    if values is None:
        raise ValueError(f"this run has no {what} (the state left the chained map's domain)")
    return values


def _lines(ax, t, values, labels, style="-", prefix=""):
    for k, label in enumerate(labels):
        ax.plot(t, values[:, k], style, color=BOOK_COLORS[k % len(BOOK_COLORS)], label=f"{prefix}{label}")


def _errors_chained(ax, r):
    _lines(ax, r.time, r.chained_error, [f"{n} - {n}d" for n in _CHAINED])
    ax.set_ylabel("chained-state error [m, -]")


def _errors_inputs(ax, r):
    _lines(ax, r.time, r.chained_inputs - r.reference_chained_inputs, [f"{n} - {n}d" for n in _INPUTS_U])
    ax.set_ylabel("chained-input error [m/s, 1/s]")


def _actual_desired(ax, t, actual, desired, labels):
    for k, label in enumerate(labels):
        color = BOOK_COLORS[k % len(BOOK_COLORS)]
        ax.plot(t, desired[:, k], "-", color=color, label=f"{label} desired")
        ax.plot(t, actual[:, k], "--", color=color, label=f"{label} actual")


def _states_chained(ax, r):
    _actual_desired(ax, r.time, r.chained_states, r.reference_chained_states, _CHAINED)
    ax.set_ylabel("chained states [m, -]")


def _inputs_chained(ax, r):
    _actual_desired(ax, r.time, r.chained_inputs, r.reference_chained_inputs, _INPUTS_U)
    ax.set_ylabel("chained inputs [m/s, 1/s]")


def _errors_position(ax, r):
    e = _need(r.original_error, "original error")
    _lines(ax, r.time, e[:, :3], [f"{n} - {n}d" for n in _POSITION])
    ax.set_ylabel("position error [m]")


def _errors_angles(ax, r):
    e = _need(r.original_error, "original error")
    _lines(ax, r.time, e[:, [i for _, i in _ANGLES]], [f"{n} - {n}d" for n, _ in _ANGLES])
    ax.set_ylabel("orientation error [rad]")


def _position(ax, r):
    q = _need(r.original_states, "original states")
    _actual_desired(ax, r.time, q[:, :3], _need(r.reference_original_states, "reference")[:, :3], _POSITION)
    ax.set_ylabel("position [m]")


def _angles(ax, r):
    q = _need(r.original_states, "original states")
    idx = [i for _, i in _ANGLES]
    qd = _need(r.reference_original_states, "reference")
    _actual_desired(ax, r.time, q[:, idx], qd[:, idx], [n for n, _ in _ANGLES])
    ax.set_ylabel("orientation [rad]")


def _input(k: int, with_reference: bool):
    label, unit = _V[k]

    def draw(ax, r):
        v = _need(r.original_inputs, "original inputs")
        if with_reference and r.reference_original_inputs is not None:
            ax.plot(
                r.time, r.reference_original_inputs[:, k], "-", color=BOOK_COLORS[1], label=f"{label} desired"
            )
        ax.plot(
            r.time, v[:, k], "--" if with_reference else "-", color=BOOK_COLORS[0], label=f"{label} actual"
        )
        ax.set_ylabel(f"{label} [{unit}]")

    return draw


def _point_state(index: int, name: str, unit: str):
    def draw(ax, r):
        q = _need(r.original_states, "original states")
        values = q[:, index]
        if index >= 3:  # an angle integrated on the AUV may end at 2 pi k: plot it relative to that target
            values = values - 2 * np.pi * np.round(values[-1] / (2 * np.pi))
        ax.plot(r.time, values, "-", color=BOOK_COLORS[0], label=name)
        ax.axhline(0.0, color="#777777", lw=0.8, label="target 0")
        ax.set_ylabel(f"{name} [{unit}]")

    return draw


def _build() -> dict[str, FigureSpec]:
    specs: dict[str, FigureSpec] = {}

    def add(number, scenario, caption, draw):
        specs[number] = FigureSpec(number, scenario, caption, draw)

    for base, key in ((0, "A"), (12, "B")):
        add(f"4.{base + 1}", key, "tracking errors in the chained states", _errors_chained)
        add(f"4.{base + 2}", key, "tracking errors in the chained inputs", _errors_inputs)
        add(f"4.{base + 3}", key, "actual and desired chained states", _states_chained)
        add(f"4.{base + 4}", key, "actual and desired chained inputs", _inputs_chained)
        add(f"4.{base + 5}", key, "tracking errors in x, y, z", _errors_position)
        add(f"4.{base + 6}", key, "tracking errors in psi, theta, phi", _errors_angles)
        add(f"4.{base + 7}", key, "actual and desired x, y, z", _position)
        add(f"4.{base + 8}", key, "actual and desired psi, theta, phi", _angles)
        for k in range(4):
            add(f"4.{base + 9 + k}", key, f"input v{k + 1}", _input(k, True))
    names = [
        (0, "x", "m"),
        (1, "y", "m"),
        (2, "z", "m"),
        (5, "psi", "rad"),
        (4, "theta", "rad"),
        (3, "phi", "rad"),
    ]
    for k, (index, name, unit) in enumerate(names):
        add(f"4.{25 + k}", "C", f"point stabilization: {name}", _point_state(index, name, unit))
    for k in range(4):
        add(f"4.{31 + k}", "C", f"point stabilization: input v{k + 1}", _input(k, False))
    return specs


FIGURES: dict[str, FigureSpec] = _build()


def figure_file_name(number: str) -> str:
    """``"4.1"`` -> ``"fig4_01.png"``."""
    chapter, index = number.split(".")
    return f"fig{chapter}_{int(index):02d}.png"


def draw_figure(number: str, result: ClosedLoopResult, ax: plt.Axes, *, title_prefix: str = "") -> None:
    """Draw figure ``number`` of the seed for ``result`` on ``ax``, with title, labels and legend."""
    if number not in FIGURES:
        raise KeyError(f"the seed has figures 4.1-4.34; got {number!r}")
    spec = FIGURES[number]
    with plt.rc_context(book_style()):
        spec.draw(ax, result)
        ax.set_xlabel("time [s]")
        ax.set_title(f"{title_prefix}Figure {number}: {spec.caption}")
        ax.legend(loc="best", fontsize="small", ncol=2)


def make_figure(number: str, result: ClosedLoopResult, *, figsize=(7.0, 3.6)) -> plt.Figure:
    """A new figure with :func:`draw_figure` (the caller closes it)."""
    with plt.rc_context(book_style()):
        fig, ax = plt.subplots(figsize=figsize)
        draw_figure(number, result, ax)
    return fig
