"""``fovca prove``: the proof ledger of Propositions 1 and 2, one obligation a line."""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path
from typing import Any

from .common import (
    InputError,
    add_deprecated,
    add_json_option,
    add_param_option,
    print_json,
    resolve_params,
)

__all__ = [
    "HELP",
    "NAME",
    "add_arguments",
    "run",
]

NAME = "prove"
HELP = (
    "check the proof obligations of Props. 1-2 (exit 1 if any is refuted); with --param, "
    "check the hypotheses and the propositions for those values"
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_param_option(parser)
    add_json_option(parser)
    parser.add_argument(
        "--out",
        metavar="DIR",
        type=Path,
        help="output directory: DIR/<id>.json, the certificate of every certified obligation "
        "(check: fovca check-certificate; default: none written)",
    )
    add_deprecated(parser, "--certificates", "--out", "out", type=Path)


def _table(rows: list[tuple[str, str, str, str]], width: int) -> str:
    heads = ("id", "equations", "status", "evidence")
    w = [max(len(h), *(len(r[k]) for r in rows)) for k, h in enumerate(heads[:3])]
    room = max(width - sum(w) - 6, 40)
    lines = ["  ".join(h.ljust(n) for h, n in zip(heads[:3], w, strict=True)) + "  evidence"]
    for row in rows:
        evidence = row[3] if len(row[3]) <= room else row[3][: room - 3] + "..."
        cells = "  ".join(c.ljust(n) for c, n in zip(row[:3], w, strict=True))
        lines.append(f"{cells}  {evidence}")
    return "\n".join(lines)


def _counts(counts: dict[str, int]) -> str:
    return ", ".join(f"{n} {s}" for s, n in counts.items())


def run(args: argparse.Namespace) -> int:
    from ..model.params import Params
    from ..symbolic import any_refuted, ledger
    from ..symbolic.obligation import count_statuses

    params = resolve_params(Params(), args.param) if args.param else None
    entries = ledger(params)
    if args.out is not None:
        _write_certificates(entries, args.out)
    if args.json:
        print_json([e.to_dict() for e in entries])
    else:
        # On a terminal the evidence is cut to the width; piped, every line is whole.
        width = shutil.get_terminal_size().columns if sys.stdout.isatty() else 0
        rows = []
        for e in entries:
            rows.append((e.id, e.equations, str(e.status), e.evidence))
            # sub-obligations indented under their statement; a cross-check says so
            rows += [(f"  {e.id}/{s.name}", "", str(s.status),
                      ("" if s.rests else "(cross-check) ") + s.text) for s in e.steps]  # fmt: skip
            rows += [(f"  {e.id} <- {k}", "", v, "rests on it") for k, v in e.rests_on.items()]
        print(_table(rows, width if width > 100 else 1_000_000))
        counts, steps = count_statuses(entries), count_statuses(entries, steps=True)
        print(f"summary: {_counts(counts)}; sub-obligations: {_counts(steps)}")
    return 1 if any_refuted(entries) else 0


def _write_certificates(entries: list[Any], directory: Path) -> None:
    """Each certified entry's certificate, atomically; a note names those that have none.

    A file ``<id>.json`` of an obligation not certified in this run is removed: a stale
    certificate (from other ``--param`` values) must not sit beside fresh ones.
    """
    from ..symbolic.certificate import Certificate, write_certificate
    from ..symbolic.obligation import Status

    if directory.exists() and not directory.is_dir():
        raise InputError(f"--out {str(directory)!r}: exists and is not a directory")
    written, missing, removed = [], [], []
    try:
        for entry in entries:
            cert = entry.details.get("certificate")
            if entry.status is Status.CERTIFIED and isinstance(cert, Certificate):
                written.append(write_certificate(cert, directory).name)
                continue
            if entry.status is Status.CERTIFIED:
                missing.append(entry.id)
            stale = directory / f"{entry.id}.json"
            if stale.is_file():
                stale.unlink()
                removed.append(stale.name)
    except OSError as exc:
        raise InputError(f"--out {str(directory)!r}: {exc}") from None
    note = f"; certified without a certificate: {', '.join(missing)}" if missing else ""
    note += f"; removed stale {', '.join(removed)}" if removed else ""
    sys.stderr.write(f"wrote {len(written)} certificates to {directory}{note}\n")
