"""The paper's guarantee against its own limits (Props. 1-2, Sec. VI), as envelope maps.

:data:`ENVELOPES` are the maps (time step x initial gap, yaw coefficient x initial gap,
alpha_s x rho with Prop. 1's analytic boundary drawn over it, fleet size);
:func:`reproduce_envelopes` computes them with
:func:`~fovca_verify.studies.envelope.study.run_envelope`
and writes each map and a summary.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ...campaigns.checkpoint import CellJournal, DirLock, check_journals
from ...campaigns.runner import Pool
from ...errors import EnvironmentFault
from ...files import JSONObject, atomic_write_text
from ...model.params import Params, rho_boundary
from ..tables import write_json
from .axes import Axis, parse_axis
from .render import write_envelope
from .study import EnvelopeResult, keeping, progress_bar, run_envelope

__all__ = [
    "ENVELOPES",
    "EnvelopeSpec",
    "EnvelopesResult",
    "prop1_boundary",
    "reproduce_envelopes",
]


def prop1_boundary(alpha_s: np.ndarray) -> np.ndarray:
    """Prop. 1's exact boundary ``rho* = a - asin(tan a)``, ``a = alpha_s - pi/2`` (radians).

    Below ``rho*`` a mutually blind pair can close in (``l_sat > v tan a``); defined for
    ``0 < a <= pi/4``, beyond which every ``rho`` is safe (NaN there and for ``a <= 0``).
    """
    alpha = np.asarray(alpha_s, dtype=float)
    lows = [b[0] if (b := rho_boundary(float(x))) else np.nan for x in alpha.ravel()]
    return np.asarray(lows, dtype=float).reshape(alpha.shape)


def _prop1_overlay(ax: Any, result: EnvelopeResult) -> None:
    alpha = np.linspace(result.x.low, result.x.high, 400)
    rho = prop1_boundary(alpha)
    ax.plot(np.degrees(alpha), np.degrees(rho), "m--", lw=2,
            label="Prop. 1 exact: rho* = a - asin(tan a)")  # fmt: skip
    ax.plot(np.degrees(alpha), np.degrees(alpha - math.pi / 2), "g:", lw=1.5,
            label="rho = alpha_s - pi/2 (l_sat = 0)")  # fmt: skip
    ax.axhline(0.0, color="orange", ls=":", lw=1.5, label="rho = 0 (paper's hypothesis)")
    ax.axvline(90.0, color="grey", ls=":", lw=1)


@dataclass(frozen=True)
class EnvelopeSpec:
    """One map of :func:`reproduce_envelopes`."""

    stem: str
    title: str
    x: str
    y: str | None
    property_name: str
    notes: tuple[str, ...] = ()
    grid: tuple[int, int] = (10, 10)
    overlay: Callable[[Any, EnvelopeResult], None] | None = None


ENVELOPES: tuple[EnvelopeSpec, ...] = (
    EnvelopeSpec(
        "dt-vs-gap", "Time step against initial gap (pair space, separation)",
        "dt=0.02:1.0", "min-gap=0.25:4", "separation",
        ("The proofs are in continuous time; the paper simulated dt = 0.05 s.",
         "Horizon held at 50 s: a cell runs ceil(1000 * 0.05 / dt) steps.",
         "The separation margin of a cell cannot exceed its min-gap (the run starts there)."),
        grid=(12, 10),
    ),
    EnvelopeSpec(
        "k_yaw-vs-gap", "Yaw-avoidance coefficient k against initial gap (pair, separation)",
        "k_yaw=0:2.5", "min-gap=0.25:4", "separation",
        ("Eq. 15 prints k = 2 (`-2 pi v_max / d_ij`); [12] used k = 1; Prop. 2 needs k >= 2.",
         "At k = 0 a fully weighted encounter does not turn at all (eq. 15's heading term has "
         "weight 1 - max_j beta_a beta_d = 0)."),
        grid=(11, 10),
    ),
    EnvelopeSpec(
        "alpha_s-vs-rho-blind", "alpha_s against rho (pair space, blind-approach = Prop. 1)",
        "alpha_s=85deg:150deg", "rho=-25deg:20deg", "blind-approach",
        ("Dashed magenta: Prop. 1's exact boundary rho* = a - asin(tan a), a = alpha_s - pi/2 "
         "(`fovca prove`, P1-boundary); every rho is safe for alpha_s >= 135 deg.",
         "Paper's hypotheses: alpha_s > 90 deg and 0 < rho < alpha_s - 90 deg (between the "
         "orange and green lines).", "Axes shown in degrees; CSV in radians."),
        grid=(14, 10),
        overlay=_prop1_overlay,
    ),
    EnvelopeSpec(
        "alpha_s-vs-rho-separation", "alpha_s against rho (pair space, separation)",
        "alpha_s=85deg:150deg", "rho=-25deg:20deg", "separation",
        ("Same grid as the blind-approach map; a blind approach need not end in contact.",
         "Axes shown in degrees; CSV in radians."),
        grid=(14, 10),
        overlay=_prop1_overlay,
    ),
    EnvelopeSpec(
        "fleet", "Fleet size (swarm space, separation)", "fleet=2:12", None, "separation",
        ("Props. 1-2 are pairwise: nothing is proven for three or more aircraft.",
         "Swarm space: N aircraft in a 40 x 40 x 8 box, initial gaps >= 1, free headings, "
         "each bound for its own point in the box, 1000 steps."),
        grid=(11, 1),
    ),
)  # fmt: skip


@dataclass
class EnvelopesResult:
    """The maps of :func:`reproduce_envelopes` by stem, and the files written."""

    maps: dict[str, EnvelopeResult]
    seconds: float
    files: dict[str, str] = field(default_factory=dict)

    def to_dict(self) -> JSONObject:
        return {
            "figure": "envelopes",
            "maps": {k: v.to_dict() for k, v in self.maps.items()},
            "seconds": self.seconds,
            "files": dict(self.files),
        }


def reproduce_envelopes(
    out: Path,
    grid: tuple[int, int] | None = None,
    budget_per_cell: int = 200,
    seed: int = 0,
    params: Params = Params(),
    only: Sequence[str] | None = None,
    show_progress: bool = True,
    pool: Pool | None = None,
    resume: bool = False,
    specs: Sequence[EnvelopeSpec] = ENVELOPES,
    summary: bool = True,
    control_points: int = 2,
) -> EnvelopesResult:
    """The paper's guarantee against its own limits (Props. 1-2, Sec. VI), as envelope maps.

    Time step x initial gap, yaw coefficient x initial gap, alpha_s x rho (Prop. 1, with the
    analytic boundary drawn over it; and separation), and a fleet-size sweep. ``grid``
    overrides every map's grid (a 1D sweep uses its first number); ``only`` picks maps by stem.
    The cells run on ``pool`` (see :func:`~fovca_verify.studies.envelope.study.run_envelope`);
    ``out`` is
    locked while they run, each map journals its finished cells (``<stem>.cells.json``), and
    ``resume`` takes those instead of running them again. ``specs`` are the maps to choose
    from (default :data:`ENVELOPES`); ``summary`` writes ``envelopes.md`` and ``summary.json``
    (a caller with its own summary turns it off); a signal axis takes ``control_points``.
    """
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    with DirLock(out):
        chosen = [spec for spec in specs if only is None or spec.stem in only]
        check_journals(out, [spec.stem for spec in chosen], resume)
        journals = [CellJournal(out, spec.stem, resume) for spec in chosen]
        try:
            result = _run_maps(out, chosen, journals, start, grid, budget_per_cell, seed, params,
                               show_progress, pool, control_points)  # fmt: skip
            if summary:
                _write_summary(out, chosen, result)
        except EnvironmentFault as exc:  # told what every map kept, not only the one that failed
            raise keeping(exc, journals) from None
        return result


def _run_maps(
    out: Path,
    chosen: list[EnvelopeSpec],
    journals: list[CellJournal],
    start: float,
    grid: tuple[int, int] | None,
    budget_per_cell: int,
    seed: int,
    params: Params,
    show_progress: bool,
    pool: Pool | None,
    control_points: int,
) -> EnvelopesResult:
    """The maps ``chosen`` of :func:`reproduce_envelopes`, each journalled in ``journals``."""
    maps: dict[str, EnvelopeResult] = {}
    for spec, journal in zip(chosen, journals, strict=True):
        x: Axis = parse_axis(spec.x, "x", params)
        y = parse_axis(spec.y, "y", params) if spec.y else None
        g = grid if grid is not None else spec.grid
        cells = (g[0], g[1] if y is not None else 1)
        update, close = progress_bar(cells[0] * cells[1]) if show_progress else (None, None)
        try:
            result = run_envelope(x, y, cells, property_name=spec.property_name,
                                  budget_per_cell=budget_per_cell, seed=seed, base=params,
                                  progress=update, pool=pool, journal=journal,
                                  control_points=control_points)  # fmt: skip
        finally:
            if close is not None:
                close()
        result = write_envelope(result, out, spec.stem, spec.title, spec.notes, spec.overlay)
        maps[spec.stem] = result
    return EnvelopesResult(maps, time.perf_counter() - start)


def _write_summary(out: Path, chosen: list[EnvelopeSpec], result_all: EnvelopesResult) -> None:
    """``envelopes.md`` (a paragraph per map) and ``summary.json``; ``files`` records them."""
    summary_lines = ["# The guarantee against its limits: envelope maps", ""]
    for spec in chosen:
        d = result_all.maps[spec.stem].to_dict()
        summary_lines += [
            f"## {spec.title}",
            "",
            f"`{spec.stem}.png`: {d['cells_violated']} of {d['cells']} cells violated, worst "
            f"margin {d['worst_margin']:.4g}; details in `{spec.stem}.md`.",
            "",
        ]
    result_all.files.update(summary_md=str(out / "envelopes.md"), json=str(out / "summary.json"))
    files = result_all.files
    atomic_write_text(Path(files["summary_md"]), "\n".join(summary_lines))
    write_json(Path(files["json"]), result_all.to_dict())
