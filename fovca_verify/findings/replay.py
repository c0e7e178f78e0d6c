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

:func:`check_against` runs the stored encounter under *another* controller (the user's fix,
under another name): the outcome is ``fixed`` or ``still violating``, and the verdict says by
how much the margin moved (``moved``, or ``identical`` when the fix changes nothing here).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import __version__
from ..engines.properties import Margin
from ..files import JSONObject
from ..model.law import Controller
from ..model.loading import Consent, check_consent, controller_from_spec
from ..model.scenarios import Scenario
from ..model.world import World
from ..search.evaluate import finite
from .counterexample import Counterexample, margin_json, replay
from .fingerprint import Change, changes, controller_changed, fingerprint

__all__ = [
    "REPLAY_TOLERANCE",
    "ReplayCheck",
    "check_against",
    "check_replay",
    "load_for_replay",
]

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
    changed: tuple[Change, ...]
    fingerprinted: bool
    outcome: str
    against: str | None = None
    """The controller the encounter was replayed under instead of the file's, or None."""
    steps: int | None = None
    """The steps replayed, when not the file's (``against``: the search's whole horizon)."""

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

    def to_dict(self) -> JSONObject:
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
            "changed": [c.to_dict() for c in self.changed],
            "against": self.against,
            "steps": self.steps,
        }


def _short(value: Any) -> str:
    text = str(value)
    return text[:12] if isinstance(value, str) and len(text) == 64 else text[:60]


def _item_text(item: Change) -> str:
    return f"{item.item} {_short(item.stored)} -> {_short(item.now)}"


def load_for_replay(path: Path, consent: Consent) -> Counterexample:
    """Read a counterexample file and check its controller against ``consent``; nothing is
    imported (:class:`~fovca_verify.model.loading.ConsentError` if the user did not allow it)."""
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
    margin = replay(cx, dt, controller, consent, world=world)
    stored_dt = cx.scenario.params.dt
    now = fingerprint(cx.controller)  # after the replay: the module is loaded
    if cx.fingerprint is not None:
        items = changes(cx.fingerprint, now)
    else:  # an old file knows its tool version only
        old = cx.tool_version or None
        items = [] if old == __version__ else [Change("versions.fovca-verify", old, __version__)]
    same_dt = dt is None or dt == stored_dt
    same_world = world is None or world == cx.scenario.world
    verdict = _verdict(margin.value, cx.margin, tolerance) if same_dt and same_world else None
    if margin.violated:
        outcome = "still violating"
    elif cx.fingerprint is None:
        outcome = "no longer violating"
    else:
        outcome = "fixed" if controller_changed(cx.fingerprint, items) else "drifted"
    return _check(cx, file, margin, dt, verdict, tuple(items), outcome,
                  fingerprinted=cx.fingerprint is not None)  # fmt: skip


def _check(
    cx: Counterexample,
    file: str,
    margin: Margin,
    dt: float | None,
    verdict: str | None,
    changed: tuple[Change, ...],
    outcome: str,
    **more: Any,
) -> ReplayCheck:
    """The :class:`ReplayCheck` of ``cx`` replayed (``more``: the remaining fields)."""
    return ReplayCheck(file=file, property_name=cx.property_name, stored_margin=cx.margin,
                       margin=margin, dt=cx.scenario.params.dt if dt is None else dt,
                       verdict=verdict, changed=changed, outcome=outcome,
                       **{"fingerprinted": True, **more})  # fmt: skip


def check_against(
    cx: Counterexample,
    file: str,
    against: str,
    controller: Controller,
    dt: float | None = None,
    world: World | None = None,
    consent: Consent | None = None,
) -> ReplayCheck:
    """Replay the encounter of ``cx`` under ``controller`` (the import path ``against``).

    The file's own controller is neither imported nor run; a Python requirement the file
    names is imported only as ``consent`` allows (a spec is re-parsed, its hash checked).
    A file is cut just after its worst moment; a fix is judged on the whole horizon the
    search ran (``search.steps``), so that a collision it only postpones still counts. The
    outcome is ``fixed`` when the margin no longer violates the property, else ``still
    violating``; the verdict is ``identical`` (the stored margin bit for bit: the other
    controller acts alike here) or ``moved`` (:attr:`ReplayCheck.difference` says by how
    much), None at another ``dt`` or in another world.
    """
    searched = cx.search.get("steps")
    steps = cx.scenario.steps
    if isinstance(searched, int) and not isinstance(searched, bool) and searched > steps:
        s = cx.scenario
        steps = searched
        cx = dataclasses.replace(cx, scenario=Scenario(
            s.q0, s.theta0, s.dest, steps, s.params, s.name, s.world
        ))  # fmt: skip
    margin = replay(cx, dt, controller, consent, world=world)
    stored_dt = cx.scenario.params.dt
    same = (dt is None or dt == stored_dt) and (world is None or world == cx.scenario.world)
    verdict = None if not same else (
        "identical" if margin.value.hex() == cx.margin.hex() else "moved"
    )  # fmt: skip
    changed = (Change("controller", _spec_text(cx.controller), against),)
    outcome = "still violating" if margin.violated else "fixed"
    return _check(cx, file, margin, dt, verdict, changed, outcome, against=against, steps=steps)


def _spec_text(spec: Any) -> str:
    """A controller spec in a few words: its import path, or its law's name."""
    if isinstance(spec, dict) and isinstance(spec.get("import"), str):
        return str(spec["import"])
    if isinstance(spec, dict) and isinstance(spec.get("law"), dict):
        return "law " + ",".join(f"{k}={v}" for k, v in spec["law"].items())
    return str(spec)[:60]


def _verdict(now: float, stored: float, tolerance: float) -> str:
    if now.hex() == stored.hex():  # bit for bit (-0.0 is not 0.0)
        return "identical"
    if math.isfinite(now) and abs(now - stored) <= tolerance * max(1.0, abs(stored)):
        return "equal within tolerance"
    return "differs"
