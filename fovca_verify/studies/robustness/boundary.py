"""A boundary search on one knob: bisection, each probe a full falsifier run, warm-started.

Where a property starts to fail along a knob (S-TaLiRo's and Breach's parameter mining), as
far as a search can tell: the harsh end of the knob's range is probed first, then the ideal
end, then the bracket ``[last clean, first violation]`` is halved ``probes`` times. Every
probe is one falsifier run of ``budget`` simulations on the pair space with the knob at the
probe's value (:func:`~fovca_verify.studies.envelope.study.cell_space`), preceded by the
*witnesses* found so far: a point that violated at a harsher value is re-evaluated first at
this one (in the unit cube a signal's shape is kept and its amplitude follows the bound, so a
witness found at bound ``B`` is its own shrunk signal at every smaller bound). A witness that
still violates makes the probe violated without a search; the simulations it cost count.

A probe's falsifier seed is a pure function of ``(seed, stem, probe index)``, and the probes
follow one another deterministically, so a search is a pure function of its
:class:`BoundarySearch`: the same on any executor, and a finished one is taken whole from a
journal when a job resumes (:mod:`.robustness`).

At the first violation up to ``triage_k`` of the violating points (the worst first) are
triaged (:mod:`fovca_verify.findings.triage`); the row's tier is the strongest among them,
and the worst one is kept as a replayable counterexample.

The property may be a user's requirement (an STL spec or a Python requirement,
:class:`~fovca_verify.requirements.property.RequirementProperty`): the probes search on its
margin alike. This study does not triage a requirement's violations (the row has no tier;
``fovca fuzz --spec`` does), and its margin has no worst moment, so the witness keeps
the whole run (not cut after a worst moment) and records the spec's text and ``sha256``.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass, field, replace

import numpy as np

from ...campaigns.fuzz import truncated
from ...files import JSONObject
from ...findings.counterexample import Counterexample
from ...findings.fingerprint import fingerprint as finding_fingerprint
from ...findings.triage import triage
from ...model.law import PaperLaw
from ...model.loading import controller_spec
from ...model.params import Params
from ...requirements.property import RequirementProperty
from ...search.evaluate import Evaluator, ranked, scenario_margins
from ..envelope.study import cell_space, search_cell

__all__ = [
    "TIER_ORDER",
    "BoundaryResult",
    "BoundarySearch",
    "Probe",
    "run_boundary",
    "strongest_tier",
    "tier_words",
    "with_range",
]

TIER_ORDER = ("as simulated only", "real: sampled data", "real: continuous",
              "real: sampled data and continuous")  # fmt: skip
"""Tiers from weakest to strongest (:func:`tier_words`)."""


def tier_words(real_in: list[str] | tuple[str, ...]) -> str:
    """A triage's ``real_in`` as the row's tier: ``real: sampled data``, ``real: continuous``,
    both, or ``as simulated only``."""
    real = [w for t, w in (("sampled_data", "sampled data"), ("continuous", "continuous"))
            if t in real_in]  # fmt: skip
    return "real: " + " and ".join(real) if real else "as simulated only"


def strongest_tier(tiers: list[str]) -> str | None:
    """The strongest of ``tiers`` by :data:`TIER_ORDER` (None for none)."""
    return max(tiers, key=TIER_ORDER.index) if tiers else None


@dataclass(frozen=True)
class BoundarySearch:
    """One knob, one property: the range, which end is harsh, the budgets and the seed."""

    stem: str
    knob: str
    property_name: str | RequirementProperty
    """A built-in property's name or a user's requirement."""
    low: float
    high: float
    worse: str = "up"
    """``up``: larger values are harsher (further from the ideal world); ``down``: smaller."""
    budget: int = 2000
    """Simulations of each probe's falsifier run."""
    probes: int = 6
    """Bisection steps after the two ends."""
    seed: int = 0
    method: str = "cem"
    control_points: int = 2
    params: Params = field(default_factory=Params)
    triage_k: int = 3
    """Violating points triaged at the first violation (the worst first)."""
    witnesses: int = 8
    """Violating points carried to the next probes (the worst first)."""

    @property
    def harsh(self) -> float:
        return self.high if self.worse == "up" else self.low

    @property
    def ideal(self) -> float:
        return self.low if self.worse == "up" else self.high

    def probe_seed(self, index: int) -> int:
        """The falsifier seed of probe ``index``: a pure function of (seed, stem, index)."""
        key = [int(self.seed), zlib.crc32(self.stem.encode()), int(index)]
        return int(np.random.SeedSequence(key).generate_state(1)[0])

    def evaluator(self, value: float) -> Evaluator:
        """The property's evaluator on the pair space with the knob at ``value``."""
        space = cell_space("pair", self.params, {self.knob: float(value)}, {},
                            self.control_points)  # fmt: skip
        return Evaluator(space, PaperLaw(), self.property_name)

    @property
    def requirement(self) -> RequirementProperty | None:
        """The user's requirement searched (None: a built-in property)."""
        prop = self.property_name
        return prop if isinstance(prop, RequirementProperty) else None

    @property
    def kind(self) -> str:
        """The property as files name it: a built-in's name, ``spec`` or ``requirement``."""
        prop = self.property_name
        return prop.name if isinstance(prop, RequirementProperty) else prop

    def config(self) -> JSONObject:
        """What decides the search (a journal's key)."""
        own = {} if self.requirement is None else {"requirement": self.requirement.record()}
        return {"stem": self.stem, "knob": self.knob, "property": self.kind, **own,
                "low": self.low, "high": self.high, "worse": self.worse, "budget": self.budget,
                "probes": self.probes, "seed": self.seed, "method": self.method,
                "control_points": self.control_points, "params": self.params.to_dict(),
                "triage_k": self.triage_k, "witnesses": self.witnesses}  # fmt: skip


@dataclass(frozen=True)
class Probe:
    """One value of the knob: its worst margin, whether violated, what it cost, how found."""

    value: float
    margin: float
    violated: bool
    simulations: int
    by: str
    """``witness`` (a point from a harsher value re-evaluated) or ``search``."""

    def to_dict(self) -> JSONObject:
        return {
            "value": self.value,
            "margin": self.margin if math.isfinite(self.margin) else None,
            "violated": self.violated,
            "simulations": self.simulations,
            "by": self.by,
        }


@dataclass
class BoundaryResult:
    """The probes in the order run, the bracket, the triage and the witness of a search."""

    search: BoundarySearch
    probes: list[Probe]
    last_clean: float | None
    first_violation: float | None
    triaged: list[JSONObject] = field(default_factory=list)
    witness: Counterexample | None = None

    @property
    def simulations(self) -> int:
        return sum(p.simulations for p in self.probes)

    @property
    def clean_simulations(self) -> int:
        """Simulations of the probe at ``last_clean``."""
        return sum(p.simulations for p in self.probes if p.value == self.last_clean)

    @property
    def tier(self) -> str | None:
        return strongest_tier([t["tier"] for t in self.triaged])

    def to_dict(self) -> JSONObject:
        return {
            "last_clean": self.last_clean, "first_violation": self.first_violation,
            "simulations": self.simulations, "clean_simulations": self.clean_simulations,
            "tier": self.tier, "triaged": len(self.triaged), "triage": self.triaged,
            "probes": [p.to_dict() for p in self.probes],
        }  # fmt: skip


def _probe(
    search: BoundarySearch, value: float, index: int, witnesses: list[tuple[np.ndarray, float]]
) -> tuple[Probe, list[tuple[np.ndarray, float]]]:
    """Re-evaluate the witnesses at ``value``; if none violates, run the falsifier.

    Returns the probe and the violating points found at it (point, margin), worst first.
    """
    evaluator = search.evaluator(value)
    if witnesses:
        # at a signal's bound 0 there is no signal: the state's coordinates come first
        xs = np.array([w for w, _ in witnesses])[:, : evaluator.dim]
        margins = evaluator(xs)
        bad = np.flatnonzero(evaluator.violated_mask(margins))
        if bad.size:
            found = sorted(((xs[k], float(margins[k])) for k in bad),
                           key=lambda t: float(ranked(np.array([t[1]]))[0]))  # fmt: skip
            return Probe(value, found[0][1], True, evaluator.simulations, "witness"), found
    outcome = search_cell(search.method, evaluator, search.budget, search.probe_seed(index))
    found = sorted(((x, m) for _, x, m in outcome.counterexamples),
                   key=lambda t: float(ranked(np.array([t[1]]))[0]))  # fmt: skip
    spent = evaluator.simulations
    return Probe(value, float(outcome.best_margin), bool(found), spent, "search"), found


def run_boundary(search: BoundarySearch) -> BoundaryResult:
    """The search of the module doc: harsh end, ideal end, then ``probes`` halvings."""
    probes: list[Probe] = []
    carried: list[tuple[np.ndarray, float]] = []
    at_first: list[tuple[np.ndarray, float]] = []
    clean: float | None = None
    bad: float | None = None

    def run(value: float) -> bool:
        nonlocal carried, at_first, clean, bad
        probe, found = _probe(search, value, len(probes), carried)
        probes.append(probe)
        if probe.violated:
            bad, at_first = value, found
            carried = (found + carried)[: search.witnesses]
        else:
            clean = value
        return probe.violated

    if run(search.harsh) and not run(search.ideal):
        for _ in range(search.probes):
            assert clean is not None and bad is not None
            run(0.5 * (clean + bad))
    result = BoundaryResult(search, probes, clean, bad)
    if bad is not None and at_first and search.requirement is not None:
        result.witness = _requirement_witness(search, search.requirement, bad, at_first[0][0])
    elif bad is not None and at_first:
        result.triaged, result.witness = _triage(search, bad, at_first)
    return result


def _requirement_witness(
    search: BoundarySearch, own: RequirementProperty, value: float, x: np.ndarray
) -> Counterexample:
    """The worst violating point at ``value`` as a counterexample of the requirement ``own``:
    the whole run (a requirement's margin has no worst moment to cut after), not triaged."""
    evaluator = search.evaluator(value)
    full = evaluator.evaluate(x)
    spec = controller_spec(PaperLaw())
    return Counterexample(
        property_name=own.name, margin=full.margins[own.name].value, scenario=full.scenario,
        controller=spec,
        fingerprint=finding_fingerprint(spec), requirement=own.record(),
        search={**evaluator.space.describe(), "method": search.method, "seed": search.seed,
                "boundary": {"knob": search.knob, "value": value}, "x": x.tolist()},
    )  # fmt: skip


def _triage(
    search: BoundarySearch, value: float, found: list[tuple[np.ndarray, float]]
) -> tuple[list[JSONObject], Counterexample]:
    """Triage up to ``triage_k`` of the violating points at ``value``; the worst's record."""
    evaluator = search.evaluator(value)
    law = PaperLaw()
    records, cut = [], []
    for x, worst in found[: search.triage_k]:
        full = evaluator.evaluate(x)  # cut just after its worst moment: a shorter triage
        cut.append(truncated(full.scenario, full.margins[search.kind].time))
        record = triage(cut[-1], law, search.kind).to_dict()
        records.append({"margin": worst, "tier": tier_words(record["real_in"]),
                        "verdict": record["verdict"], "real_in": record["real_in"],
                        "record": record})  # fmt: skip
    x, scenario = found[0][0], cut[0]
    margin = scenario_margins(scenario, law)[search.kind]
    spec = controller_spec(law)
    witness = Counterexample(
        property_name=search.kind, margin=margin.value, scenario=scenario,
        controller=spec, worst_time=margin.time, worst_where=margin.where,
        triage=records[0]["record"], fingerprint=finding_fingerprint(spec),
        search={**evaluator.space.describe(), "method": search.method, "seed": search.seed,
                "boundary": {"knob": search.knob, "value": value}, "x": x.tolist()},
    )  # fmt: skip
    return [{k: v for k, v in r.items() if k != "record"} for r in records], witness


def with_range(search: BoundarySearch, low: float, high: float) -> BoundarySearch:
    """The same search on ``[low, high]``."""
    return replace(search, low=float(low), high=float(high))
