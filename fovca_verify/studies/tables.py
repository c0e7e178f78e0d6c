"""The output shared by the figure studies: the claims table, the CSV dialect and summary JSON."""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import files
from ..files import JSONObject

__all__ = [
    "Claim",
    "claims_markdown",
    "csv_text",
    "requirement_words",
    "write_json",
]


@dataclass(frozen=True)
class Claim:
    """One row of a claims table: what the paper says, what we measured, whether it agrees."""

    claim: str
    paper: str
    measured: str
    agrees: bool | None
    """True / False; None when the paper gives no number to compare with."""


def claims_markdown(title: str, claims: Sequence[Claim], notes: Sequence[str]) -> str:
    """The "paper claims | we measured" table with its notes."""
    verdict = {True: "yes", False: "**no**", None: "—"}
    lines = [
        f"# {title}",
        "",
        "| claim | paper claims | we measured | agrees |",
        "|---|---|---|---|",
        *[f"| {c.claim} | {c.paper} | {c.measured} | {verdict[c.agrees]} |" for c in claims],
        "",
        "Notes (our reading of what the paper leaves open, and why results may differ):",
        "",
        *[f"- {n}" for n in notes],
    ]
    return "\n".join(lines) + "\n"


def requirement_words(record: JSONObject) -> str:
    """A user's requirement as a report names it, from its record
    (:meth:`~fovca_verify.requirements.property.RequirementProperty.record`): the spec's text
    and ``sha256``, or the Python requirement's import path."""
    if "spec" in record:
        return f"spec `{record['spec']}` (sha256 `{record['sha256']}`)"
    return f"Python requirement `{record.get('import')}`"


def csv_text(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """The rows as CSV under ``header``; floats as ``repr`` so they read back exactly."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([repr(v) if isinstance(v, float) else v for v in row])
    return buffer.getvalue()


def write_json(path: Path, data: JSONObject) -> None:
    """Write a study's ``summary.json`` atomically (NaN refused, paths as strings)."""
    files.write_json(path, data, default=str)
