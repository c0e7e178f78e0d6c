"""Where the guarantee ends beyond the paper's ideal world: one envelope sweep per world knob.

Each map of :data:`ROBUSTNESS` sweeps one knob of :class:`~fovca_verify.world.World` (or the
bound of an adversarial signal of :mod:`fovca_verify.disturbance`) from its ideal value
outwards, for one property, on the pair space; where the ledger derives a tolerance for the
knob (:mod:`fovca_verify.symbolic.tolerances`) it is drawn on the map as a vertical line, its
value computed by the ledger's own function. :func:`reproduce_robustness` runs the maps with
:func:`~fovca_verify.studies.envelope_maps.reproduce_envelopes` (journalled, resumable) and
reads off, per knob and property, the last value from the ideal end with no violation found and
the first with one (:func:`knob_boundary`).

At each first violating value the cell's falsifier is run again (a cell is a pure function of
its job; the journal keeps no point) and its worst point is triaged
(:mod:`fovca_verify.findings.triage`, which models the world in its sampled-data tier and, for
the knobs defined in continuous time, in its continuous tier): the row's ``tier`` says in
which tier the boundary is real (:func:`tier_words`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..campaigns.runner import Pool
from ..controller import PaperLaw
from ..files import atomic_write_text
from ..findings.triage import triage
from ..params import Params
from ..search.evaluate import Evaluator
from ..symbolic.tolerances import bearing_tolerance, turn_rate_needed, wind_tolerance
from .envelope import EnvelopeResult, rerun_cell
from .envelope_maps import EnvelopeSpec, reproduce_envelopes
from .tables import write_json

TIER_NOTE = (
    "the tier of the first violation is its worst point's triage: real in sampled data (the "
    "world's commands at k dt, held) and/or continuous time (where the knob exists in "
    "continuous time), or as simulated only"
)


@dataclass(frozen=True)
class Tolerance:
    """A derived tolerance of the ledger, in the units of a knob's axis."""

    label: str
    """The ledger's name (``T-bearing``, ``T-wind``, ``T-umax``)."""
    value: Callable[[Params], float]
    """Its value at the parameters, in the axis's units."""
    meaning: str
    """What the ledger guarantees on which side of it."""


def wind_bound_tolerance(params: Params) -> float:
    """T-wind as a bound on each component of each aircraft's wind: ``2 m* / (2 sqrt 2)``.

    The signal of :class:`~fovca_verify.disturbance.Disturbance` keeps each horizontal
    component within ``+-b`` per aircraft, so two aircraft's winds differ by at most
    ``2 sqrt(2) b``; T-wind (``|Delta w| < 2 m*``) then holds for every such signal while
    ``b < 2 m* / (2 sqrt 2)``.
    """
    return wind_tolerance(params) / (2.0 * math.sqrt(2.0))


T_BEARING = Tolerance("T-bearing", bearing_tolerance,
                      "Prop. 1 holds for every bearing error up to it (rad)")  # fmt: skip
T_WIND = Tolerance("T-wind", wind_bound_tolerance,
                   "Prop. 1 holds for every wind signal with a bound below it "
                   "(|w_i - w_j| <= 2 sqrt(2) bound < 2 m*)")  # fmt: skip
T_UMAX = Tolerance("T-umax", turn_rate_needed,
                   "Prop. 2's turn of pi from R_a needs u_max at least this (rad/s)")  # fmt: skip


@dataclass(frozen=True)
class KnobSweep:
    """One knob swept for one property; ``worse`` says which way leaves the ideal world."""

    knob: str
    axis: str
    property_name: str
    worse: str = "up"
    """``up``: larger values are further from the ideal world; ``down``: smaller ones."""
    tolerance: Tolerance | None = None
    grid: int = 9
    note: str = ""

    @property
    def stem(self) -> str:
        return f"{self.knob}-{self.property_name}"

    def spec(self, params: Params) -> EnvelopeSpec:
        """The envelope map of this sweep, with the tolerance line drawn over it."""
        notes = [self.note] if self.note else []
        if self.tolerance is not None:
            t = self.tolerance
            notes.append(f"{t.label} = {t.value(params):.4g} (ledger): {t.meaning}.")
        notes.append("The tier of the first violation is in robustness.md (triage).")
        return EnvelopeSpec(self.stem, f"{self.knob}: {self.property_name} (pair space)",
                            self.axis, None, self.property_name, tuple(notes),
                            grid=(self.grid, 1), overlay=_line(self.tolerance, params))  # fmt: skip


def _line(tolerance: Tolerance | None, params: Params) -> Any:
    """An overlay drawing ``tolerance`` as a labelled vertical line (None: none)."""
    if tolerance is None:
        return None
    value = tolerance.value(params)

    def draw(ax: Any, result: EnvelopeResult) -> None:
        if math.isfinite(value) and result.x.low <= value <= result.x.high:
            ax.axvline(value, color="purple", ls="--", lw=1.5,
                       label=f"{tolerance.label} = {value:.4g} (ledger)")  # fmt: skip
            ax.legend(loc="best", fontsize=8)

    return draw


ROBUSTNESS: tuple[KnobSweep, ...] = (
    KnobSweep("bearing", "bearing=0:0.3", "blind-approach", tolerance=T_BEARING,
              note="Adversarial azimuth error per observer within +-bound, shaped by the "
                   "falsifier."),
    KnobSweep("bearing", "bearing=0:0.3", "separation", tolerance=T_BEARING,
              note="Adversarial azimuth error per observer within +-bound."),
    KnobSweep("wind", "wind=0:0.3", "blind-approach", tolerance=T_WIND,
              note="Adversarial horizontal wind per aircraft, each component within +-bound "
                   "(a differential wind: the falsifier shapes each aircraft's own)."),
    KnobSweep("wind", "wind=0:0.3", "separation", tolerance=T_WIND,
              note="Adversarial differential wind, each component within +-bound."),
    KnobSweep("u_max", "u_max=0.2:5", "turn-bound", worse="down", tolerance=T_UMAX),
    KnobSweep("u_max", "u_max=0.2:5", "separation", worse="down", tolerance=T_UMAX),
    KnobSweep("u_max", "u_max=0.2:5", "blind-approach", worse="down", tolerance=T_UMAX),
    KnobSweep("latency", "latency=0:0.5", "separation",
              note="Latency in whole steps of dt = 0.05 s."),
    KnobSweep("latency", "latency=0:0.5", "blind-approach"),
    KnobSweep("p_miss", "p_miss=0:0.9", "separation",
              note="Each (observer, target) pair is missed with this probability per step."),
    KnobSweep("p_miss", "p_miss=0:0.9", "blind-approach"),
    KnobSweep("detection_range", "detection_range=0.25:5", "separation", worse="down",
              note="A surface gap beyond which the other aircraft is not seen (R_s = 20)."),
    KnobSweep("detection_range", "detection_range=0.25:5", "blind-approach", worse="down"),
)  # fmt: skip


def knob_boundary(result: EnvelopeResult, worse: str = "up") -> dict[str, Any]:
    """From the ideal end of a 1D sweep: the last value with no violation and the first with one.

    Returns ``no_violation_up_to`` (None when the ideal end itself is violated),
    ``first_violation`` (None when none was found), the simulations spent on the clean cells
    (``clean_simulations``) and in all, and the worst margin at the first violation.
    """
    order = np.arange(len(result.xs)) if worse == "up" else np.arange(len(result.xs))[::-1]
    bad = result.violated[0]
    clean: float | None = None
    first: float | None = None
    spent = 0
    margin = None
    for k in order:
        if bad[k]:
            first, margin = float(result.xs[k]), float(result.margins[0, k])
            break
        clean = float(result.xs[k])
        spent += int(result.simulations[0, k])
    return {
        "worse": worse,
        "no_violation_up_to": clean,
        "clean_simulations": spent,
        "first_violation": first,
        "margin_at_first_violation": None if margin is None or math.isnan(margin) else margin,
        "tier": None if first is None else "simulated",
        "simulations": int(result.simulations.sum()),
    }


@dataclass
class RobustnessResult:
    """Per sweep (by stem): its map and its boundary; the files written."""

    maps: dict[str, EnvelopeResult]
    rows: list[dict[str, Any]]
    seconds: float
    files: dict[str, str] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "schema": "fovca-verify/robustness",
            "version": 1,
            "knobs": self.rows,
            "tier_note": TIER_NOTE,
            "seconds": self.seconds,
            "files": dict(self.files),
        }


def reproduce_robustness(
    out: Path,
    grid: int | None = None,
    budget_per_cell: int = 200,
    seed: int = 0,
    params: Params = Params(),
    control_points: int = 2,
    only: Sequence[str] | None = None,
    show_progress: bool = True,
    pool: Pool | None = None,
    resume: bool = False,
    sweeps: Sequence[KnobSweep] = ROBUSTNESS,
) -> RobustnessResult:
    """Run the robustness sweeps into ``out``: a map per knob and property, a table, a JSON.

    ``grid`` overrides each sweep's number of values; ``only`` picks sweeps by knob name or
    stem; the cells are journalled per map (``<stem>.cells.json``) and ``resume`` takes them.
    Writes ``<stem>.{png,csv,md,json}`` per map, ``robustness.md`` and ``robustness.json``.
    """
    start = time.perf_counter()
    chosen = [s for s in sweeps if only is None or s.knob in only or s.stem in only]
    specs = [s.spec(params) for s in chosen]
    maps = reproduce_envelopes(
        out, grid=None if grid is None else (grid, 1), budget_per_cell=budget_per_cell,
        seed=seed, params=params, show_progress=show_progress, pool=pool, resume=resume,
        specs=specs, summary=False, control_points=control_points,
    ).maps  # fmt: skip
    rows = []
    for sweep in chosen:
        result = maps[sweep.stem]
        t = sweep.tolerance
        rows.append({
            "knob": sweep.knob, "property": sweep.property_name, "stem": sweep.stem,
            "low": result.x.low, "high": result.x.high, "values": len(result.xs),
            "budget_per_cell": result.budget_per_cell,
            "tolerance": None if t is None else {"name": t.label, "value": t.value(params),
                                                 "meaning": t.meaning},
            **knob_boundary(result, sweep.worse),
        })  # fmt: skip
        if rows[-1]["first_violation"] is not None:
            rows[-1].update(boundary_tier(result, rows[-1]["first_violation"], params))
        rows[-1]["found"] = finding_text(rows[-1])  # the words, for reports that read the JSON
    files = {"md": str(out / "robustness.md"), "json": str(out / "robustness.json")}
    r = RobustnessResult(maps, rows, time.perf_counter() - start, files)
    atomic_write_text(Path(files["md"]), robustness_markdown(r, control_points))
    write_json(Path(files["json"]), r.to_dict())
    return r


def tier_words(real_in: Sequence[str]) -> str:
    """A triage's ``real_in`` as the row's tier: ``real: sampled data``, ``real: continuous``,
    both, or ``as simulated only``."""
    real = [w for t, w in (("sampled_data", "sampled data"), ("continuous", "continuous"))
            if t in real_in]  # fmt: skip
    return "real: " + " and ".join(real) if real else "as simulated only"


def boundary_tier(result: EnvelopeResult, value: float, params: Params) -> dict[str, Any]:
    """The tier of a sweep's first violation at ``value``: the cell run again, its worst point
    triaged (the map's cells ran the paper's law on the default space options)."""
    k = int(np.flatnonzero(result.xs == value)[0])
    cell, outcome = rerun_cell(result, k, base=params)
    recorded = float(result.margins[0, k])
    if outcome.best_x is None:
        return {"tier": "as simulated only", "triage": None}
    scenario = Evaluator(cell, PaperLaw(), result.property_name).evaluate(outcome.best_x).scenario
    record = triage(scenario, PaperLaw(), result.property_name)
    return {
        "tier": tier_words(record["real_in"]),
        "worst_point": [float(v) for v in outcome.best_x],
        "triage": {
            "verdict": record["verdict"],
            "real_in": record["real_in"],
            "rerun_margin": float(outcome.best_margin),
            "rerun_matches_cell": math.isclose(outcome.best_margin, recorded, abs_tol=1e-12)
            or (math.isnan(outcome.best_margin) and math.isnan(recorded)),
            "tiers": {name: {"status": t["status"], "margin": t["margin"],
                             **({"reason": t["reason"]} if "reason" in t else {})}
                      for name, t in record["tiers"].items()},
        },
    }  # fmt: skip


def finding_text(row: dict[str, Any]) -> str:
    """What a row shows, claiming no more: "no violation in N simulations up to X" and/or
    "violation at X"."""
    toward = "up to" if row["worse"] == "up" else "down to"
    parts = []
    if row["no_violation_up_to"] is not None:
        parts.append(f"no violation in {row['clean_simulations']} simulations {toward} "
                     f"{row['no_violation_up_to']:.4g}")  # fmt: skip
    if row["first_violation"] is not None:
        parts.append(f"violation at {row['first_violation']:.4g} ({row['tier']})")
    return "; ".join(parts)


def robustness_table(rows: Sequence[dict[str, Any]]) -> list[str]:
    """The markdown table: per knob and property, what was found and the derived tolerance."""
    lines = ["| knob | property | found | derived tolerance |", "|---|---|---|---|"]
    for row in rows:
        t = row["tolerance"]
        tol = "—" if t is None else f"{t['name']} = {t['value']:.4g}"
        lines.append(f"| {row['knob']} | {row['property']} | {row['found']} | {tol} |")
    return lines


def robustness_markdown(result: RobustnessResult, control_points: int) -> str:
    """``robustness.md``: the table, the setting and what a violation here means."""
    budget = result.rows[0]["budget_per_cell"] if result.rows else 0
    lines = [
        "# Where the guarantee ends: one sweep per world knob",
        "",
        f"Pair space, cem, {budget} simulations per cell, {control_points} control points per "
        f"adversarial signal, {result.seconds:.1f} s. A value with no violation is what the "
        "search did not find, not a proof; the derived tolerances are the ledger's proofs.",
        f"Tier: {TIER_NOTE}.",
        "",
        *robustness_table(result.rows),
        "",
    ]
    return "\n".join(lines)
