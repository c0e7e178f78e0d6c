"""The risk section of ``fovca verify``: collision per encounter under the Fig. 5 model.

Crude Monte Carlo of ``separation<0`` for the paper's law under Sec. VI's encounter model,
with the risk ratio against the 2D baseline of [12] and against no avoidance at all, all on
the same ``(seed, k)`` encounters. With no collision seen the section gives the 95% bound
``3/n`` and the ratio's bound, never a zero. OpenTURNS is a dependency of the package, so the
section always runs: an install without it fails here with one line, never skips.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ...model.law import PaperLaw
from ...model.loading import controller_spec
from ...model.params import Params
from ...search.encounters import default_model, openturns
from ...search.spaces import Fig5Space
from . import study as risk
from .events import Event

FOLDER = "risk"


def risk_section(params: Params, seed: int, budget: int, out: Path) -> dict[str, Any]:
    """Run the section into ``out / FOLDER``; its JSON form for ``verify.json``.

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
    return {
        **result.to_dict(),
        "summary": risk.markdown(result).splitlines()[2:],
        "files": {k: f"{FOLDER}/{v}" for k, v in files.items()},
    }
