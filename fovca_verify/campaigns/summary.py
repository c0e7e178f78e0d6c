"""What a fuzzing campaign reports: its summary, one record per finding, and ``summary.md``.

:class:`CampaignSummary` is what :func:`fovca_verify.campaigns.fuzz.fuzz` returns and writes
as ``summary.json``; :class:`FindingRecord` is one counterexample file's line in it.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from ..files import JSONObject
from ..findings.counterexample import Counterexample, replay_command
from ..findings.requirement_plots import companion_paths
from ..findings.triage import fmt_best_margin, fmt_margin, is_real
from ..search.evaluate import finite

__all__ = [
    "CampaignSummary",
    "FindingRecord",
    "finding_record",
    "findings_heading",
    "summary_markdown",
]


@dataclass(frozen=True)
class FindingRecord:
    """A written finding as the summary lists it (:func:`finding_record`).

    Parameters
    ----------
    file : str
        The counterexample file's name.
    kind : str
        ``violation`` or ``numerical-fault``.
    margin : float or None
        Its margin (None: not finite).
    real_in : tuple of str or None
        The tiers its triage shows it violated in (None: not triaged).
    real : bool or None
        Whether its triage shows it real (None: not triaged).
    verdict : str
        The triage's verdict, or ``not triaged``.
    duplicates : int
        How many more times the search found the same encounter.
    """

    file: str
    kind: str
    margin: float | None
    real_in: tuple[str, ...] | None
    real: bool | None
    verdict: str
    duplicates: int = 0

    def to_dict(self) -> JSONObject:
        """The record in ``summary.json`` (key order fixed)."""
        return {
            "file": self.file,
            "kind": self.kind,
            "margin": self.margin,
            "real_in": None if self.real_in is None else list(self.real_in),
            "real": self.real,
            "verdict": self.verdict,
            "duplicates": self.duplicates,
        }


@dataclass(frozen=True, kw_only=True)
class CampaignSummary:
    """What a campaign came to; :meth:`to_dict` is ``summary.json``.

    Only the timing fields (:data:`TIMING_FIELDS`: the seconds, the rate, the execution
    fields ``executor``, ``tasks``, ``retried``, ``resumed_at`` and the probe of a ``--time``
    budget) depend on the machine and the executor.
    """

    property_name: str
    method: str
    seed: int
    budget: int
    space: JSONObject
    """The search space's description (``SearchSpace.describe()``)."""
    controller: JSONObject
    mutant: str | None
    params: JSONObject
    hypotheses_violated: tuple[str, ...]
    simulations: int
    best_margin: float | None
    """The worst margin found (None: not finite)."""
    best_x: tuple[float, ...] | None
    first_counterexample_at: int | None
    found_by: str | None
    """The method whose points held the first counterexample (for ``auto``: its member, or
    ``first-batch`` for its first batch; None: nothing found)."""
    counterexamples: tuple[str, ...]
    """The counterexample files written, by name."""
    findings: tuple[FindingRecord, ...]
    """Per file, :func:`finding_record`."""
    violations: int
    numerical_faults: int
    search_seconds: float
    simulations_per_second: float | None
    total_seconds: float
    executor: str
    tasks: int
    resumed_at: int | None
    time_budget: JSONObject | None = None
    """How ``--time`` chose the budget (None: the budget was a count)."""
    retried: int = 0
    """Tasks a cluster ran again after their worker died (the results are the same)."""
    stopped: str | None = None
    """Why the search ended before its budget (a library it drives failed), or None."""

    def best_margin_words(self) -> str:
        """The best margin in words (:func:`~fovca_verify.findings.triage.fmt_best_margin`)."""
        return fmt_best_margin(self.best_margin, self.property_name, self.numerical_faults)

    def to_dict(self) -> JSONObject:
        """The JSON form, ``summary.json`` (key order fixed)."""
        return {
            "property": self.property_name,
            "method": self.method,
            "seed": self.seed,
            "budget": self.budget,
            "space": self.space,
            "controller": self.controller,
            "mutant": self.mutant,
            "params": self.params,
            "hypotheses_violated": list(self.hypotheses_violated),
            "simulations": self.simulations,
            "best_margin": self.best_margin,
            "best_x": None if self.best_x is None else list(self.best_x),
            "first_counterexample_at": self.first_counterexample_at,
            "found_by": self.found_by,
            "counterexamples": list(self.counterexamples),
            "findings": [f.to_dict() for f in self.findings],
            "violations": self.violations,
            "numerical_faults": self.numerical_faults,
            "search_seconds": self.search_seconds,
            "simulations_per_second": self.simulations_per_second,
            "total_seconds": self.total_seconds,
            "execution": {
                "executor": self.executor,
                "tasks": self.tasks,
                "retried": self.retried,
                "resumed_at": self.resumed_at,
            },
            "time_budget": self.time_budget,
            "stopped": self.stopped,
        }


def finding_record(name: str, cx: Counterexample) -> FindingRecord:
    """A written finding as the summary lists it: its file, kind and the tiers it is real in."""
    real_in = (cx.triage or {}).get("real_in")
    return FindingRecord(
        file=name,
        kind=cx.kind,
        margin=finite(cx.margin),
        real_in=None if real_in is None else tuple(real_in),
        real=is_real(cx.triage),
        verdict=(cx.triage or {}).get("verdict", "not triaged"),
    )


def findings_heading(findings: Iterable[FindingRecord]) -> str:
    """The heading of a campaign's findings, by their kinds: counterexamples (violations),
    numerical faults (runs that went non-finite), both, or nothing found."""
    kinds = {f.kind for f in findings}
    if not kinds:
        return "nothing found"
    if kinds == {"numerical-fault"}:
        return "NUMERICAL FAULTS (runs went non-finite; no violation found)"
    if "numerical-fault" in kinds:
        return "COUNTEREXAMPLES AND NUMERICAL FAULTS"
    return "COUNTEREXAMPLES"


def summary_markdown(summary: CampaignSummary, out: Path) -> str:
    """``summary.md``: the campaign in words, then each finding with its replay command."""
    found = summary.counterexamples
    lines = [
        f"# fovca fuzz: {summary.property_name} on `{summary.space['space']}`",
        "",
        f"**{findings_heading(summary.findings)}** — "
        f"{summary.simulations} simulations by `{summary.method}` (seed {summary.seed}), "
        f"best margin {summary.best_margin_words()}.",
        "",
        f"- controller: `{json.dumps(summary.controller)}`"
        + (f", mutant `{summary.mutant}`" if summary.mutant else ""),
        f"- hypotheses of the paper violated by the parameters: "
        f"{', '.join(summary.hypotheses_violated) or 'none'}",
        f"- first counterexample at simulation {summary.first_counterexample_at}"
        + (f" (found by `{summary.found_by}`)" if summary.found_by else "")
        + "; "
        f"{summary.numerical_faults} simulations went non-finite (numerical faults)",
        f"- {summary.simulations_per_second or 0:.0f} simulations/s on {summary.executor}: "
        f"{summary.tasks} tasks, {summary.retried} run again after their worker died",
        "",
    ]
    if summary.stopped:
        lines[-1:-1] = [f"- stopped after {summary.simulations} of {summary.budget} simulations: "
                        f"{summary.stopped} (the rest of the budget is inconclusive)"]  # fmt: skip
    for name, record in zip(found, summary.findings, strict=True):
        cx = Counterexample.load(out / name)
        verdict = (cx.triage or {}).get("verdict", "not triaged")
        again = record.duplicates
        where = (
            f"at t = {cx.worst_time or 0:.4g} s, aircraft {cx.worst_where}"
            if cx.requirement is None
            else f"of the whole run ({cx.property_name} {_label(cx.requirement)})"
        )  # a requirement's margin has no worst moment
        lines += [
            f"## {name}",
            "",
            f"{cx.kind}, margin {fmt_margin(cx.margin)} {where}; "
            f"triage: {verdict}"
            + (f"; found {again} more time{'s' * (again > 1)} (the same encounter)" * bool(again)),
            "",
            f"![{name}]({Path(name).with_suffix('.png').name})",
            "",
            *(
                f"![{name}: {kind}]({path.name})\n"
                for kind, path in companion_paths(out / Path(name).with_suffix(".png")).items()
                if path.exists()
            ),
            f"Replay: `{replay_command(out / name, cx.controller, cx.requirement)}`",
            "",
        ]
    return "\n".join(lines)


def _label(requirement: JSONObject) -> str:
    """A requirement's record in a few words: the spec's text, or the import path."""
    return f"`{requirement.get('spec', requirement.get('import'))}`"
