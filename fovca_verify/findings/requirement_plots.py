"""Pictures of a requirement on one run: its robustness over time, and who sees whom.

:func:`robustness_series` and :func:`~.sensing.sensing_timeline` compute what is drawn
(plain arrays, tested on their own); :func:`robustness_figure` and :func:`sensing_figure`
draw them; :func:`write_run_figures` writes both beside a run's PNG (``RUN.png`` ->
``RUN.robustness.png`` and ``RUN.sensing.png``), as ``fovca replay --plot``, ``fovca simulate
--plot`` and every counterexample file's picture do.

The robustness of an STL spec is a signal, ``rho(phi, t)`` at every sample (rtamt's
discrete-time semantics, :func:`~fovca_verify.requirements.robustness.robustness_signal`);
the spec's margin is its value at ``t = 0``. A Python requirement gives one number for the
whole run, and its figure says so instead of drawing a curve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..engines.reference import Trace
from ..model.geometry import Array
from ..requirements.robustness import robustness_signal
from ..requirements.signals import signals_from_trace
from ..requirements.stl import Node, Spec
from .sensing import Interval, SensingTimeline, intervals, sensing_timeline

if TYPE_CHECKING:  # matplotlib is imported when a figure is drawn, not with this module
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "MAX_PAIR_ROWS",
    "RobustnessSeries",
    "companion_paths",
    "python_requirement_figure",
    "robustness_figure",
    "robustness_series",
    "sensing_figure",
    "write_run_figures",
]

MAX_PAIR_ROWS = 20
"""The most ordered pairs a sensing timeline draws (the closest pairs first beyond that)."""
_MAX_SIGNAL_LINES = 6
_TEMPORAL = ("always", "eventually", "historically", "once")


@dataclass(frozen=True)
class RobustnessSeries:
    """What a robustness-over-time plot draws for one spec on one run."""

    text: str
    """The spec's text."""
    times: Array
    """The sample times ``k dt``, ``(T,)``."""
    robustness: Array
    """``rho(phi, t)`` at every sample; ``robustness[0]`` is the spec's margin."""
    operand: Array | None
    """For a spec whose outermost operator is temporal (``always`` ...), the robustness of
    its operand, which shows the moments that make it negative; else None."""
    violated: tuple[Interval, ...]
    """The stretches of samples where ``rho(phi, t) < 0``."""
    signals: dict[str, Array]
    """The signals the spec reads, ``(T,)`` each."""
    thresholds: dict[str, tuple[float, ...]]
    """Per signal, the constants the spec compares it with directly (``gap >= 0.5``)."""


def _thresholds(formula: Node) -> dict[str, tuple[float, ...]]:
    """The constants of the predicates ``signal OP constant`` (either side) of ``formula``."""
    found: dict[str, set[float]] = {}
    for node in formula.walk():
        if node.op != "pred" or len(node.children) != 2:
            continue
        a, b = node.children
        if a.op == "var" and b.op == "const":
            found.setdefault(str(a.name), set()).add(float(b.value or 0.0))
        elif b.op == "var" and a.op == "const":
            found.setdefault(str(b.name), set()).add(float(a.value or 0.0))
    return {k: tuple(sorted(v)) for k, v in found.items()}


def robustness_series(spec: Spec, trace: Trace) -> RobustnessSeries:
    """``rho(phi, t)`` of ``spec`` at every sample of ``trace``, and what its plot shows.

    The values are :func:`~fovca_verify.requirements.robustness.robustness_signal` on the
    trace's signals (:func:`~fovca_verify.requirements.signals.signals_from_trace`), so
    ``robustness[0]`` is :func:`~fovca_verify.requirements.robustness.trace_robustness`
    for a finite run. A bound off the time grid or a signal outside the fleet is a
    :class:`~fovca_verify.requirements.stl.SpecError`.
    """
    spec.check_dt(trace.params.dt)
    spec.check_fleet(trace.q.shape[1])
    signals = signals_from_trace(trace, spec.signals)
    values = {name: signals[name] for name in spec.signals}

    def rho(node: Node) -> Array:
        out = robustness_signal(node, values, signals.lengths, signals.dt, spec.text)
        return np.asarray(out[0], dtype=np.float64)

    series = rho(spec.formula)
    operand = rho(spec.formula.children[0]) if spec.formula.op in _TEMPORAL else None
    with np.errstate(invalid="ignore"):
        violated = intervals(series < 0.0)
    times = np.arange(series.shape[0], dtype=np.float64) * signals.dt
    return RobustnessSeries(
        text=spec.text, times=times, robustness=series, operand=operand, violated=violated,
        signals={name: np.asarray(values[name][0]) for name in spec.signals},
        thresholds=_thresholds(spec.formula),
    )  # fmt: skip


def _span(interval: Interval, times: Array) -> tuple[float, float]:
    """The time span a stretch of samples covers: half a step either side, within the run."""
    dt = float(times[1] - times[0]) if times.shape[0] > 1 else 1.0
    start = max(float(times[interval[0]]) - dt / 2, float(times[0]))
    stop = min(float(times[interval[1]]) + dt / 2, float(times[-1]))
    return start, max(stop, start + dt / 4)


def _wrapped(text: str, width: int = 90) -> str:
    return "\n".join(text[k : k + width] for k in range(0, len(text), width))


def robustness_figure(series: RobustnessSeries, signals: bool = True) -> Figure:
    """``rho(phi, t)`` over time with the zero line and the violated stretches shaded; with
    ``signals``, a panel below with each signal the spec reads and the constants it compares
    them with."""
    from .plots import plt

    shown = list(series.signals)[:_MAX_SIGNAL_LINES] if signals else []
    rows = 2 if shown else 1
    fig, axes = plt.subplots(rows, 1, figsize=(11, 3.6 * rows), sharex=True, squeeze=False,
                             constrained_layout=True)  # fmt: skip
    top = axes[0][0]
    t = series.times
    for k, interval in enumerate(series.violated):
        top.axvspan(*_span(interval, t), color="red", alpha=0.15, lw=0,
                    label="violated: rho(phi, t) < 0" if k == 0 else None)  # fmt: skip
    top.axhline(0.0, color="k", lw=0.8)
    if series.operand is not None:
        top.plot(t, series.operand, color="0.55", lw=0.9, ls="--",
                 label="rho(operand, t): the outermost operator's argument")  # fmt: skip
    top.plot(t, series.robustness, color="C0", lw=1.6, label="rho(phi, t)")
    margin = float(series.robustness[0]) if t.shape[0] else math.nan
    top.plot([0.0], [margin], "o", color="C0")
    top.annotate(f"margin rho(phi, 0) = {margin:+.4g}", (0.0, margin),
                 textcoords="offset points", xytext=(8, 8))  # fmt: skip
    top.set(ylabel="robustness", title=_wrapped(series.text))
    top.legend(loc="best", fontsize=8)
    if shown:
        low = axes[1][0]
        for k, name in enumerate(shown):
            color = f"C{k % 10}"
            low.plot(t, series.signals[name], color=color, lw=1.1, label=name)
            for c in series.thresholds.get(name, ()):
                low.axhline(c, color=color, ls=":", lw=0.9)
        more = len(series.signals) - len(shown)
        low.set(ylabel="signal", title="the signals the spec reads (dotted: the constants it "
                "compares them with)" + (f"; {more} more not drawn" if more else ""))  # fmt: skip
        low.legend(loc="best", fontsize=8)
    axes[-1][0].set(xlabel="time (s)")
    return fig


def python_requirement_figure(name: str, margin: float) -> Figure:
    """The figure of a Python requirement: its one number, and why there is no curve."""
    from .plots import plt

    fig, ax = plt.subplots(figsize=(8, 2.4), constrained_layout=True)
    ax.axis("off")
    ax.text(0.5, 0.5, f"Python requirement {name}\nrecorded margin {margin:+.6g}\n(a Python "
            "requirement returns one number for the whole run: no robustness over time)",
            ha="center", va="center", fontsize=11, transform=ax.transAxes)  # fmt: skip
    return fig


def _pair_rows(timeline: SensingTimeline) -> tuple[list[tuple[int, int]], int]:
    """The ordered pairs drawn (at most :data:`MAX_PAIR_ROWS`, the closest pairs first), and
    how many there are in all."""
    n = timeline.n_aircraft
    ordered = [(i, j) for i in range(n) for j in range(n) if i != j]
    if len(ordered) <= MAX_PAIR_ROWS:
        return ordered, len(ordered)

    def closest(pair: tuple[int, int]) -> float:
        gap = timeline.gaps[min(pair), max(pair)]
        return float(np.nanmin(gap)) if np.isfinite(gap).any() else math.inf

    kept = sorted(ordered, key=closest)[:MAX_PAIR_ROWS]
    return sorted(kept), len(ordered)


def _timeline_axes(ax: Axes, timeline: SensingTimeline) -> None:
    """One row per ordered pair ``i sees j``: in view (dark within ``R_s``, light beyond),
    mutually blind stretches shaded red behind both of the pair's rows."""
    rows, total = _pair_rows(timeline)
    t = timeline.times
    labels: set[str] = set()

    def once(label: str) -> str | None:
        if label in labels:
            return None
        labels.add(label)
        return label

    for row, (i, j) in enumerate(rows):
        for interval in timeline.mutually_blind(i, j):
            a, b = _span(interval, t)
            ax.broken_barh([(a, b - a)], (row - 0.5, 1.0), color="red", alpha=0.22, lw=0,
                           label=once("mutually blind while approaching (blind_i_j)"))  # fmt: skip
        near = timeline.in_view[:, i, j] & timeline.in_range[:, i, j]
        far = timeline.in_view[:, i, j] & ~timeline.in_range[:, i, j]
        for mask, alpha, label in ((near, 1.0, "in view, within R_s"),
                                   (far, 0.35, "in view, beyond R_s")):  # fmt: skip
            spans = [_span(iv, t) for iv in intervals(mask)]
            if spans:
                bars = [(a, b - a) for a, b in spans]
                ax.broken_barh(bars, (row - 0.3, 0.6), color=f"C{i % 10}", alpha=alpha, lw=0,
                               label=once(label))  # fmt: skip
    worst = float(t[timeline.worst])
    ax.axvline(worst, color="k", ls=":", lw=1, label=f"{timeline.worst_reason}, t = {worst:.4g} s")
    ax.set_yticks(range(len(rows)), [f"{i} sees {j}" for i, j in rows])
    ax.set_ylim(len(rows) - 0.5, -0.5)
    ax.set_xlim(float(t[0]), max(float(t[-1]), float(t[0]) + 1e-9))
    shown = "" if len(rows) == total else f" ({len(rows)} of {total} ordered pairs, the closest)"
    ax.set(xlabel="time (s)", title="sensing timeline: j in i's field of view, "
           "lambda_ij <= alpha_s (eq. 3)" + shown)  # fmt: skip
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=4, fontsize=8, frameon=False)


def _wedges_axes(ax: Axes, timeline: SensingTimeline, trace: Trace) -> None:
    """The top view at the worst moment: paths, each aircraft's field of view (half-angle
    ``alpha_s`` about its heading, radius ``R_s + 2r``: where another's centre is sensed)."""
    from matplotlib.patches import Circle, Wedge

    k, p = timeline.worst, trace.params
    samples = timeline.times.shape[0]
    radius = p.R_s + 2.0 * p.r
    half = math.degrees(min(p.alpha_s, math.pi))
    for a in range(timeline.n_aircraft):
        color = f"C{a % 10}"
        path = trace.q[:samples, a, :2]
        ax.plot(path[:, 0], path[:, 1], color=color, lw=0.8, alpha=0.6)
        x, y = trace.q[k, a, :2]
        heading = float(trace.theta[k, a])
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(heading)):
            continue
        centre = math.degrees(heading)
        ax.add_patch(Wedge((x, y), radius, centre - half, centre + half, color=color,
                           alpha=0.12, lw=0))  # fmt: skip
        ax.add_patch(Wedge((x, y), radius, centre - half, centre + half, fill=False,
                           color=color, lw=0.8))  # fmt: skip
        ax.add_patch(Circle((x, y), p.r, color=color, alpha=0.5))
        tip = (x + 0.35 * radius * math.cos(heading), y + 0.35 * radius * math.sin(heading))
        ax.annotate("", tip, (x, y), arrowprops={"arrowstyle": "->", "color": color})
        ax.annotate(str(a), (x, y), textcoords="offset points", xytext=(6, -12), color=color)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set(xlabel="x", ylabel="y", title=f"top view at t = {timeline.times[k]:.4g} s "
           f"({timeline.worst_reason})\nfields of view: half-angle alpha_s = "
           f"{math.degrees(p.alpha_s):.4g} deg, radius R_s + 2r")  # fmt: skip


def sensing_figure(timeline: SensingTimeline, trace: Trace, title: str = "") -> Figure:
    """The sensing timeline beside the top view at the worst moment with each aircraft's
    field-of-view wedge."""
    from .plots import plt

    rows = len(_pair_rows(timeline)[0])
    fig, (left, right) = plt.subplots(
        1, 2, figsize=(16, max(4.5, 1.2 + 0.4 * rows)), width_ratios=(1.6, 1),
        constrained_layout=True,
    )  # fmt: skip
    _timeline_axes(left, timeline)
    _wedges_axes(right, timeline, trace)
    if title:
        fig.suptitle(title)
    return fig


def companion_paths(png: str | Path) -> dict[str, Path]:
    """The figures written beside ``RUN.png``: ``robustness`` (``RUN.robustness.png``, for a
    user's requirement) and ``sensing`` (``RUN.sensing.png``)."""
    stem = Path(png).with_suffix("")
    return {kind: stem.with_name(f"{stem.name}.{kind}.png") for kind in ("robustness", "sensing")}


def write_run_figures(
    trace: Trace,
    png: str | Path,
    spec: Spec | None = None,
    requirement: tuple[str, float] | None = None,
    worst: tuple[float, str] | None = None,
    title: str = "",
) -> list[Path]:
    """Write the figures beside the run's PNG ``png`` (:func:`companion_paths`); return them.

    Parameters
    ----------
    trace : Trace
        The run.
    spec : Spec, optional
        An STL spec: its robustness over time.
    requirement : (str, float), optional
        A Python requirement's import path and margin (drawn as one number).
    worst : (float, str), optional
        A finding's worst moment and whose it is (default: the smallest gap).
    """
    from .plots import save_figure

    paths = companion_paths(png)
    written = []
    if spec is not None:
        save_figure(robustness_figure(robustness_series(spec, trace)), paths["robustness"])
        written.append(paths["robustness"])
    elif requirement is not None:
        save_figure(python_requirement_figure(*requirement), paths["robustness"])
        written.append(paths["robustness"])
    at, why = worst if worst is not None else (None, "smallest gap")
    save_figure(sensing_figure(sensing_timeline(trace, at, why), trace, title), paths["sensing"])
    written.append(paths["sensing"])
    return written
