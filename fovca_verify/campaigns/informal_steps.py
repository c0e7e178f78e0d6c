"""The campaigns against Prop. 2's informal steps: each spec of
:data:`fovca_verify.symbolic.prop2.searched.STATEMENTS` searched, its record written.

``python -m fovca_verify.campaigns.informal_steps [--out DIR]`` runs each statement's
campaign (:func:`~fovca_verify.campaigns.fuzz.fuzz`, as ``fovca fuzz --spec S --space pair
[--min-gap G --max-gap H] --method M --seed K --budget N`` does, on the paper's law at the
paper's values) and writes, for each, ``<stem>.json`` (the
:class:`~fovca_verify.symbolic.prop2.searched.SearchRecord`) and, when a counterexample was
found, ``<stem>.witness.json`` (the first counterexample file, replayable with ``fovca
replay``) into ``DIR`` (default: the records the ledger reads). The result depends on the
statement, its seed and budget only, never on the commit or the machine.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path

from ..files import write_json
from ..model.law import Controller, PaperLaw
from ..model.loading import controller_spec
from ..model.params import Params
from ..requirements.property import RequirementProperty
from ..requirements.stl import parse_spec
from ..search.spaces import make_space
from ..symbolic.prop2.searched import RECORDS, STATEMENTS, SearchedStatement, SearchRecord
from .fuzz import FuzzConfig, fuzz

__all__ = ["attack", "main", "record_all"]


def attack(
    s: SearchedStatement,
    out: Path,
    law: Controller = PaperLaw(),
    params: Params = Params(),
    budget: int | None = None,
) -> SearchRecord:
    """Search ``s``'s spec on ``law`` at ``params``; write its record and witness into ``out``.

    Parameters
    ----------
    s
        The statement (its spec, space, method, seed and budget).
    out
        The directory of the record ``<stem>.json`` and witness ``<stem>.witness.json``.
    law, params
        The controller and parameters searched (default: the paper's).
    budget
        Simulations; default the statement's (another budget makes a record the ledger does
        not take for the statement's).

    Returns
    -------
    SearchRecord
        What was found, as written.
    """
    config = FuzzConfig(
        space=make_space(s.space, base=params, **dict(s.space_options)),
        controller=law,
        controller_spec=controller_spec(law),
        property=RequirementProperty(spec=parse_spec(s.spec)),
        method=s.method,
        budget=s.budget if budget is None else budget,
        seed=s.seed,
        max_reports=1,
        triage=False,
    )
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as scratch:
        summary = fuzz(config, Path(scratch))
        witness = None
        if summary.counterexamples:
            witness = f"{s.stem}.witness.json"
            shutil.copyfile(Path(scratch) / summary.counterexamples[0], out / witness)
    record = SearchRecord(
        step=s.step,
        spec=s.spec,
        space=s.space,
        space_options=dict(s.space_options),
        method=s.method,
        seed=s.seed,
        budget=config.budget,
        controller=config.controller_spec,
        params=params.to_dict(),
        simulations=summary.simulations,
        best_margin=summary.best_margin,
        first_counterexample_at=summary.first_counterexample_at,
        witness=witness,
    )
    stale = out / f"{s.stem}.witness.json"
    if witness is None and stale.exists():
        stale.unlink()  # a witness of an earlier search would not be this record's
    write_json(out / f"{s.stem}.json", record.to_dict())
    return record


def record_all(out: Path = RECORDS) -> list[SearchRecord]:
    """:func:`attack` every statement at its own budget; the records the ledger reads."""
    return [attack(s, out) for s in STATEMENTS]


def main(argv: list[str] | None = None) -> int:
    """Run every campaign and print one line per statement."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=RECORDS, help="default: the ledger's records")
    args = parser.parse_args(argv)
    for record in record_all(args.out):
        found = f"witness {record.witness}" if record.witness else "nothing found"
        print(f"{record.step}: {record.simulations} simulations, best margin "
              f"{record.best_margin}, {found}")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
