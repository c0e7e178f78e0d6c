"""The risk curve ``P(min gap < x)`` over ``x``, and its extrapolation towards ``x = 0``.

Measured points come from what an estimator simulated: crude Monte Carlo gives the empirical
``P(g < x)`` on a grid of ``x`` (kept where at least :data:`MIN_COUNT` runs fall below, so each
point has a cv under about 30%); subset simulation gives ``P(g < x_k)`` at each of its levels.
When the event itself was not reached, the straight line through the lowest measured points
in ``(x, log10 P)`` is continued down to the event's threshold: an *extrapolation*, recorded and
drawn as such (dashed), never as an estimate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...files import JSONObject
from ...model.geometry import Array

__all__ = [
    "FIT_POINTS",
    "MIN_COUNT",
    "RiskCurve",
    "from_levels",
    "from_margins",
    "plot",
]

MIN_COUNT = 10
"""Crude points are kept where at least this many runs fall below ``x``."""

FIT_POINTS = 3
"""The lowest measured points the extrapolation line is fitted through."""


@dataclass(frozen=True)
class RiskCurve:
    """Measured ``(x, P(g < x))`` points and, if the event was not reached, the extrapolated
    ``P(g < threshold)`` (``extrapolated``; None when there is nothing to extrapolate)."""

    points: list[tuple[float, float]]
    threshold: float
    extrapolated: float | None
    source: str

    def to_dict(self) -> JSONObject:
        return {
            "source": self.source,
            "points": [list(p) for p in self.points],
            "threshold": self.threshold,
            "extrapolated_to_threshold": self.extrapolated,
            "extrapolation_note": "a log-linear fit through the lowest measured points, "
            "continued to the threshold: an extrapolation, not an estimate"
            if self.extrapolated is not None
            else None,
        }


def from_margins(margins: Array, threshold: float, grid: int = 40) -> RiskCurve:
    """The empirical curve of a crude sample on ``grid`` values of ``x`` above the threshold."""
    g = np.sort(np.asarray(margins, dtype=np.float64))
    n = len(g)
    if n == 0:
        return RiskCurve([], threshold, None, "crude")
    top = float(np.quantile(g, 0.5))
    xs = np.linspace(threshold, max(top, threshold), grid)
    counts = np.searchsorted(g, xs, side="left")  # runs with g < x
    points = [(float(x), float(c / n)) for x, c in zip(xs, counts, strict=True) if c >= MIN_COUNT]
    return _with_extrapolation(points, threshold, reached=bool(counts[0] > 0), source="crude")


def from_levels(levels: list[tuple[float, float]], threshold: float) -> RiskCurve:
    """The curve of subset simulation's levels ``(x_k, P(g < x_k))``."""
    points = [(x, p) for x, p in levels if math.isfinite(p) and p > 0]
    reached = bool(points) and points[-1][0] <= threshold
    return _with_extrapolation(points, threshold, reached, "subset levels")


def _with_extrapolation(
    points: list[tuple[float, float]], threshold: float, reached: bool, source: str
) -> RiskCurve:
    fit = sorted(points)[:FIT_POINTS]
    if reached or len(fit) < 2 or fit[0][0] <= threshold:
        return RiskCurve(points, threshold, None, source)
    x = np.array([a for a, _ in fit])
    y = np.log10([b for _, b in fit])
    slope, intercept = np.polyfit(x, y, 1)
    value = 10.0 ** float(min(intercept + slope * threshold, y.min()))  # never rising
    return RiskCurve(points, threshold, value, source)


def plot(curve: RiskCurve, path: Path, title: str) -> None:
    """Draw the curve (log scale), the extrapolation dashed and labelled as one."""
    from ...findings.plots import plt, save_figure

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    if curve.points:
        xs, ps = zip(*sorted(curve.points), strict=True)
        ax.semilogy(xs, ps, "o-", label=f"measured ({curve.source})")
        if curve.extrapolated is not None:
            ax.semilogy([xs[0], curve.threshold], [ps[0], curve.extrapolated], "k--",
                        label="extrapolation (not an estimate)")  # fmt: skip
            ax.plot([curve.threshold], [curve.extrapolated], "kx")
    ax.axvline(curve.threshold, color="r", lw=0.8, label=f"event threshold x = {curve.threshold:g}")
    ax.set_xlabel("x (minimum surface gap)")
    ax.set_ylabel("P(min gap < x) per encounter")
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, path)
