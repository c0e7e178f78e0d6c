"""Replay a counterexample file and say what was found: the verdict of a replay.

The replayed margin is compared with the stored one:

* ``identical`` — the stored margin, bit for bit;
* ``equal within tolerance`` — within ``tolerance * max(1, |stored|)`` (the difference given);
* ``differs`` — farther than that.

and the file's fingerprint with the current one (:mod:`fovca_verify.findings.fingerprint`): the
items that changed say why a margin moved. The *outcome* is ``still violating``, or, when the run
no longer violates its property, ``fixed`` (the controller's code changed), ``drifted`` (the
same controller: only the environment changed, or nothing recorded did) or ``no longer
violating`` (the file has no fingerprint to tell the two apart).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import __version__
from ..controller import Controller
from ..loading import Consent, check_consent, controller_from_spec
from ..properties import Margin
from ..search.evaluate import finite
from ..world import World
from .counterexample import Counterexample, margin_json, replay
from .fingerprint import changes, controller_changed, fingerprint

REPLAY_TOLERANCE = 1e-9
"""Default relative tolerance of ``equal within tolerance`` (a few ulps amplified by the loop
stay far below it; a changed controller or law rarely does)."""


@dataclass(frozen=True)
class ReplayCheck:
    """The verdict of one replay (see the module's docstring)."""

    file: str
    property_name: str
    stored_margin: float
    margin: Margin
    dt: float
    verdict: str | None
    """None when replayed at another ``dt`` than the stored one (nothing to compare)."""
    changed: tuple[dict[str, Any], ...]
    fingerprinted: bool
    outcome: str

    @property
    def difference(self) -> float:
        return self.margin.value - self.stored_margin

    @property
    def violated(self) -> bool:
        return self.margin.violated

    def changed_text(self) -> str:
        """The changed fingerprint items on one line."""
        if not self.fingerprinted:
            known = "; ".join(_item_text(c) for c in self.changed)
            return "the file records no fingerprint" + (f" ({known})" if known else "")
        if not self.changed:
            return "nothing the fingerprint records"
        return "; ".join(_item_text(c) for c in self.changed)

    def to_dict(self) -> dict[str, Any]:
        return {
            **margin_json(self.margin),
            "file": self.file,
            "stored_margin": finite(self.stored_margin),
            "dt": self.dt,
            "verdict": self.verdict,
            "difference": finite(self.difference),
            "reproduced": self.verdict == "identical",
            "outcome": self.outcome,
            "fingerprinted": self.fingerprinted,
            "changed": list(self.changed),
        }


def _short(value: Any) -> str:
    text = str(value)
    return text[:12] if isinstance(value, str) and len(text) == 64 else text[:60]


def _item_text(item: dict[str, Any]) -> str:
    return f"{item['item']} {_short(item['stored'])} -> {_short(item['now'])}"


def load_for_replay(path: Path, consent: Consent) -> Counterexample:
    """Read a counterexample file and check its controller against ``consent``; nothing is
    imported (:class:`~fovca_verify.loading.ConsentError` if the user did not allow it)."""
    cx = Counterexample.load(path)
    check_consent(cx.controller, consent, f"counterexample file {str(path)!r}")
    return cx


def check_replay(
    cx: Counterexample,
    file: str,
    consent: Consent,
    dt: float | None = None,
    tolerance: float = REPLAY_TOLERANCE,
    controller: Controller | None = None,
    world: World | None = None,
) -> ReplayCheck:
    """Replay ``cx`` (read from ``file``) and judge the result.

    Parameters
    ----------
    cx, file
        The counterexample and where it was read from.
    consent
        What the user allowed of the module the file names.
    dt
        Replay the same horizon at this time step instead (no verdict then).
    tolerance
        Relative tolerance of ``equal within tolerance``.
    controller
        The controller, if already rebuilt (else rebuilt from the file under ``consent``).
    world
        Replay in this world instead of the file's (no verdict when it differs).
    """
    if controller is None:
        controller = controller_from_spec(cx.controller, consent, f"counterexample file {file!r}")
    margin = replay(cx, dt, controller, world=world)
    stored_dt = cx.scenario.params.dt
    now = fingerprint(cx.controller)  # after the replay: the module is loaded
    if cx.fingerprint is not None:
        items = changes(cx.fingerprint, now)
    else:  # an old file knows its tool version only
        old = cx.tool_version or None
        items = [] if old == __version__ else [
            {"item": "versions.fovca-verify", "stored": old, "now": __version__}
        ]  # fmt: skip
    same_dt = dt is None or dt == stored_dt
    same_world = world is None or world == cx.scenario.world
    verdict = _verdict(margin.value, cx.margin, tolerance) if same_dt and same_world else None
    if margin.violated:
        outcome = "still violating"
    elif cx.fingerprint is None:
        outcome = "no longer violating"
    else:
        outcome = "fixed" if controller_changed(cx.fingerprint, items) else "drifted"
    return ReplayCheck(
        file=file,
        property_name=cx.property_name,
        stored_margin=cx.margin,
        margin=margin,
        dt=stored_dt if dt is None else dt,
        verdict=verdict,
        changed=tuple(items),
        fingerprinted=cx.fingerprint is not None,
        outcome=outcome,
    )


def _verdict(now: float, stored: float, tolerance: float) -> str:
    if now.hex() == stored.hex():  # bit for bit (-0.0 is not 0.0)
        return "identical"
    if math.isfinite(now) and abs(now - stored) <= tolerance * max(1.0, abs(stored)):
        return "equal within tolerance"
    return "differs"
