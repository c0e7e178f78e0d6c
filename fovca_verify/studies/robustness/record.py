"""A robustness row as a typed record: one knob and property, its verdict and its evidence.

:class:`RobustnessRow` is what :func:`~.study.reproduce_robustness` returns per row and the
report renders; :meth:`RobustnessRow.to_dict` is the row of ``robustness.json``, of the journal
``robustness.rows.json`` and of ``verify.json`` (key order fixed), which
:meth:`RobustnessRow.from_dict` reads back. The boundary search and the witness records stay
JSON objects: they are written as they were measured and only shown.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...files import JSONObject

__all__ = ["RobustnessRow", "RowTolerance"]


@dataclass(frozen=True)
class RowTolerance:
    """The ledger's tolerance a row is set against: its name, its value at the parameters and
    what it means."""

    name: str
    value: float
    meaning: str

    def to_dict(self) -> JSONObject:
        """The JSON form (key order fixed)."""
        return {"name": self.name, "value": self.value, "meaning": self.meaning}

    @classmethod
    def from_dict(cls, data: JSONObject) -> RowTolerance:
        """The tolerance of a row's JSON form (:meth:`to_dict`)."""
        return cls(data["name"], data["value"], data["meaning"])


@dataclass(frozen=True, kw_only=True)
class RobustnessRow:
    """One knob and property: its verdict, its evidence and the files written.

    ``derived_witness`` and ``searched_witness`` are set on a ``tight`` row only (its witness is
    the derived one, the searched one kept beside it); ``plot`` on a searched row.
    """

    knob: str
    property_name: str
    stem: str
    low: float
    high: float
    worse: str
    verdict: str
    last_clean: float | None
    first_violation: float | None
    simulations: int
    tier: str | None
    triaged: int
    witness: JSONObject | None
    reason: str | None
    derived: JSONObject | None
    start_set: JSONObject | None
    search: JSONObject | None
    tolerance: RowTolerance | None
    found: str
    derived_witness: JSONObject | None = None
    searched_witness: JSONObject | None = None
    plot: str | None = None

    def to_dict(self) -> JSONObject:
        """The JSON form, a row of ``robustness.json`` (key order fixed)."""
        out = {
            "knob": self.knob, "property": self.property_name, "stem": self.stem,
            "low": self.low, "high": self.high, "worse": self.worse, "verdict": self.verdict,
            "last_clean": self.last_clean, "first_violation": self.first_violation,
            "simulations": self.simulations, "tier": self.tier, "triaged": self.triaged,
            "witness": self.witness, "reason": self.reason, "derived": self.derived,
            "start_set": self.start_set, "search": self.search,
            "tolerance": None if self.tolerance is None else self.tolerance.to_dict(),
        }  # fmt: skip
        if self.verdict == "tight":
            out["derived-witness"] = self.derived_witness
            out["searched-witness"] = self.searched_witness
        if self.plot is not None:
            out["plot"] = self.plot
        out["found"] = self.found
        return out

    @classmethod
    def from_dict(cls, data: JSONObject) -> RobustnessRow:
        """The row of its JSON form (:meth:`to_dict`)."""
        tolerance = data["tolerance"]
        return cls(
            knob=data["knob"], property_name=data["property"], stem=data["stem"],
            low=data["low"], high=data["high"], worse=data["worse"], verdict=data["verdict"],
            last_clean=data["last_clean"], first_violation=data["first_violation"],
            simulations=data["simulations"], tier=data["tier"], triaged=data["triaged"],
            witness=data["witness"], reason=data["reason"], derived=data["derived"],
            start_set=data["start_set"], search=data["search"],
            tolerance=None if tolerance is None else RowTolerance.from_dict(tolerance),
            found=data["found"], derived_witness=data.get("derived-witness"),
            searched_witness=data.get("searched-witness"), plot=data.get("plot"),
        )  # fmt: skip
