"""The risk section of ``fovca verify``: collision per encounter under the Fig. 5 model.

Crude Monte Carlo of ``separation<0`` for the paper's law under Sec. VI's encounter model,
with the risk ratio against the 2D baseline of [12] and against no avoidance at all, all on
the same ``(seed, k)`` encounters. With no collision seen the section gives the 95% bound
``3/n`` and the ratio's bound, never a zero. OpenTURNS is a dependency of the package, so the
section always runs: an install without it fails here with one line, never skips.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ...files import JSONObject
from ...model.law import PaperLaw
from ...model.loading import controller_spec
from ...model.params import Params
from ...search.encounters import default_model, openturns
from ...search.spaces import Fig5Space
from . import study as risk
from .events import Event

__all__ = [
    "FOLDER",
    "RiskSection",
    "risk_section",
]

FOLDER = "risk"


@dataclass(frozen=True)
class RiskSection:
    """The risk section: the study's estimate (its JSON form), the summary lines the study
    wrote and its files relative to the report; or, read from a report written before
    OpenTURNS was a core dependency, why it was skipped."""

    estimate: JSONObject = field(default_factory=dict)
    summary: tuple[str, ...] = ()
    files: dict[str, str] = field(default_factory=dict)
    skipped: str | None = None
    """Why an older report's section did not run (openturns missing), or None; a section run
    now never skips (:func:`risk_section` fails in one line on a broken install)."""

    def to_dict(self) -> JSONObject:
        """The JSON form, ``figures.risk`` of ``verify.json`` (key order fixed)."""
        if self.skipped is not None:
            return {"skipped": self.skipped}
        return {**self.estimate, "summary": list(self.summary), "files": dict(self.files)}

    @classmethod
    def from_dict(cls, data: JSONObject) -> RiskSection:
        """The section of its JSON form (:meth:`to_dict`)."""
        if "skipped" in data:
            return cls(skipped=data["skipped"])
        estimate = {k: v for k, v in data.items() if k not in ("summary", "files")}
        return cls(estimate, tuple(data["summary"]), dict(data["files"]))


def risk_section(params: Params, seed: int, budget: int, out: Path) -> RiskSection:
    """Run the section into ``out / FOLDER``; :meth:`RiskSection.to_dict` is its JSON form in
    ``verify.json``.

    Parameters
    ----------
    params : Params
        The parameters of the verify run.
    seed, budget : int
        The draws ``rng_for(seed, k)``, ``k < budget``, shared by the three controllers.
    out : Path
        The report's directory.
    """
    openturns()  # a broken install (no openturns) stops here with one line
    law = PaperLaw()
    config = risk.RiskConfig(
        default_model(Fig5Space(base=params)), law, controller_spec(law),
        Event("separation", "separation", 0.0), "crude", budget, seed, label="paper",
    )  # fmt: skip
    result = risk.with_ratios(risk.estimate(config), dict.fromkeys(risk.COMPARATORS))
    folder = out / FOLDER
    folder.mkdir(parents=True, exist_ok=True)
    files = risk.write(result, folder)
    return RiskSection(
        result.to_dict(),
        tuple(risk.markdown(result).splitlines()[2:]),
        {k: f"{FOLDER}/{v}" for k, v in files.items()},
    )
