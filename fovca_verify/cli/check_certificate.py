"""``fovca check-certificate FILE``: re-check one certificate with the trusted checker."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..files import load_json_file
from .common import InputError

__all__ = [
    "HELP",
    "NAME",
    "REQUIRED",
    "add_arguments",
    "run",
]

NAME = "check-certificate"
HELP = (
    "re-check a certificate written by fovca prove --out DIR (exit 0 valid, "
    "1 invalid, 2 unreadable or malformed)"
)
REQUIRED = ("obligation", "function", "variables", "root", "params", "tree")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", type=Path, help="a certificate JSON file (DIR/<id>.json)")


def _shape(data: Any) -> dict[str, Any]:
    if not isinstance(data, dict):
        raise InputError("not a JSON object")
    missing = [key for key in REQUIRED if key not in data]
    if missing:
        raise InputError(f"missing field {missing[0]!r} (a certificate has {', '.join(REQUIRED)})")
    return data


def run(args: argparse.Namespace) -> int:
    from ..symbolic.checker import check

    try:
        data = load_json_file(args.file, "certificate", InputError, _shape)
    except InputError:
        raise
    except (ValueError, RecursionError) as exc:  # a NUL in the path; JSON nested too deep
        raise InputError(f"certificate {str(args.file)!r}: cannot be read ({exc})") from None
    result = check(data)
    if result.valid:
        print(f"valid: {data['obligation']}: {result.leaves} leaves checked")
        return 0
    print(f"invalid: {data['obligation']}: {result.reason}")
    return 1
