"""The typed records of ``fovca verify``: its result and the sections of its report.

:class:`VerifyResult` is what :func:`~.verify.run_verify` returns and the report
(:mod:`.verify_report`) renders; its :meth:`~VerifyResult.to_dict` is ``verify.json``, which
:meth:`~VerifyResult.from_dict` reads back. The parts are typed too: the ledger as
:class:`~fovca_verify.symbolic.obligation.LedgerEntry` rows, the campaigns as
:class:`~fovca_verify.campaigns.fuzz.CampaignSummary` with their folder
(:class:`VerifyCampaign`), the claims as :class:`~.claims.ClaimVerdict`, and Fig. 6, the risk
and the robustness sections as :class:`Figures`. Loose JSON objects stay only where the JSON is
kept as measured (a campaign's space, a risk estimate, a boundary search).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..campaigns.fuzz import CampaignSummary
from ..files import JSONObject
from ..symbolic import LedgerEntry, Status, Step
from .claims import ClaimVerdict
from .fig6 import Fig6Result
from .risk.verify import RiskSection
from .robustness.record import RobustnessRow

__all__ = [
    "Fig6Section",
    "Figures",
    "RiskSection",
    "RobustnessSection",
    "VerifyCampaign",
    "VerifyResult",
    "campaign_summary_from_dict",
    "ledger_entry_from_dict",
]


def ledger_entry_from_dict(data: JSONObject) -> LedgerEntry:
    """The ledger entry of its JSON form (``LedgerEntry.to_dict``), sub-obligations too (a step
    without ``rests`` rests on its statement, one without ``text`` or ``details`` has none)."""
    ident = data["id"]
    steps = tuple(
        Step(name=str(s["id"]).removeprefix(f"{ident}/"), status=Status(s["status"]),
             text=s.get("text", ""), details=s.get("details") or {}, rests=s.get("rests", True))
        for s in data.get("steps") or []
    )  # fmt: skip
    return LedgerEntry(
        id=ident, equations=data["equations"], title=data["title"],
        status=Status(data["status"]), evidence=data["evidence"],
        hypotheses=tuple(data["hypotheses"]), violated=tuple(data["hypotheses_violated"]),
        statement=data["statement"], details=data["details"],
        own_status=Status(data["own_status"]), steps=steps, rests_on=dict(data["rests_on"]),
    )  # fmt: skip


def campaign_summary_from_dict(data: JSONObject) -> CampaignSummary:
    """The campaign summary of its JSON form, ``summary.json`` (``CampaignSummary.to_dict``;
    the fields with a default may be missing, as in a summary written before them)."""
    execution = data["execution"]
    best_x = data["best_x"]
    return CampaignSummary(
        property_name=data["property"], method=data["method"], seed=data["seed"],
        budget=data["budget"], space=data["space"], controller=data["controller"],
        mutant=data["mutant"], params=data["params"],
        hypotheses_violated=tuple(data["hypotheses_violated"]),
        simulations=data["simulations"], best_margin=data["best_margin"],
        best_x=None if best_x is None else tuple(best_x),
        first_counterexample_at=data["first_counterexample_at"], found_by=data["found_by"],
        counterexamples=tuple(data["counterexamples"]), findings=tuple(data["findings"]),
        violations=data["violations"], numerical_faults=data["numerical_faults"],
        search_seconds=data["search_seconds"],
        simulations_per_second=data["simulations_per_second"],
        total_seconds=data["total_seconds"], executor=execution["executor"],
        tasks=execution["tasks"], resumed_at=execution["resumed_at"],
        time_budget=data.get("time_budget"), retried=execution.get("retried", 0),
        stopped=data.get("stopped"),
    )  # fmt: skip


@dataclass(frozen=True)
class VerifyCampaign:
    """One campaign of a verify: its summary and its folder, relative to the report."""

    summary: CampaignSummary
    folder: str

    @property
    def space_name(self) -> str:
        """The name of the campaign's search space (``pair``, ``fig5``, ...)."""
        return str(self.summary.space["space"])

    def to_dict(self) -> JSONObject:
        """The JSON form: the campaign's ``summary.json`` with its ``folder``."""
        return {**self.summary.to_dict(), "folder": self.folder}

    @classmethod
    def from_dict(cls, data: JSONObject) -> VerifyCampaign:
        """The campaign of its JSON form (:meth:`to_dict`)."""
        return cls(campaign_summary_from_dict(data), data["folder"])


@dataclass(frozen=True)
class Fig6Section:
    """Fig. 6 reproduced: the study's result, its figure and its notes, relative to the
    report."""

    study: Fig6Result
    png: str
    claims_md: str

    def to_dict(self) -> JSONObject:
        """The JSON form, ``figures.fig6`` of ``verify.json`` (key order fixed)."""
        return {**self.study.to_dict(), "png": self.png, "claims_md": self.claims_md}

    @classmethod
    def from_dict(cls, data: JSONObject) -> Fig6Section:
        """The section of its JSON form (:meth:`to_dict`)."""
        study = {k: v for k, v in data.items() if k not in ("png", "claims_md")}
        return cls(Fig6Result.from_dict(study), data["png"], data["claims_md"])


@dataclass(frozen=True, kw_only=True)
class RobustnessSection:
    """The robustness section: its rows and how they were searched."""

    rows: tuple[RobustnessRow, ...]
    probes: int
    budget_per_probe: int
    md: str
    """The study's table, relative to the report."""
    command: str
    """The command of a longer search."""

    @property
    def simulations(self) -> int:
        """The simulations of all rows."""
        return sum(row.simulations for row in self.rows)

    def to_dict(self) -> JSONObject:
        """The JSON form, ``figures.robustness`` of ``verify.json`` (key order fixed)."""
        return {
            "rows": [row.to_dict() for row in self.rows],
            "probes": self.probes,
            "budget_per_probe": self.budget_per_probe,
            "simulations": self.simulations,
            "md": self.md,
            "command": self.command,
        }

    @classmethod
    def from_dict(cls, data: JSONObject) -> RobustnessSection:
        """The section of its JSON form (:meth:`to_dict`)."""
        return cls(rows=tuple(RobustnessRow.from_dict(r) for r in data["rows"]),
                   probes=data["probes"], budget_per_probe=data["budget_per_probe"],
                   md=data["md"], command=data["command"])  # fmt: skip


@dataclass(frozen=True)
class Figures:
    """The report's studies beyond the campaigns; each None when it did not run."""

    fig6: Fig6Section | None = None
    risk: RiskSection | None = None
    robustness: RobustnessSection | None = None

    def to_dict(self) -> JSONObject:
        """The JSON form, ``figures`` of ``verify.json``: the sections that ran, in order."""
        sections = {"fig6": self.fig6, "risk": self.risk, "robustness": self.robustness}
        return {name: s.to_dict() for name, s in sections.items() if s is not None}

    @classmethod
    def from_dict(cls, data: JSONObject) -> Figures:
        """The figures of their JSON form (:meth:`to_dict`)."""
        fig6, risk, robustness = (data.get(k) for k in ("fig6", "risk", "robustness"))
        return cls(
            None if fig6 is None else Fig6Section.from_dict(fig6),
            None if risk is None else RiskSection.from_dict(risk),
            None if robustness is None else RobustnessSection.from_dict(robustness),
        )


@dataclass(frozen=True, kw_only=True)
class VerifyResult:
    """What ``fovca verify`` came to; :meth:`to_dict` is ``verify.json``.

    ``verdict`` is the exit code's (``FAIL``: something refuted or a counterexample found).
    """

    verdict: str
    headline: str
    headline_tone: str
    claims: tuple[ClaimVerdict, ...]
    refuted: tuple[str, ...]
    campaigns_with_counterexamples: tuple[str, ...]
    controller: JSONObject
    """The controller's spec (``controller_spec``), as the checkpoints store it."""
    params: JSONObject
    """The parameters' JSON form (``Params.to_dict``)."""
    hypotheses_violated: tuple[str, ...]
    seed: int
    method: str
    ledger: tuple[LedgerEntry, ...]
    campaigns: tuple[VerifyCampaign, ...]
    figures: Figures
    simulations: int
    timings_s: dict[str, float]
    total_s: float
    time_budget: JSONObject | None = None
    """How the ``pair`` budget was chosen by time (its ``budget.json``; None: a count)."""

    def to_dict(self) -> JSONObject:
        """The JSON form, ``verify.json`` (key order fixed)."""
        return {
            "verdict": self.verdict,
            "headline": self.headline,
            "headline_tone": self.headline_tone,
            "claims": [c.to_dict() for c in self.claims],
            "refuted": list(self.refuted),
            "campaigns_with_counterexamples": list(self.campaigns_with_counterexamples),
            "controller": self.controller,
            "params": self.params,
            "hypotheses_violated": list(self.hypotheses_violated),
            "seed": self.seed,
            "method": self.method,
            "ledger": [e.to_dict() for e in self.ledger],
            "campaigns": [c.to_dict() for c in self.campaigns],
            "figures": self.figures.to_dict(),
            "simulations": self.simulations,
            "timings_s": self.timings_s,
            "total_s": self.total_s,
            "time_budget": self.time_budget,
        }

    @classmethod
    def from_dict(cls, data: JSONObject) -> VerifyResult:
        """The result of its JSON form, ``verify.json`` (:meth:`to_dict`)."""
        return cls(
            verdict=data["verdict"], headline=data["headline"],
            headline_tone=data["headline_tone"],
            claims=tuple(ClaimVerdict(**c) for c in data["claims"]),
            refuted=tuple(data["refuted"]),
            campaigns_with_counterexamples=tuple(data["campaigns_with_counterexamples"]),
            controller=data["controller"], params=data["params"],
            hypotheses_violated=tuple(data["hypotheses_violated"]), seed=data["seed"],
            method=data["method"],
            ledger=tuple(ledger_entry_from_dict(e) for e in data["ledger"]),
            campaigns=tuple(VerifyCampaign.from_dict(c) for c in data["campaigns"]),
            figures=Figures.from_dict(data["figures"]), simulations=data["simulations"],
            timings_s=dict(data["timings_s"]), total_s=data["total_s"],
            time_budget=data.get("time_budget"),
        )  # fmt: skip
