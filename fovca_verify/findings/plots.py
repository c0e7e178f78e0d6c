"""Pictures of a rollout: top view, side view and separation over time in one PNG."""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib

__all__ = [
    "plt",
    "save_figure",
    "trace_figure",
]

matplotlib.use("Agg")  # files only; never needs a display

import matplotlib.pyplot as plt
import numpy as np

from ..engines.reference import Trace
from ..files import atomic_write_bytes


def trace_figure(
    trace: Trace, title: str = "", mark: tuple[float, str] | None = None
) -> plt.Figure:
    """Top view (x-y), side view (x-z) and pairwise centre distance over time, 2r marked.

    ``mark=(time, label)`` draws a vertical line at a moment of interest (a violation).
    """
    summary = trace.summary()
    fig, (top, side, sep) = plt.subplots(1, 3, figsize=(16, 5), constrained_layout=True)
    colors = plt.get_cmap("tab10")
    t_star, (pi, pj) = summary.min_separation_time, summary.pair
    k = min(round(t_star / trace.params.dt), trace.q.shape[0] - 1)
    for a in range(trace.q.shape[1]):
        color = colors(a % 10)
        path = trace.q[:, a, :]
        top.plot(path[:, 0], path[:, 1], color=color, lw=1.5, label=f"aircraft {a}")
        top.plot(*path[0, :2], "o", color=color)
        side.plot(path[:, 0], path[:, 2], color=color, lw=1.5)
        side.plot(path[0, 0], path[0, 2], "o", color=color)
        if a in (pi, pj):
            top.plot(*path[k, :2], "x", color="k", ms=9)
            side.plot(path[k, 0], path[k, 2], "x", color="k", ms=9)
            top.add_patch(plt.Circle(tuple(path[k, :2]), trace.params.r, fill=False, color=color))
    top.set(title="top view", xlabel="x", ylabel="y")
    top.set_aspect("equal", adjustable="datalim")
    top.legend(loc="best", fontsize=8)
    side.set(title="side view", xlabel="x", ylabel="z (height)")
    i, j = np.triu_indices(trace.q.shape[1], k=1)
    distance = np.linalg.norm(trace.q[:, j] - trace.q[:, i], axis=-1)
    for p in range(distance.shape[1]):
        sep.plot(trace.times, distance[:, p], lw=1, label=f"{i[p]}-{j[p]}" if len(i) <= 6 else None)
    two_r = 2.0 * trace.params.r
    sep.axhline(two_r, color="red", ls="--", label="2r (collision)")
    sep.plot([t_star], [summary.min_separation], "kx", ms=9)
    sep.annotate(
        f"min {summary.min_separation:.3g} at t={t_star:.3g}",
        (t_star, summary.min_separation),
        textcoords="offset points",
        xytext=(8, 8),
    )
    if mark is not None:
        sep.axvline(mark[0], color="purple", ls=":", label=mark[1])
    sep.set(title="separation ||q_i - q_j||", xlabel="time", ylabel="distance", ylim=(0, None))
    sep.legend(loc="best", fontsize=8)
    fig.suptitle(title or f"{trace.controller}: status {trace.status}")
    return fig


def save_figure(fig: plt.Figure, path: str | Path) -> None:
    """Save a figure as PNG atomically, then release it."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    atomic_write_bytes(Path(path), buffer.getvalue())
