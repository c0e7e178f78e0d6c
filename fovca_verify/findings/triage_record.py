"""The typed record of a triage (:mod:`.triage`): its tiers, its finer steps and its verdict.

:class:`Triage` is what :func:`~.triage.triage` returns; :meth:`Triage.to_dict` is the JSON a
counterexample file stores (its keys and their order are the file format, unchanged), and
:meth:`Triage.from_dict` reads such a record back. A tier's record (:class:`TriageTier`) keeps
only the keys its tier writes: ``dt`` as simulated, ``closest_approach`` in sampled data,
``contact`` in continuous time once integrated, ``reason`` when there is one.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

from ..files import JSONObject

__all__ = [
    "REAL_TIERS",
    "TIERS",
    "WORDS",
    "FinerStep",
    "TierStatus",
    "Triage",
    "TriageTier",
    "verdict",
]

TIERS = ("as_simulated", "sampled_data", "continuous")
REAL_TIERS = ("sampled_data", "continuous")
"""A finding violated in one of these is real; violated only as simulated, an artefact."""
WORDS = {"as_simulated": "as simulated", "sampled_data": "in sampled data",
         "continuous": "in continuous time"}  # fmt: skip
"""Each tier in the words of a verdict."""


class TierStatus(StrEnum):
    """A tier's status: whether the finding is violated in that time model."""

    VIOLATED = "violated"
    NOT_VIOLATED = "not violated"
    INCONCLUSIVE = "inconclusive"
    """A failed, truncated or stalled integration, a non-finite run, or a tier not run."""


@dataclass(frozen=True)
class TriageTier:
    """One tier of a triage.

    Parameters
    ----------
    name : str
        The tier, one of :data:`TIERS`.
    status : TierStatus
        Violated, not violated or inconclusive.
    margin : float or None
        The property's margin in this tier (None: none finite, or not measured).
    method : str or None
        How the tier was computed (None: a tier that could not model the world).
    horizon_covered : float or None
        The time in seconds the tier's run covered (as simulated: only for a non-finite run).
    reason : str or None
        Why the tier is inconclusive, when it says.
    dt : float or None
        The time step (as simulated only).
    closest_approach : str or None
        How the closest approach between samples is bounded (sampled data only).
    contact : bool or None
        Whether the integration stopped at contact (continuous time, once integrated).
    ran : bool
        False for a tier not run: its record holds only ``status``, ``margin`` and ``reason``.
    """

    name: str
    status: TierStatus
    margin: float | None
    method: str | None = None
    horizon_covered: float | None = None
    reason: str | None = None
    dt: float | None = None
    closest_approach: str | None = None
    contact: bool | None = None
    ran: bool = True

    def to_dict(self) -> JSONObject:
        """The tier as a counterexample file stores it (only the keys the tier writes)."""
        out: JSONObject = {"status": self.status.value, "margin": self.margin}
        if self.dt is not None:
            out["dt"] = self.dt
        if self.ran:
            out["method"] = self.method
        if self.closest_approach is not None:
            out["closest_approach"] = self.closest_approach
        if self.ran and (
            self.name != "as_simulated"
            or self.reason is not None
            or self.horizon_covered is not None
        ):  # as simulated: a non-finite run
            out["horizon_covered"] = self.horizon_covered
        if self.contact is not None:
            out["contact"] = self.contact
        if self.reason is not None:
            out["reason"] = self.reason
        return out

    @classmethod
    def from_dict(cls, name: str, data: Mapping[str, Any]) -> TriageTier:
        """The tier ``name`` of a stored record (:meth:`to_dict`'s output)."""
        return cls(
            name=name, status=TierStatus(data["status"]), margin=data.get("margin"),
            method=data.get("method"), horizon_covered=data.get("horizon_covered"),
            reason=data.get("reason"), dt=data.get("dt"),
            closest_approach=data.get("closest_approach"), contact=data.get("contact"),
            ran="method" in data,
        )  # fmt: skip


@dataclass(frozen=True)
class FinerStep:
    """The same horizon at a finer step: its ``dt``, its margin and whether it is shown
    violated; ``reason`` when no margin could be measured (a user's requirement that
    failed on the finer run)."""

    dt: float
    margin: float | None
    violated: bool
    reason: str | None = None

    def to_dict(self) -> JSONObject:
        """The step as stored: ``dt``, ``margin``, ``violated`` (and ``reason`` if any)."""
        out: JSONObject = {"dt": self.dt, "margin": self.margin, "violated": self.violated}
        if self.reason is not None:
            out["reason"] = self.reason
        return out


@dataclass(frozen=True)
class Triage:
    """A finding's triage: its three tiers, finer steps, the paper's hypotheses, a verdict.

    Parameters
    ----------
    kind : str
        ``violation`` or ``numerical-fault``.
    as_simulated, sampled_data, continuous : TriageTier
        The three tiers (:mod:`.triage`).
    dt : float
        The scenario's time step.
    margin : float or None
        The margin as simulated (None: not finite).
    finer_steps : tuple of FinerStep
        The same horizon at ``dt/2, dt/4, dt/8``.
    hypotheses_violated : tuple of str
        The paper's hypotheses the scenario's parameters break.
    """

    kind: str
    as_simulated: TriageTier
    sampled_data: TriageTier
    continuous: TriageTier
    dt: float
    margin: float | None
    finer_steps: tuple[FinerStep, ...]
    hypotheses_violated: tuple[str, ...]

    @property
    def tiers(self) -> dict[str, TriageTier]:
        """The tiers by name, in the order of :data:`TIERS`."""
        return {"as_simulated": self.as_simulated, "sampled_data": self.sampled_data,
                "continuous": self.continuous}  # fmt: skip

    @property
    def real_in(self) -> list[str]:
        """The tiers in which the finding is violated, in the order of :data:`TIERS`."""
        return [name for name, tier in self.tiers.items() if tier.status is TierStatus.VIOLATED]

    @property
    def is_real(self) -> bool:
        """Whether the finding is violated in a tier of :data:`REAL_TIERS`."""
        return any(t in self.real_in for t in REAL_TIERS)

    @property
    def persists_at_finer_steps(self) -> bool:
        """Whether every finer step is violated too."""
        return all(f.violated for f in self.finer_steps)

    @property
    def inside_hypotheses(self) -> bool:
        """Whether the scenario's parameters satisfy every hypothesis of the paper."""
        return not self.hypotheses_violated

    @property
    def verdict(self) -> str:
        """One line in words (:func:`verdict`)."""
        return verdict(self.kind, self.tiers)

    def to_dict(self) -> JSONObject:
        """The record as a counterexample file stores it (the file format, key for key)."""
        out: JSONObject = {
            "kind": self.kind,
            "tiers": {name: tier.to_dict() for name, tier in self.tiers.items()},
            "real_in": self.real_in,
            "dt": self.dt,
            "margin": self.margin,
            "finer_steps": [f.to_dict() for f in self.finer_steps],
            "persists_at_finer_steps": self.persists_at_finer_steps,
        }
        c = self.continuous
        if c.ran:  # the record's older shape, kept for readers of old files
            said = {TierStatus.VIOLATED: True, TierStatus.NOT_VIOLATED: False}
            out["continuous"] = {
                "method": c.method, "margin": c.margin, "contact": bool(c.contact),
                "violated": said.get(c.status),
            }  # fmt: skip
        out["hypotheses_violated"] = list(self.hypotheses_violated)
        out["inside_hypotheses"] = self.inside_hypotheses
        out["verdict"] = self.verdict
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Triage:
        """A record with tiers read back (:meth:`to_dict`'s output; derived keys recomputed)."""
        tiers = data["tiers"]
        return cls(
            kind=data["kind"],
            as_simulated=TriageTier.from_dict("as_simulated", tiers["as_simulated"]),
            sampled_data=TriageTier.from_dict("sampled_data", tiers["sampled_data"]),
            continuous=TriageTier.from_dict("continuous", tiers["continuous"]),
            dt=data["dt"],
            margin=data["margin"],
            finer_steps=tuple(
                FinerStep(f["dt"], f["margin"], f["violated"], f.get("reason"))
                for f in data["finer_steps"]
            ),
            hypotheses_violated=tuple(data["hypotheses_violated"]),
        )


def verdict(kind: str, tiers: Mapping[str, TriageTier]) -> str:
    """One line in words: which tiers show the finding, and what that makes it."""
    said = {name: tiers[name].status for name in TIERS}
    if kind == "numerical-fault":
        t = tiers["as_simulated"].horizon_covered
        if t is None:  # a requirement's margin: NaN without a time (the run, or the function)
            return f"numerical fault: the margin is NaN{_also(said)}"
        return f"numerical fault: the run went non-finite at t = {t:.4g} s{_also(said)}"
    real = [WORDS[t] for t in REAL_TIERS if said[t] is TierStatus.VIOLATED]
    if real:
        return f"real: violated {' and '.join(real)}"
    if all(said[t] is TierStatus.NOT_VIOLATED for t in REAL_TIERS):
        return (
            "time-step artefact: violated only as simulated, not in sampled data nor in "
            "continuous time"
        )
    open_ = [f"{WORDS[t]} {said[t].value}" + (f" ({tiers[t].reason})" if tiers[t].reason
             is not None else "") for t in REAL_TIERS]  # fmt: skip
    return "inconclusive: violated as simulated; " + "; ".join(open_)


def _also(said: Mapping[str, TierStatus]) -> str:
    real = [WORDS[t] for t in REAL_TIERS if said[t] is TierStatus.VIOLATED]
    return f"; violated {' and '.join(real)}" if real else ""
