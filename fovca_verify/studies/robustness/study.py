"""Where the guarantee ends beyond the paper's ideal world: one verdict per knob and property.

Each row of :data:`ROBUSTNESS` is a knob of :class:`~fovca_verify.model.world.World` (or the bound
of an adversarial signal of :mod:`fovca_verify.model.disturbance`) against one property on the pair
space, and its verdict claims exactly its evidence (docs/model.md, "Where the guarantee ends,
measured"):

* ``vacuous`` — the property cannot depend on the knob, for a derived reason, and no
  simulation is spent: ``blind-approach`` reads the *true* bearings and velocities, and on the
  mutually blind set the range rate is at least ``2 v_minus m*/v > 0`` whatever the commands
  within eqs. 2 and 12 (Prop. 1's kinematic bound, ``P1``); bearing error, latency, missed
  detections and detection range change only what the law perceives, and ``u_max`` only ``u``,
  which the range rate does not contain (:func:`vacuous_reason`).
* ``start-set`` — the start states violate the property at ``t = 0`` for these values:
  ``turn-bound`` under ``u_max`` below ``2 pi v_max / g`` (``g`` the space's smallest gap, at
  full weight), and ``sensed-blind-approach`` under ``detection_range`` below the space's
  largest gap (nothing detected there), computed from the space and checked on a start state
  (:func:`start_set`). Above it the boundary search runs as for any row.
* ``sensed-blind-approach`` (the perceived blind set, what ``T-bearing`` bounds) is searched
  under every perception knob: bearing error, latency, misses and detection range reach it.
* ``tight`` — the ledger derives the boundary exactly: the wind per component for
  ``blind-approach`` (``T-wind-tight``: certified just below ``b*``, a witness just beyond
  it, written as a counterexample file). The searched boundary is reported beside it; no
  value above ``b*`` is claimed clean.
* ``boundary`` — the boundary search (:mod:`.boundary`) found a first violation, with its
  witness file and triage, and a last value clean in N simulations.
* ``no violation found`` — the search found none, in N simulations at the harshest value.

With a user's requirement (an STL spec or a Python requirement), the rows are
:func:`requirement_rows`: one per knob, on the range of the knob's ``separation`` row, every
row searched (nothing is derived for a user's requirement: no ``vacuous``, ``start-set`` or
``tight`` verdict and no ledger tolerance); its violations are not triaged here (``fovca
fuzz --spec`` triages them) and its witness keeps the whole run (a requirement's margin has no worst
moment).

Rows are independent (each a pure function of its settings), so on a parallel pool they run
side by side; every finished row is journalled (``robustness.rows.json``) and ``resume``
takes the finished ones.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ...campaigns.checkpoint import RESUME, CampaignDirError
from ...campaigns.runner import Pool
from ...engines.kernel import KERNEL_PROPERTIES, simulate_batch
from ...files import JSONObject, atomic_write_text, load_json_file, make_dir
from ...findings.counterexample import Counterexample, replay_command
from ...findings.fingerprint import fingerprint as finding_fingerprint
from ...findings.triage import triage
from ...model.law import PaperLaw
from ...model.loading import controller_spec
from ...model.params import Params
from ...model.world import IDEAL
from ...requirements.property import RequirementProperty
from ...symbolic.obligation import Status
from ...symbolic.prop1 import infimum_per_speed
from ...symbolic.tolerances import (
    bearing_tolerance,
    turn_rate_needed,
    wind_component_instance,
    wind_tolerance,
    wind_witness,
)
from ..envelope.study import cell_space
from ..tables import write_json
from .boundary import (
    BoundaryResult,
    BoundarySearch,
    run_boundary,
    strongest_tier,
    tier_words,
)
from .record import RobustnessRow
from .render import robustness_markdown, write_row_plot

__all__ = [
    "JOURNAL",
    "JOURNAL_SCHEMA",
    "PERCEIVED_OR_TURN",
    "ROBUSTNESS",
    "T_BEARING",
    "T_UMAX",
    "T_WIND",
    "VERDICTS",
    "KnobRow",
    "RobustnessResult",
    "RowJob",
    "Tolerance",
    "finding_text",
    "reproduce_robustness",
    "requirement_rows",
    "run_row",
    "start_set",
    "tier_words",
    "vacuous_reason",
    "wind_bound_tolerance",
    "with_row",
]

VERDICTS = ("boundary", "tight", "vacuous", "start-set", "no violation found")
JOURNAL = "robustness.rows.json"
JOURNAL_SCHEMA = "fovca-verify/robustness-rows"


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

    The signal of :class:`~fovca_verify.model.disturbance.Disturbance` keeps each horizontal
    component within ``+-b`` per aircraft, so two aircraft's winds differ by at most
    ``2 sqrt(2) b``; T-wind (``|Delta w| < 2 m*``) then holds for every such signal while
    ``b < 2 m* / (2 sqrt 2)``. Sufficient, not tight: ``T-wind-tight`` is the exact bound.
    """
    return wind_tolerance(params) / (2.0 * math.sqrt(2.0))


T_BEARING = Tolerance("T-bearing", bearing_tolerance,
                      "sensed-blind-approach (Prop. 1 on the perceived blind set) holds for "
                      "every bearing error up to it (rad); sufficient, not shown "
                      "tight")  # fmt: skip
T_WIND = Tolerance(
    "T-wind",
    wind_bound_tolerance,
    "sufficient for Prop. 1 (|w_i - w_j| <= 2 sqrt(2) bound < 2 m*), not tight",
)
T_UMAX = Tolerance("T-umax", turn_rate_needed,
                   "Prop. 2's turn of pi from R_a needs u_max at least this (rad/s)")  # fmt: skip


@dataclass(frozen=True)
class KnobRow:
    """One knob against one property; ``worse`` says which way leaves the ideal world."""

    knob: str
    property_name: str
    low: float
    high: float
    worse: str = "up"
    tolerance: Tolerance | None = None
    note: str = ""

    @property
    def stem(self) -> str:
        return f"{self.knob}-{self.property_name}"


ROBUSTNESS: tuple[KnobRow, ...] = (
    KnobRow("bearing", "blind-approach", 0.0, 3.0, tolerance=T_BEARING),
    KnobRow("bearing", "separation", 0.0, 0.3, tolerance=T_BEARING,
            note="Adversarial azimuth error per observer within +-bound (rad)."),
    KnobRow("bearing", "sensed-blind-approach", 0.0, 3.0, tolerance=T_BEARING),
    KnobRow("wind", "blind-approach", 0.0, 0.3, tolerance=T_WIND,
            note="Adversarial horizontal wind per aircraft, each component within +-bound."),
    KnobRow("wind", "separation", 0.0, 0.3, tolerance=T_WIND),
    KnobRow("u_max", "turn-bound", 0.2, 5.0, "down", T_UMAX),
    KnobRow("u_max", "separation", 0.2, 5.0, "down", T_UMAX),
    KnobRow("u_max", "blind-approach", 0.2, 5.0, "down", T_UMAX),
    KnobRow("latency", "separation", 0.0, 0.5, note="Latency in whole steps of dt = 0.05 s."),
    KnobRow("latency", "blind-approach", 0.0, 0.5),
    KnobRow("latency", "sensed-blind-approach", 0.0, 0.5),
    KnobRow("p_miss", "separation", 0.0, 0.9,
            note="Each (observer, target) pair is missed with this probability per step."),
    KnobRow("p_miss", "blind-approach", 0.0, 0.9),
    KnobRow("p_miss", "sensed-blind-approach", 0.0, 0.9),
    KnobRow("detection_range", "separation", 0.25, 5.0, "down",
            note="A surface gap beyond which the other aircraft is not seen (R_s = 20)."),
    KnobRow("detection_range", "blind-approach", 0.25, 5.0, "down"),
    KnobRow("detection_range", "sensed-blind-approach", 0.25, 25.0, "down"),
)  # fmt: skip


def requirement_rows(requirement: RequirementProperty) -> tuple[KnobRow, ...]:
    """The rows of a user's ``requirement``: one per knob of :data:`ROBUSTNESS`, on the range
    and side of that knob's ``separation`` row, with no ledger tolerance (the ledger's are
    about the built-in properties)."""
    return tuple(replace(r, property_name=requirement.name, tolerance=None)
                 for r in ROBUSTNESS if r.property_name == "separation")  # fmt: skip


PERCEIVED_OR_TURN = ("bearing", "u_max", "latency", "p_miss", "detection_range")
"""Knobs that change only what the law perceives, or the turn rate ``u``."""


def vacuous_reason(row: KnobRow, params: Params) -> str | None:
    """Why ``row``'s property cannot depend on its knob (None: it can, or no derivation).

    ``blind-approach`` under a knob of :data:`PERCEIVED_OR_TURN`, while Prop. 1's kinematic
    bound is positive (``m* > 0``, certified as ``P1``): the range rate on the true mutually
    blind set is at least ``2 v_minus m*/v`` for any ``v`` in ``[v_minus, v_plus]`` and
    ``|l| <= l_sat(v)`` (eqs. 2, 12), which the paper's law keeps whatever it perceives.
    """
    if row.property_name != "blind-approach" or row.knob not in PERCEIVED_OR_TURN:
        return None
    per_speed = infimum_per_speed(params, 2)
    if not per_speed > 0.0:
        return None
    reaches = (
        "u only, which the range rate does not contain"
        if row.knob == "u_max"
        else ("only what the law perceives; the property reads the true bearings and velocities")
    )
    return (f"Prop. 1's kinematic bound (P1): on the true mutually blind set the range rate is "
            f">= 2 v_minus m*/v = {2 * params.v_minus * per_speed:.4g} > 0 for any commands "
            f"within eqs. 2 and 12, which the law keeps; {row.knob} changes {reaches}")  # fmt: skip


def start_set(row: KnobRow, params: Params) -> JSONObject | None:
    """The value below which the start set violates ``row``'s property at ``t = 0``, or None.

    * ``turn-bound`` under ``u_max`` (:func:`_turn_start_set`);
    * ``sensed-blind-approach`` under ``detection_range``: below the pair space's largest gap
      ``G`` a head-on pair at ``G`` detects nothing, so each perceives the other outside its
      field of view while closing at ``2 v_plus`` from ``t = 0``. Checked on that start state
      with ``detection_range`` 0.1% below (violated at ``t = 0``) and above (not at ``t = 0``).
    """
    if (row.knob, row.property_name) == ("u_max", "turn-bound"):
        return _turn_start_set(params)
    if (row.knob, row.property_name) != ("detection_range", "sensed-blind-approach"):
        return None
    gap = float(cell_space("pair", params, {}, {}).max_gap)  # type: ignore[attr-defined]
    world = {"detection_range": gap * 0.999}
    below = _at_start(params, gap, "sensed-blind-approach", world)
    above = _at_start(params, gap, "sensed-blind-approach", {"detection_range": gap * 1.001})
    if not (below[0] < -1e-9 and below[1] == 0.0 and (above[0] >= -1e-9 or above[1] > 0.0)):
        return None
    return {"value": gap, "largest_gap": gap, "margin_below_at_t0": below[0],
            "reason": f"the pair space's largest gap {gap:g}: below it a head-on pair there "
                      "detects nothing, so each perceives the other outside its field of view "
                      "while the range closes at t = 0"}  # fmt: skip


def _turn_start_set(params: Params) -> JSONObject | None:
    """``turn-bound`` under ``u_max``: below ``2 pi v_max / g`` the start set violates it.

    ``g`` is the pair space's smallest gap; at full weight (``g <= R_a``, j ahead) eq. 21 asks
    ``u <= -2 pi v_max / g`` at ``t = 0``, which ``|u| <= u_max`` cannot give below that
    value. Checked on a head-on start state at gap ``g`` with ``u_max`` 0.1% below (violated
    at ``t = 0``) and above (not at ``t = 0``). None when the check fails.
    """
    gap = float(cell_space("pair", params, {}, {}).min_gap)  # type: ignore[attr-defined]
    if not 0.0 < gap <= params.R_a:
        return None
    value = 2.0 * math.pi * params.v_max / gap
    below, above = (_at_start(params, gap, "turn-bound", {"u_max": value * f})
                    for f in (0.999, 1.001))  # fmt: skip
    if not (below[0] < -1e-9 and below[1] == 0.0 and (above[0] >= -1e-9 or above[1] > 0.0)):
        return None
    return {"value": value, "smallest_gap": gap, "margin_below_at_t0": below[0],
            "reason": f"the pair space's smallest gap {gap:g} at full weight needs u <= "
                      f"-2 pi v_max / {gap:g} at t = 0 (eq. 21): no u_max below "
                      f"{value:.4g} gives it"}  # fmt: skip


def _at_start(
    params: Params, gap: float, name: str, knobs: dict[str, float]
) -> tuple[float, float]:
    """``name``'s margin and its time on a head-on pair at ``gap`` in a world of ``knobs``,
    one step."""
    d = 2.0 * params.r + gap
    q = np.array([[[0.0, 0.0, 0.0], [d, 0.0, 0.0]]])
    dest = np.array([[[200.0, 0.0, 0.0], [d - 200.0, 0.0, 0.0]]])
    result = simulate_batch(q, np.array([[0.0, math.pi]]), dest, 1, params,
                            world=IDEAL.replace(**knobs))  # fmt: skip
    return float(result.margin(name)[0]), float(result.times[0, KERNEL_PROPERTIES.index(name)])


@dataclass(frozen=True)
class RowJob:
    """A row and the search settings: a pure function of these (picklable)."""

    row: KnobRow
    params: Params
    budget: int
    probes: int
    seed: int
    control_points: int
    triage_k: int
    requirement: RequirementProperty | None = None
    """The user's requirement the row searches (its ``property_name`` is then its kind)."""


def _search_of(job: RowJob, low: float | None = None) -> BoundarySearch:
    r = job.row
    prop = r.property_name if job.requirement is None else job.requirement
    return BoundarySearch(r.stem, r.knob, prop, r.low if low is None else low, r.high,
                          r.worse, job.budget, job.probes, job.seed, "cem", job.control_points,
                          job.params, job.triage_k)  # fmt: skip


def run_row(job: RowJob) -> tuple[JSONObject, dict[str, Counterexample]]:
    """One row's verdict and evidence, and the witnesses to write (by file suffix)."""
    row, params = job.row, job.params
    out: JSONObject = {
        "knob": row.knob, "property": row.property_name, "stem": row.stem, "low": row.low,
        "high": row.high, "worse": row.worse, "verdict": "no violation found",
        "last_clean": None, "first_violation": None, "simulations": 0, "tier": None,
        "triaged": 0, "witness": None, "reason": None, "derived": None, "start_set": None,
        "search": None,
        "tolerance": None if row.tolerance is None else {
            "name": row.tolerance.label, "value": row.tolerance.value(params),
            "meaning": row.tolerance.meaning},
    }  # fmt: skip
    witnesses: dict[str, Counterexample] = {}
    reason = vacuous_reason(row, params)
    if reason is not None:
        out.update(verdict="vacuous", reason=reason)
        return out, witnesses
    start = start_set(row, params)
    search = _search_of(job, None if start is None else start["value"])
    result = run_boundary(search)
    out.update(_searched(result))
    if result.witness is not None:
        witnesses["witness"] = result.witness
    if start is not None:
        out.update(verdict="start-set", start_set=start, reason=start["reason"])
    if (row.knob, row.property_name) == ("wind", "blind-approach"):
        derived = wind_component_instance(params)
        if derived.status is Status.CERTIFIED:
            d = derived.details
            scenario = wind_witness(params, d["witness_at"])
            record = triage(scenario, PaperLaw(), row.property_name).to_dict()
            witnesses["derived-witness"] = _derived_counterexample(scenario, record, d)
            searched_clean = out["last_clean"]
            out.update(
                verdict="tight", last_clean=d["certified_at"], first_violation=d["witness_at"],
                tier=strongest_tier([tier_words(record["real_in"]),
                                     *([out["tier"]] if out["tier"] else [])]),
                reason="T-wind-tight (ledger): " + derived.summary,
                derived={"name": "T-wind-tight", "value": d["wind_component_bound"],
                         "certified_at": d["certified_at"], "witness_at": d["witness_at"],
                         "witness_margin": d["witness_margin"]},
            )  # fmt: skip
            out["search"]["clean_beyond_derived"] = [
                p["value"]
                for p in out["search"]["probes"]
                if not p["violated"] and p["value"] > d["wind_component_bound"]
            ]
            out["search"]["searched_last_clean"] = searched_clean
    return out, witnesses


def _searched(result: BoundaryResult) -> JSONObject:
    """A row's fields from its boundary search."""
    found = result.first_violation is not None
    return {
        "verdict": "boundary" if found else "no violation found",
        "last_clean": result.last_clean, "first_violation": result.first_violation,
        "simulations": result.simulations, "tier": result.tier,
        "triaged": len(result.triaged), "search": result.to_dict(),
    }  # fmt: skip


def _derived_counterexample(
    scenario: Any, record: JSONObject, derived: JSONObject
) -> Counterexample:
    from ...search.evaluate import scenario_margins

    margin = scenario_margins(scenario, PaperLaw())["blind-approach"]
    spec = controller_spec(PaperLaw())
    return Counterexample(
        property_name="blind-approach", margin=margin.value, scenario=scenario, controller=spec,
        worst_time=margin.time, worst_where=margin.where, triage=record,
        fingerprint=finding_fingerprint(spec),
        search={"method": "derived", "obligation": "T-wind-tight",
                "wind_bound": derived["witness_at"]},
    )  # fmt: skip


def _row_job(job: RowJob) -> tuple[JSONObject, dict[str, Counterexample]]:
    return run_row(job)


@dataclass(frozen=True)
class RobustnessResult:
    """The rows (in :data:`ROBUSTNESS` order), the seconds spent, the files written."""

    rows: tuple[RobustnessRow, ...]
    seconds: float
    settings: JSONObject
    files: dict[str, str] = field(default_factory=dict)

    def to_dict(self) -> JSONObject:
        """The JSON form, ``robustness.json`` (key order fixed)."""
        return {"schema": "fovca-verify/robustness", "version": 2,
                "rows": [row.to_dict() for row in self.rows], "settings": self.settings,
                "seconds": self.seconds, "files": dict(self.files)}  # fmt: skip


def _journal(out: Path, config: JSONObject, resume: bool) -> dict[str, JSONObject]:
    """The finished rows of ``out``'s journal when resuming (same config), else none; a fresh
    run into a folder with an unfinished journal is refused."""
    path = out / JOURNAL
    if not path.exists():
        if resume:
            raise CampaignDirError(RESUME, f" {out}: no {JOURNAL} there to resume")
        return {}
    data = load_json_file(path, "robustness journal", CampaignDirError, lambda d: d)
    if not isinstance(data, dict) or data.get("schema") != JOURNAL_SCHEMA:
        raise CampaignDirError(f"{path}: not a robustness journal")
    if not resume:
        if not data.get("complete"):
            raise CampaignDirError(f"{path}: an unfinished run is there; continue it with ",
                                   RESUME, f" {out}")  # fmt: skip
        return {}
    if data.get("config") != config:
        raise CampaignDirError(RESUME, f" {out}: {JOURNAL} was written with other settings")
    return dict(data.get("rows") or {})


def reproduce_robustness(
    out: Path,
    budget_per_probe: int = 2000,
    probes: int = 6,
    seed: int = 0,
    params: Params = Params(),
    control_points: int = 2,
    only: Sequence[str] | None = None,
    pool: Pool | None = None,
    resume: bool = False,
    rows: Sequence[KnobRow] | None = None,
    triage_k: int = 2,
    requirement: RequirementProperty | None = None,
) -> RobustnessResult:
    """Run the rows into ``out``: per row its verdict, witness files and a plot; the table.

    ``only`` picks rows by knob name or stem from ``rows`` (default :data:`ROBUSTNESS`, or with
    a user's ``requirement`` :func:`requirement_rows`, every row then searching it); the
    settings record the requirement's text and ``sha256`` (another's journal does not resume).
    Writes ``<stem>.png`` per searched row, ``<stem>.witness.json`` (and
    ``<stem>.derived-witness.json``) per witness,
    ``robustness.md``, ``robustness.json`` and the journal ``robustness.rows.json``.
    """
    start = time.perf_counter()
    out = make_dir(Path(out))
    if rows is None:
        rows = ROBUSTNESS if requirement is None else requirement_rows(requirement)
    chosen = [r for r in rows if only is None or r.knob in only or r.stem in only]
    own = {} if requirement is None else {"requirement": requirement.record()}
    settings = {"budget_per_probe": budget_per_probe, "probes": probes, "seed": seed,
                "control_points": control_points, "triage_k": triage_k, "method": "cem",
                "space": "pair", "params": params.to_dict(), **own}  # fmt: skip
    config = {**settings, "rows": [r.stem for r in chosen]}
    done = _journal(out, config, resume)
    journal: JSONObject = {"schema": JOURNAL_SCHEMA, "config": config, "complete": False,
                               "rows": dict(done)}  # fmt: skip
    write_json(out / JOURNAL, journal)
    jobs = [RowJob(r, params, budget_per_probe, probes, seed, control_points, triage_k,
                   requirement) for r in chosen if r.stem not in done]  # fmt: skip
    results = iter((pool or Pool()).map(_row_job, ((job,) for job in jobs)))
    finished: list[RobustnessRow] = []
    for r in chosen:
        if r.stem in done:
            finished.append(RobustnessRow.from_dict(done[r.stem]))
            continue
        row, witnesses = next(results)
        for suffix, cx in witnesses.items():
            path = out / f"{r.stem}.{suffix}.json"
            cx.save(path, plot=False)
            row[suffix] = {
                "file": str(path),
                "replay": replay_command(path, None, cx.requirement),
                "margin": cx.margin if math.isfinite(cx.margin) else None,
            }
        if row["verdict"] == "tight":  # its first violation is the derived witness's
            row["searched-witness"], row["witness"] = row["witness"], row["derived-witness"]
        if row["search"] is not None:
            row["plot"] = str(write_row_plot(out / f"{r.stem}.png", row))
        row["found"] = finding_text(row)
        finished.append(RobustnessRow.from_dict(row))
        journal["rows"][r.stem] = row
        write_json(out / JOURNAL, journal)
    journal["complete"] = True
    write_json(out / JOURNAL, journal)
    files = {"md": str(out / "robustness.md"), "json": str(out / "robustness.json")}
    result = RobustnessResult(tuple(finished), time.perf_counter() - start, settings, files)
    atomic_write_text(out / "robustness.md", robustness_markdown(result.to_dict()))
    write_json(out / "robustness.json", result.to_dict())
    return result


def finding_text(row: JSONObject) -> str:
    """What a row shows, claiming no more than its verdict's evidence."""
    verdict = row["verdict"]
    if verdict == "vacuous":
        return "vacuous: " + str(row["reason"])
    toward = "up to" if row["worse"] == "up" else "down to"
    parts = []
    if verdict == "tight":
        d = row["derived"]
        parts.append(f"tight at {d['value']:.4g} ({d['name']}: certified at "
                     f"{d['certified_at']:.4g}, witness at {d['witness_at']:.4g})")  # fmt: skip
        s = row["search"]
        if s["first_violation"] is not None:
            parts.append(f"searched: first violation at {s['first_violation']:.4g}")
    elif verdict == "start-set":
        parts.append(f"start-set below {row['start_set']['value']:.4g} ({row['reason']})")
    if verdict in ("boundary", "start-set", "no violation found"):
        s = row["search"]
        if s["last_clean"] is not None:
            parts.append(f"no violation found in {s['clean_simulations']} simulations at "
                         f"{s['last_clean']:.4g}")  # fmt: skip
        if s["first_violation"] is not None:
            parts.append(f"first violation at {s['first_violation']:.4g}")
        if s["first_violation"] is None and s["last_clean"] is not None:
            parts.append(f"(the harshest value, {toward} which the search looked)")
    if row["tier"] is not None:
        parts.append(f"tier {row['tier']} ({row['triaged']} triaged)" if verdict != "tight"
                     else f"tier {row['tier']}")  # fmt: skip
    return "; ".join(parts)


def with_row(rows: Sequence[KnobRow], stem: str, **changes: Any) -> tuple[KnobRow, ...]:
    """``rows`` with the row ``stem`` changed (for tests and studies of one row)."""
    return tuple(replace(r, **changes) if r.stem == stem else r for r in rows)
