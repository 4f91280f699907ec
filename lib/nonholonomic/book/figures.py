"""The seed's figures 4.1-4.34, drawn from closed-loop results.

Each figure number maps to a :class:`FigureSpec`: which scenario it belongs to (A: figures 4.1-4.12,
B: 4.13-4.24, C: 4.25-4.34), what it shows, and a function that lists its curves.  The seed's colour
legend (x1 blue, x2 green, ...) is replaced by the book's colour-blind-safe palette; "actual" is dashed
and "desired" solid, as in the seed.  Three rules the seed's figures do not follow:

* **The transient is readable.**  A tracking figure (A, B) shows the time window in which its error
  is above 1 % of its peak (:func:`focus_window`), and its title says which part of the run that is and
  how small the error stays afterwards.  A point-stabilization figure (C) spans the whole horizon on a
  time axis that is linear up to 1 s and logarithmic after it, marks the arrival
  (:func:`arrival_time`) and says the horizon in its title.
* **Legends never cover data**: they sit outside the axes, one entry per colour and one per line style.
* **No curve is hidden under another without saying so**: a curve equal to one drawn before it (within
  a millionth of the figure's range) is drawn dotted over it, and its legend entry says which one it
  equals.

Examples
--------
>>> sorted(FIGURES)[:3], len(FIGURES)
(['4.1', '4.10', '4.11'], 34)
>>> FIGURES["4.5"].caption
'tracking errors in x, y, z'
>>> figure_file_name("4.5")
'fig4_05.png'
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from ..analysis.diagnostics import period_envelope, settling_time
from ..core.validation import check_keywords
from ..sim.closed_loop import ClosedLoopResult
from .plotting import BOOK_COLORS, HIDDEN_STYLE, book_style, coinciding_columns, legend_outside

__all__ = [
    "ARRIVAL_TOLERANCE",
    "FIGURES",
    "Curve",
    "FigureSpec",
    "angle_targets",
    "arrival_time",
    "draw_arrival",
    "draw_decay",
    "draw_figure",
    "figure_file_name",
    "focus_window",
    "make_arrival_figure",
    "make_decay_figure",
    "make_figure",
    "transient_end",
]

#: A point-stabilization run has arrived when its position stays within this distance [m] of the target.
ARRIVAL_TOLERANCE = 0.05

_CHAINED = [f"x{i}" for i in range(1, 7)]
_INPUTS_U = [f"u{i}" for i in range(1, 5)]
_POSITION = ["x", "y", "z"]
_ANGLES = [("psi", 5), ("theta", 4), ("phi", 3)]  # the seed plots psi, theta, phi in this order
_INPUT_FIGURES = {f"4.{k}" for k in (9, 10, 11, 12, 21, 22, 23, 24)}
_V = [("v1 = v", "m/s"), ("v2 = wx", "rad/s"), ("v3 = wy", "rad/s"), ("v4 = wz", "rad/s")]


@dataclass(frozen=True)
class Curve:
    """One line of a figure: its label, values (one per time), colour, line style and kind.

    Curves of the same ``kind`` ("error", "desired", "actual", "signal") are compared with each other:
    one equal to an earlier one is drawn dotted over it and labelled as equal.

    Parameters
    ----------
    label : str
        The legend entry.
    values : (T,) array
        One value per output time of the run.
    color : str
        A matplotlib colour.
    style : str, default "-"
        The line style ("--" for "actual", "-" for "desired").
    kind : str, default "signal"
        "error", "desired", "actual" or "signal".

    Examples
    --------
    >>> from nonholonomic.book.scenarios import scenario_a
    >>> curve = FIGURES["4.5"].curves(scenario_a(t_final=1.0).run("chained"))[0]
    >>> curve.label, curve.kind, curve.style, curve.values.shape
    ('x - xd', 'error', '-', (51,))
    """

    label: str
    values: np.ndarray
    color: str
    style: str = "-"
    kind: str = "signal"


@dataclass(frozen=True)
class FigureSpec:
    """One of the seed's figures: its scenario, caption, y label and the curves it draws.

    Parameters
    ----------
    number : str
        ``"4.1"`` to ``"4.34"``.
    scenario : str
        ``"A"``, ``"B"`` or ``"C"``.
    caption : str
        What the figure shows (its title).
    ylabel : str
        The vertical axis label, with units.
    curves : callable
        ``result -> list of Curve``.
    compact_legend : bool, default False
        One legend entry per colour plus one per line style (actual/desired figures).
    gap : callable, optional
        ``result -> array`` of what the title reports as small after the window.

    Examples
    --------
    >>> spec = FIGURES["4.13"]
    >>> spec.scenario, spec.caption, spec.ylabel
    ('B', 'tracking errors in the chained states', 'chained-state error [m, -]')
    """

    number: str
    scenario: str
    caption: str
    ylabel: str
    curves: Callable[[ClosedLoopResult], list[Curve]]
    compact_legend: bool = False  # one entry per colour plus one per style (actual/desired figures)
    gap: Callable[[ClosedLoopResult], np.ndarray] | None = None  # what "small after the window" measures


def _need(values, what: str):
    if values is None:
        raise ValueError(f"this run has no {what} (the state left the chained map's domain)")
    return values


def _color(k: int) -> str:
    return BOOK_COLORS[k % len(BOOK_COLORS)]


def _errors(values, labels) -> list[Curve]:
    return [Curve(label, values[:, k], _color(k), "-", "error") for k, label in enumerate(labels)]


def _actual_desired(actual, desired, labels) -> list[Curve]:
    curves = [
        Curve(f"{label} desired", desired[:, k], _color(k), "-", "desired") for k, label in enumerate(labels)
    ]
    curves += [
        Curve(f"{label} actual", actual[:, k], _color(k), "--", "actual") for k, label in enumerate(labels)
    ]
    return curves


def _angle_columns() -> list[int]:
    return [i for _, i in _ANGLES]


def _input_curves(k: int, with_reference: bool):
    label, _ = _V[k]

    def curves(r):
        v = _need(r.original_inputs, "original inputs")
        out = []
        if with_reference and r.reference_original_inputs is not None:
            out.append(
                Curve(f"{label} desired", r.reference_original_inputs[:, k], BOOK_COLORS[1], "-", "desired")
            )
        out.append(
            Curve(
                f"{label} actual" if with_reference else label,
                v[:, k],
                BOOK_COLORS[0],
                "--" if with_reference else "-",
                "actual",
            )
        )
        return out

    return curves


def _input_gap(k: int):
    def gap(r):
        return _need(r.original_inputs, "original inputs")[:, k] - r.reference_original_inputs[:, k]

    return gap


def angle_targets(angles) -> np.ndarray:
    """The multiple of 2 pi at which each angle column of ``angles`` (time along axis 0) ends.

    The AUV plant integrates its angles continuously, so a run that brings the attitude to rest at the
    origin may end at 2 pi k (the same attitude). Point-stabilization figures draw that target.

    Parameters
    ----------
    angles : (T,) or (T, k) array_like
        Angle histories in radians, time along axis 0.

    Examples
    --------
    >>> angle_targets(np.array([[2.7, 0.1], [6.2, 0.0]])) / np.pi
    array([2., 0.])
    """
    angles = np.asarray(angles, dtype=float)
    return 2 * np.pi * np.round(angles[-1] / (2 * np.pi))


def _point_state(index: int, name: str):
    def curves(r):
        q = _need(r.original_states, "original states")
        return [Curve(name, q[:, index], BOOK_COLORS[0], "-", "signal")]

    return curves


def _chained_errors(r):
    return _errors(r.chained_error, [f"{n} - {n}d" for n in _CHAINED])


def _input_errors(r):
    return _errors(r.chained_inputs - r.reference_chained_inputs, [f"{n} - {n}d" for n in _INPUTS_U])


def _position_errors(r):
    return _errors(_need(r.original_error, "original error")[:, :3], [f"{n} - {n}d" for n in _POSITION])


def _angle_errors(r):
    e = _need(r.original_error, "original error")[:, _angle_columns()]
    return _errors(e, [f"{n} - {n}d" for n, _ in _ANGLES])


def _chained_states(r):
    return _actual_desired(r.chained_states, r.reference_chained_states, _CHAINED)


def _chained_inputs(r):
    return _actual_desired(r.chained_inputs, r.reference_chained_inputs, _INPUTS_U)


def _positions(r):
    q, qd = _need(r.original_states, "original states"), _need(r.reference_original_states, "reference")
    return _actual_desired(q[:, :3], qd[:, :3], _POSITION)


def _angles(r):
    q, qd = _need(r.original_states, "original states"), _need(r.reference_original_states, "reference")
    return _actual_desired(q[:, _angle_columns()], qd[:, _angle_columns()], [n for n, _ in _ANGLES])


def _chained_gap(r):
    return r.chained_error


def _chained_input_gap(r):
    return r.chained_inputs - r.reference_chained_inputs


def _position_gap(r):
    return r.original_error[:, :3]


def _angle_gap(r):
    return r.original_error[:, 3:]


#: Figures 4.1-4.8 of a tracking scenario (4.13-4.20 for B): caption, y label, curves, compact legend, gap.
_TRACKING = (
    ("tracking errors in the chained states", "chained-state error [m, -]", _chained_errors, False,
     _chained_gap),
    ("tracking errors in the chained inputs", "chained-input error [m/s, 1/s]", _input_errors, False,
     _chained_input_gap),
    ("actual and desired chained states", "chained states [m, -]", _chained_states, True, _chained_gap),
    ("actual and desired chained inputs", "chained inputs [m/s, 1/s]", _chained_inputs, True,
     _chained_input_gap),
    ("tracking errors in x, y, z", "position error [m]", _position_errors, False, _position_gap),
    ("tracking errors in psi, theta, phi", "orientation error [rad]", _angle_errors, False, _angle_gap),
    ("actual and desired x, y, z", "position [m]", _positions, True, _position_gap),
    ("actual and desired psi, theta, phi", "orientation [rad]", _angles, True, _angle_gap),
)  # fmt: skip
#: The states of the point-stabilization figures 4.25-4.30: column, name, unit.
_POINT_STATES = ((0, "x", "m"), (1, "y", "m"), (2, "z", "m"), (5, "psi", "rad"), (4, "theta", "rad"),
                 (3, "phi", "rad"))  # fmt: skip


def _build() -> dict[str, FigureSpec]:
    """The 34 figures: per tracking scenario :data:`_TRACKING` and its four inputs, then scenario C's."""
    specs: list[FigureSpec] = []
    for base, key in ((0, "A"), (12, "B")):
        rows = list(_TRACKING) + [
            (f"input v{k + 1}", f"{label} [{unit}]", _input_curves(k, True), False, _input_gap(k))
            for k, (label, unit) in enumerate(_V)
        ]
        specs += [FigureSpec(f"4.{base + 1 + k}", key, *row) for k, row in enumerate(rows)]
    rows = [
        (f"point stabilization: {name}", f"{name} [{unit}]", _point_state(index, name), False, None)
        for index, name, unit in _POINT_STATES
    ]
    rows += [
        (f"point stabilization: input v{k + 1}", f"{label} [{unit}]", _input_curves(k, False), False, None)
        for k, (label, unit) in enumerate(_V)
    ]
    specs += [FigureSpec(f"4.{25 + k}", "C", *row) for k, row in enumerate(rows)]
    return {spec.number: spec for spec in specs}


FIGURES: dict[str, FigureSpec] = _build()


def figure_file_name(number: str) -> str:
    """``"4.1"`` -> ``"fig4_01.png"``.

    Parameters
    ----------
    number : str
        The seed's figure number ``"chapter.index"``.

    Examples
    --------
    >>> figure_file_name("4.1"), figure_file_name("4.34")
    ('fig4_01.png', 'fig4_34.png')
    """
    parts = number.split(".") if isinstance(number, str) else []
    if len(parts) != 2 or not all(p.isdigit() for p in parts):
        from ..core.errors import ArgumentError

        raise ArgumentError(
            "figure_file_name", "number", "a figure number 'chapter.index' such as '4.1'", number
        )
    chapter, index = parts
    return f"fig{chapter}_{int(index):02d}.png"


def transient_end(result: ClosedLoopResult, *, fraction: float = 1e-2) -> float:
    """The time after which ``||x - x_d||`` (chained) stays below ``fraction`` of its peak.

    Parameters
    ----------
    result : ClosedLoopResult
        A tracking run.
    fraction : float, default 0.01
        The level, as a fraction of the peak of ``||x - x_d||``.

    Examples
    --------
    >>> from nonholonomic.book.scenarios import scenario_a
    >>> run = scenario_a(t_final=10.0).run("chained")
    >>> 4.0 < transient_end(run) < 5.0
    True
    """
    from ..core.validation import check_scalar

    fraction = check_scalar(fraction, "fraction", where="transient_end", positive=True)
    norm = np.linalg.norm(result.chained_error, axis=1)
    above = np.nonzero(norm > fraction * norm.max())[0]
    if above.size == 0:
        return float(result.time[0])
    return float(result.time[min(above[-1] + 1, len(result.time) - 1)])


def focus_window(
    result: ClosedLoopResult, *, fraction: float = 1e-2, factor: float = 1.5
) -> tuple[float, float]:
    """The time window a tracking figure shows: from the start to ``factor`` times :func:`transient_end`,
    rounded up to a whole second and cut at the end of the run.

    Parameters
    ----------
    result : ClosedLoopResult
        A tracking run.
    fraction : float, default 0.01
        Passed to :func:`transient_end`.
    factor : float, default 1.5
        How many times the transient the window spans (at least 1 s).

    Examples
    --------
    >>> from nonholonomic.book.scenarios import scenario_a
    >>> focus_window(scenario_a(t_final=20.0).run("chained"))
    (0.0, 7.0)
    """
    t0, t_final = float(result.time[0]), float(result.time[-1])
    end = max(1.0, float(np.ceil(factor * (transient_end(result, fraction=fraction) - t0) - 1e-9)))
    return t0, min(t_final, t0 + end)


def arrival_time(result: ClosedLoopResult, *, tolerance: float = ARRIVAL_TOLERANCE) -> float | None:
    """The time from which the AUV's position stays within ``tolerance`` [m] of the origin (None if never).

    Parameters
    ----------
    result : ClosedLoopResult
        A run with the AUV's states (``original_states``).
    tolerance : float, default ARRIVAL_TOLERANCE
        The distance in metres.

    Examples
    --------
    >>> from nonholonomic.book.scenarios import scenario_c
    >>> arrival_time(scenario_c(t_final=50.0).run("original")) is None
    True
    """
    from ..core.validation import check_scalar

    tolerance = check_scalar(tolerance, "tolerance", where="arrival_time", positive=True)
    q = _need(result.original_states, "original states")
    return settling_time(result.time, np.linalg.norm(q[:, :3], axis=1), tolerance)


def _draw_curves(ax, t, curves: list[Curve], keep) -> list:
    """Draw the curves on ``ax`` (rows ``keep``); a curve equal to an earlier one of its kind is drawn
    dotted over it. Returns the legend handles of the coincidences."""
    if not curves:
        return []
    values = np.column_stack([c.values[keep] for c in curves])
    equal_to = coinciding_columns(values, groups=[c.kind for c in curves])
    notes = []
    for k, curve in enumerate(curves):
        earlier = equal_to[k]
        if earlier is None:
            ax.plot(t[keep], values[:, k], curve.style, color=curve.color, label=curve.label)
        else:
            label = f"{curve.label} = {curves[earlier].label} (dotted over it)"
            (line,) = ax.plot(
                t[keep], values[:, k], linestyle=HIDDEN_STYLE, lw=2.2, color=curve.color, label=label
            )
            notes.append(line)
    return notes


def _compact_handles(curves: list[Curve], notes: list) -> list:
    names, handles = [], []
    for curve in curves:
        name = curve.label.rsplit(" ", 1)[0]
        if name not in names:
            names.append(name)
            handles.append(Line2D([], [], color=curve.color, lw=2, label=name))
    handles.append(Line2D([], [], color="#444444", ls="-", label="desired"))
    handles.append(Line2D([], [], color="#444444", ls="--", label="actual"))
    return handles + notes


def _format_small(value: float) -> str:
    return f"{value:.0e}" if value > 0 else "0"


def draw_figure(
    number: str,
    result: ClosedLoopResult,
    ax: plt.Axes,
    *,
    title_prefix: str = "",
    window: tuple[float, float] | None = None,
) -> None:
    """Draw figure ``number`` of the seed for ``result`` on ``ax``, with title, labels and legend.

    Tracking figures (4.1-4.24) show ``window`` (default :func:`focus_window`) and say in the title what
    the rest of the run holds; point-stabilization figures (4.25-4.34) show the whole run on a time
    axis linear to 1 s and logarithmic after, with the target and the arrival marked.

    Parameters
    ----------
    number : str
        ``"4.1"`` to ``"4.34"`` (an ArgumentKeyError, also a KeyError, otherwise).
    result : ClosedLoopResult
        The run of the figure's scenario.
    ax : matplotlib.axes.Axes
        Where to draw.
    title_prefix : str, optional
        Text put before "Figure 4.k" in the title.
    window : (float, float), optional
        The time window of a tracking figure (default :func:`focus_window`); ignored for 4.25-4.34.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from nonholonomic.book.scenarios import scenario_a
    >>> run = scenario_a(t_final=5.0).run("chained")
    >>> fig, ax = plt.subplots()
    >>> draw_figure("4.3", run, ax, title_prefix="A: ", window=(0.0, 2.0))
    >>> print(ax.get_title())
    A: Figure 4.3: actual and desired chained states
    (first 2 s of 5 s; afterwards every |actual - desired| < 7e-01)
    >>> plt.close(fig)
    """
    if not isinstance(number, str) or number not in FIGURES:
        from ..core.errors import ArgumentKeyError

        raise ArgumentKeyError("draw_figure", "number", "one of the seed's figures '4.1' to '4.34'", number)
    from ..core.validation import check_instance

    check_instance(result, "result", where="draw_figure", types=ClosedLoopResult)
    spec = FIGURES[number]
    t = np.asarray(result.time, dtype=float)
    t_final = float(t[-1])
    with plt.rc_context(book_style()):
        curves = spec.curves(result)
        if spec.scenario == "C":
            keep = np.ones(len(t), dtype=bool)
            notes = _draw_curves(ax, t, curves, keep)
            _decorate_point_stabilization(ax, number, result, curves)
            detail = f"{t_final:g} s run"
        else:
            t0, t1 = focus_window(result) if window is None else window
            keep = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
            notes = _draw_curves(ax, t, curves, keep)
            ax.set_xlim(t0, t1)
            detail = (
                f"first {t1 - t0:g} s of {t_final:g} s" if t0 == t[0] else f"{t0:g}-{t1:g} s of {t_final:g} s"
            )
            after = t > t1
            if spec.gap is not None and after.any():
                gap = np.abs(np.asarray(spec.gap(result), dtype=float).reshape(len(t), -1)[after]).max()
                what = (
                    "every |actual - desired|"
                    if spec.compact_legend or spec.number in _INPUT_FIGURES
                    else "every |error|"
                )
                detail += f"; afterwards {what} < {_format_small(gap)}"
            ax.set_xlabel("time [s]")
        ax.set_ylabel(spec.ylabel)
        ax.set_title(f"{title_prefix}Figure {number}: {spec.caption}\n({detail})", fontsize="medium")
        legend_outside(ax, _compact_handles(curves, notes) if spec.compact_legend else None)


def _decorate_point_stabilization(ax, number: str, result: ClosedLoopResult, curves: list[Curve]) -> None:
    ax.set_xscale("symlog", linthresh=1.0, linscale=0.5)
    ax.set_xlim(0.0, float(result.time[-1]))
    ax.set_xlabel("time [s] (linear to 1 s, logarithmic after)")
    index = int(number.split(".")[1])
    target = 0.0
    if 28 <= index <= 30:  # angles: the target is the multiple of 2 pi at which the run ends
        target = float(angle_targets(curves[0].values[:, None])[0])
    label = "target 0" if target == 0 else f"target {target / np.pi:.0f} pi (the attitude 0)"
    ax.axhline(target, color="#777777", lw=0.9, label=label)
    if result.original_states is not None:
        arrival = arrival_time(result)
        if arrival is not None:
            ax.axvline(
                arrival,
                color="k",
                ls=":",
                lw=1.2,
                label=f"|position| < {ARRIVAL_TOLERANCE * 100:g} cm from t = {arrival:,.0f} s",
            )


def _new_figure(draw: Callable, *, figsize, ncols: int = 1) -> plt.Figure:
    """A new figure in the book's style with ``draw(axes)`` done on it (one axes, or a row of ``ncols``)."""
    with plt.rc_context(book_style()):
        if ncols == 1:
            fig, axes = plt.subplots(figsize=figsize)
        else:
            fig, axes = plt.subplots(1, ncols, figsize=figsize, layout="constrained")
        draw(axes)
    return fig


def make_figure(number: str, result: ClosedLoopResult, *, figsize=(8.5, 3.8), **options) -> plt.Figure:
    """A new figure with :func:`draw_figure` (the caller closes it).

    Parameters
    ----------
    number : str
        ``"4.1"`` to ``"4.34"``.
    result : ClosedLoopResult
        The run of the figure's scenario.
    figsize : (float, float), default (8.5, 3.8)
        The figure's size in inches.
    **options
        ``title_prefix`` and ``window`` of :func:`draw_figure`.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from nonholonomic.book.scenarios import scenario_a
    >>> fig = make_figure("4.5", scenario_a(t_final=5.0).run("chained"))
    >>> [line.get_label() for line in fig.axes[0].get_lines()]
    ['x - xd', 'y - yd', 'z - zd']
    >>> plt.close(fig)
    """
    options = check_keywords(options, draw_figure, where="make_figure", exclude=("number", "result", "ax"))
    return _new_figure(lambda ax: draw_figure(number, result, ax, **options), figsize=figsize)


def _power_norm_z(result: ClosedLoopResult) -> np.ndarray:
    from ..forms import chained_to_power

    power = chained_to_power((2, 2, 1)).to_power(result.chained_states)
    return np.linalg.norm(power[:, 4:6], axis=1)


def draw_arrival(axes, runs, *, c: float = 2.0) -> None:
    """The point-stabilization runs ``runs`` (label -> result on the AUV) in two views that make the arrival
    and the decay law readable.

    Left: the distance to the target, as its largest value over each period 2 pi of the law's oscillation,
    on logarithmic axes, with the arrival tolerance (:data:`ARRIVAL_TOLERANCE`) and each run's arrival
    time. Right: ``1 / |z|^2`` of the power coordinates ``z = (z1, z2)`` on linear axes, with a line of
    slope ``c / 2`` through each run's end: where the curve runs parallel to it, the decay is the
    algebraic law ``|z| ~ (c t / 2)^(-1/2)`` of the unsaturated law; before that the saturations set a
    constant rate.

    Parameters
    ----------
    axes : (Axes, Axes)
        The left and right axes.
    runs : mapping of str to ClosedLoopResult
        Point-stabilization runs with the AUV's states, by legend label.
    c : float, default 2.0
        The law's gain, for the slope ``c / 2`` of the guide lines.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from nonholonomic.book.scenarios import scenario_c
    >>> fig, axes = plt.subplots(1, 2, layout="constrained")
    >>> draw_arrival(axes, {"seed levels": scenario_c(t_final=10.0).run("original")})
    >>> [text.get_text() for text in fig.legends[0].get_texts()][0]  # 10 s is far too short to park
    'seed levels: never within 5 cm'
    >>> plt.close(fig)
    """
    left, right = axes
    handles = []
    for k, (label, run) in enumerate(runs.items()):
        color = _color(k)
        distance = np.linalg.norm(_need(run.original_states, "original states")[:, :3], axis=1)
        middle, peak = period_envelope(run.time, distance)
        arrival = arrival_time(run)
        text = "never within 5 cm" if arrival is None else f"within 5 cm from {arrival:,.0f} s"
        (line,) = left.loglog(middle, peak, color=color, label=f"{label}: {text}")
        handles.append(line)
        if arrival is not None:
            left.axvline(arrival, color=color, ls=":", lw=1.2)
        inverse_square = 1.0 / _power_norm_z(run) ** 2
        right.plot(run.time, inverse_square, color=color)
        t = run.time
        guide = inverse_square[-1] + c / 2 * (t - t[-1])
        shown = guide > 0
        (slope,) = right.plot(
            t[shown], guide[shown], "--", color="k", lw=0.9, label=f"slope c/2 = {c / 2:g} 1/(m^2 s)"
        )
    handles.append(
        left.axhline(
            ARRIVAL_TOLERANCE,
            color="#777777",
            lw=0.9,
            label=f"{ARRIVAL_TOLERANCE * 100:g} cm from the target",
        )
    )
    handles.append(slope)
    left.set_xlabel("time [s]")
    left.set_ylabel("distance to the target [m]\n(largest over each period 2 pi)")
    left.set_title("arrival: the distance to the target")
    right.set_xlabel("time [s]")
    right.set_ylabel("1 / |z|^2 [1/m^2]")
    right.set_title("decay law: 1/|z|^2 grows at c/2 once unsaturated")
    left.figure.legend(handles=handles, loc="outside lower center", ncol=2, fontsize="small")


def make_arrival_figure(runs, *, figsize=(12.0, 5.0), **options) -> plt.Figure:
    """A new figure with :func:`draw_arrival` (the caller closes it).

    Parameters
    ----------
    runs : mapping of str to ClosedLoopResult
        Point-stabilization runs with the AUV's states, by legend label.
    figsize : (float, float), default (12.0, 5.0)
        The figure's size in inches.
    **options
        ``c`` of :func:`draw_arrival`.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from nonholonomic.book.scenarios import scenario_c
    >>> fig = make_arrival_figure({"seed levels": scenario_c(t_final=10.0).run("original")})
    >>> [ax.get_title() for ax in fig.axes]
    ['arrival: the distance to the target', 'decay law: 1/|z|^2 grows at c/2 once unsaturated']
    >>> plt.close(fig)
    """
    options = check_keywords(options, draw_arrival, where="make_arrival_figure", exclude=("axes", "runs"))
    return _new_figure(lambda axes: draw_arrival(axes, runs, **options), figsize=figsize, ncols=2)


def draw_decay(axes, curves, *, level: float = 1e-3) -> None:
    """Normalized decays ``curves`` (label -> (time, magnitude)) on a semi-log and on a log-log axis.

    An exponential decay is a straight line on the left (log magnitude against time), an algebraic one on
    the right (log magnitude against log time).  Each curve is divided by its first value; the level
    ``level`` (default 0.1 %) is drawn, and each curve's legend entry gives the time from which it stays
    below it (:func:`~nonholonomic.analysis.diagnostics.time_to_fraction`).  The semi-log axis spans twice the
    shortest horizon (so that a fast decay is not squeezed against the axis); the log-log axis spans all.

    Parameters
    ----------
    axes : (matplotlib.axes.Axes, matplotlib.axes.Axes)
        The semi-log and the log-log axes.
    curves : mapping of str to (array, array)
        Time [s] and a positive magnitude (for example a norm of the state), by legend label.
    level : float, default 1e-3
        The fraction of the initial value whose crossing is reported.

    Examples
    --------
    >>> import matplotlib.pyplot as plt, numpy as np
    >>> fig, axes = plt.subplots(1, 2)
    >>> t = np.linspace(0.0, 20.0, 201)
    >>> draw_decay(axes, {"exponential": (t, np.exp(-t))}, level=1e-3)
    >>> axes[0].get_lines()[0].get_label()
    'exponential: below 0.001 from 7.0 s'
    >>> plt.close(fig)
    """
    from ..analysis.diagnostics import time_to_fraction

    left, right = axes
    handles = []
    for k, (label, (t, values)) in enumerate(curves.items()):
        t = np.asarray(t, dtype=float)
        v = np.asarray(values, dtype=float)
        ratio = v / v[0]
        reached = time_to_fraction(t, v, level)
        text = f"below {level:g} from {reached:,.1f} s" if reached is not None else f"never below {level:g}"
        (line,) = left.semilogy(t, ratio, color=_color(k), label=f"{label}: {text}")
        handles.append(line)
        keep = t > 0
        right.loglog(t[keep], ratio[keep], color=_color(k))
        if reached is not None:
            for ax in axes:
                ax.axvline(reached, color=_color(k), ls=":", lw=1.1)
    shortest = min(float(np.asarray(t)[-1]) for t, _ in curves.values())
    left.set_xlim(0.0, 2.0 * shortest)
    for ax in axes:
        ax.axhline(level, color="#777777", lw=0.9)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("norm / its initial value")
    handles.append(Line2D([], [], color="#777777", lw=0.9, label=f"level {level:g} of the start"))
    left.set_title("semi-log axes: exponential decay is a straight line")
    right.set_title("log-log axes: algebraic decay is a straight line")
    left.figure.legend(handles=handles, loc="outside lower center", ncol=2, fontsize="small")


def make_decay_figure(curves, *, figsize=(12.0, 5.0), **options) -> plt.Figure:
    """A new figure with :func:`draw_decay` (the caller closes it).

    Parameters
    ----------
    curves : mapping of str to (array, array)
        As for :func:`draw_decay`.
    figsize : (float, float), default (12.0, 5.0)
        The figure's size in inches.
    **options
        ``level`` of :func:`draw_decay`.

    Examples
    --------
    >>> import matplotlib.pyplot as plt, numpy as np
    >>> t = np.linspace(1.0, 100.0, 100)
    >>> fig = make_decay_figure({"algebraic": (t, 1.0 / t)}, level=0.05)
    >>> fig.axes[1].get_title()
    'log-log axes: algebraic decay is a straight line'
    >>> plt.close(fig)
    """
    options = check_keywords(options, draw_decay, where="make_decay_figure", exclude=("axes", "curves"))
    return _new_figure(lambda axes: draw_decay(axes, curves, **options), figsize=figsize, ncols=2)
