"""Rendering an envelope map: the heatmap (or 1D curve), the cell CSV, the report and the JSON.

:func:`write_envelope` writes all four for one
:class:`~fovca_verify.studies.envelope.study.EnvelopeResult`; angles (``alpha_s``, ``rho``) are
shown
in degrees and stored in radians.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from ...files import atomic_write_text
from ..tables import csv_text, requirement_words, write_json
from .axes import Axis
from .study import EnvelopeResult

__all__ = [
    "Overlay",
    "envelope_csv",
    "envelope_figure",
    "envelope_markdown",
    "write_envelope",
]


def _display(a: Axis, values: np.ndarray) -> tuple[np.ndarray, str]:
    """Angles are shown in degrees."""
    if a.name in ("alpha_s", "rho"):
        return np.degrees(values), f"{a.name} (deg)"
    return values, a.label


Overlay = Callable[[Any, EnvelopeResult], None]
"""Draws extra curves on a heatmap axes (e.g. an analytic boundary), in display units."""


def envelope_figure(result: EnvelopeResult, title: str = "", overlay: Overlay | None = None) -> Any:
    """Heatmap of the worst margin with the zero contour (2D), or margin against x (1D)."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import TwoSlopeNorm

    from ...findings import plots  # noqa: F401  (selects the Agg backend)

    xs, xlabel = _display(result.x, result.xs)
    finite = result.margins[np.isfinite(result.margins)]
    top = float(finite.max()) if finite.size else 1.0
    shown = np.where(np.isfinite(result.margins), result.margins, top)
    fig, ax = plt.subplots(figsize=(7.5, 5.5), constrained_layout=True)
    if result.y is None:
        ax.plot(xs, shown[0], "o-", color="tab:blue", label=f"worst {result.property_name} margin")
        ax.axhline(0.0, color="red", ls="--", label="0 (violation below)")
        bad = result.violated[0]
        if bad.any():
            ax.plot(xs[bad], shown[0][bad], "x", color="red", ms=9, label="violation found")
        if overlay is not None:
            overlay(ax, result)
        ax.set(xlabel=xlabel, ylabel="worst margin found")
        ax.legend(loc="best", fontsize=8)
    else:
        ys, ylabel = _display(result.y, result.ys)
        low, high = float(np.min(shown)), float(np.max(shown))
        if low < 0.0 < high:
            norm: Any = TwoSlopeNorm(vmin=low, vcenter=0.0, vmax=high)
        else:
            norm = None
        mesh = ax.pcolormesh(xs, ys, shown, cmap="RdBu", norm=norm, shading="nearest")
        fig.colorbar(mesh, ax=ax, label=f"worst {result.property_name} margin (<0: violated)")
        if result.crosses_zero:
            ax.contour(xs, ys, shown, levels=[0.0], colors="k", linewidths=2)
            ax.plot([], [], "k-", lw=2, label="margin 0 (where safety ends)")
        bad = result.violated
        if bad.any():
            gx, gy = np.meshgrid(xs, ys)
            ax.plot(gx[bad], gy[bad], "x", color="k", ms=4, alpha=0.6, label="violation found")
        if overlay is not None:
            overlay(ax, result)
        ax.set(xlabel=xlabel, ylabel=ylabel, xlim=(xs.min(), xs.max()), ylim=(ys.min(), ys.max()))
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best", fontsize=8)
    judged = result.property_name if result.requirement is None else result.requirement.label
    ax.set_title(
        title
        or f"{judged:.60} on {result.space}: {result.method}, "
        f"{result.budget_per_cell} simulations per cell"
    )
    return fig


def envelope_csv(result: EnvelopeResult) -> str:
    """One row per cell: x, y, margin (``inf``: never applied), violated, simulations, seed."""
    header = [result.x.name] + ([result.y.name] if result.y is not None else [])
    rows = []
    for iy, yv in enumerate(result.ys):
        for ix, xv in enumerate(result.xs):
            coords = [float(xv)] + ([float(yv)] if result.y is not None else [])
            m = float(result.margins[iy, ix])
            rows.append([*coords, m if math.isfinite(m) else math.inf,
                         int(result.violated[iy, ix]), int(result.simulations[iy, ix]),
                         int(result.seeds[iy, ix])])  # fmt: skip
    return csv_text([*header, "margin", "violated", "simulations", "seed"], rows)


def _fmt(v: float | None, a: Axis | None = None) -> str:
    """A coordinate for the report; angles also in degrees."""
    if v is None:
        return "—"
    if a is not None and a.name in ("alpha_s", "rho"):
        return f"{v:.4g} ({math.degrees(v):.3g} deg)"
    return f"{v:.4g}"


def envelope_markdown(result: EnvelopeResult, title: str = "", notes: Sequence[str] = ()) -> str:
    """A short report: the setting, the worst margin, and the boundary row by row."""
    d = result.to_dict()
    lines = [
        f"# {title or 'Envelope'}",
        "",
        f"- x: `{result.x.name}` in [{result.x.low:.4g}, {result.x.high:.4g}] "
        f"({len(result.xs)} values)",
    ]
    if result.y is not None:
        lines.append(
            f"- y: `{result.y.name}` in [{result.y.low:.4g}, {result.y.high:.4g}] "
            f"({len(result.ys)} values)"
        )
    lines += [
        f"- space `{result.space}`, property `{result.property_name}`, falsifier "
        f"`{result.method}`, {result.budget_per_cell} simulations per cell, seed {result.seed} "
        f"(cell seeds derived from (seed, cell index))",
        f"- {d['cells_violated']} of {d['cells']} cells violated; worst margin "
        f"{d['worst_margin']:.4g}; {d['simulations']} simulations in {result.seconds:.1f} s",
        *(
            []
            if result.requirement is None
            else [
                f"- judged by the {requirement_words(result.requirement.record())}: a cell's "
                "margin is the requirement's robustness over the whole run (negative: violated)"
            ]
        ),
        "- a positive cell means the falsifier found nothing there, not that it is proven safe",
        *[f"- {n}" for n in notes],
        "",
    ]
    if result.y is None:
        lines += [f"| {result.x.name} | worst margin | violated |", "|---|---|---|"]
        for ix, xv in enumerate(result.xs):
            m = float(result.margins[0, ix])
            lines.append(
                f"| {_fmt(xv, result.x)} | {m:.4g} | {'yes' if result.violated[0, ix] else 'no'} |"
            )
    else:
        lines += [
            f"| {result.y.name} | safety ends at {result.x.name} ≈ (sign changes) | "
            f"{result.x.name} range violated |",
            "|---|---|---|",
        ]
        for row in result.boundary():
            crossings = ", ".join(_fmt(c, result.x) for c in row.crossings_x) or "none"
            bad = row.violated_x
            span = "none" if bad is None else f"{_fmt(bad[0], result.x)} … {_fmt(bad[1], result.x)}"
            lines.append(f"| {_fmt(row.y, result.y)} | {crossings} | {span} |")
    return "\n".join(lines) + "\n"


def write_envelope(
    result: EnvelopeResult,
    out: Path,
    stem: str = "envelope",
    title: str = "",
    notes: Sequence[str] = (),
    overlay: Overlay | None = None,
) -> EnvelopeResult:
    """Write ``STEM.png``, ``STEM.csv``, ``STEM.md`` and ``STEM.json`` into ``out``.

    Returns ``result`` with those files (``files``: kind -> path).
    """
    from ...findings.plots import save_figure

    out.mkdir(parents=True, exist_ok=True)
    files = {kind: str(out / f"{stem}.{kind}") for kind in ("png", "csv", "md", "json")}
    result = replace(result, files=files)
    save_figure(envelope_figure(result, title, overlay), files["png"])
    atomic_write_text(Path(files["csv"]), envelope_csv(result))
    atomic_write_text(Path(files["md"]), envelope_markdown(result, title, notes))
    data = result.to_dict()
    data["title"], data["notes"] = title, list(notes)
    write_json(Path(files["json"]), data)
    return result
