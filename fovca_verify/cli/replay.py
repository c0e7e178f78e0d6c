"""``fovca replay``: re-run counterexample files and say whether they reproduced.

One file: its margin now, the stored one, the verdict (``identical``, ``equal within
tolerance``, ``differs``), what changed in its fingerprint, and the outcome. Several files or
a folder (its counterexample files, a corpus or a fuzz output folder; the other ``*.json``
there, ``summary.json`` or ``checkpoint.json``, are named as skipped): one table. Nothing a
file names is imported unless the user allows it (``--allow-import`` naming the same, or
``--trust-file``); every file is read and checked before any runs. ``--against SPEC`` runs
each stored encounter under another controller (the user's fix, typed on the command line,
so imported like any ``--controller``) and says ``fixed`` or ``still violating`` and how far
the margin moved; the files' own controllers are then not imported. A file's Python
requirement is imported only with ``--allow-requirement`` naming it (or ``--trust-file``),
with or without ``--against``.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

from ..errors import Ref
from ..findings.counterexample import Counterexample, json_kind
from ..findings.replay import (
    REPLAY_TOLERANCE,
    ReplayCheck,
    check_against,
    check_replay,
    load_for_replay,
)
from ..findings.triage import fmt_margin
from ..model.law import Controller
from ..model.loading import Consent, ControllerLoadError, controller_from_spec, load_controller
from .common import (
    InputError,
    add_deprecated,
    add_json_option,
    add_param_option,
    add_world_option,
    print_json,
    resolve_world,
    writable_file,
)
from .fuzz import TRUST_HELP

__all__ = [
    "CONTROLLER",
    "HELP",
    "NAME",
    "REQUIREMENT",
    "add_arguments",
    "respelling",
    "run",
    "time_step",
]

NAME = "replay"
CONTROLLER = Ref("controller")
"""What the library's controller errors name (``--controller`` elsewhere)."""
REQUIREMENT = Ref("requirement")
"""What the library's requirement errors name (replay's ``--allow-requirement``)."""
HELP = "re-run counterexample files (or a folder of them); say whether each reproduced"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "files", nargs="+", metavar="FILE", help="counterexample JSON, or a folder of them"
    )
    parser.add_argument(
        "--allow-import",
        metavar="SPEC",
        help="allow importing the controller package.module:name a file names (the same "
        "one; default: only the built-in controllers)",
    )
    add_deprecated(parser, "--controller", "--allow-import", "allow_import")
    parser.add_argument(
        "--allow-requirement",
        metavar="MOD:NAME",
        help="allow importing the Python requirement package.module:name a file names (the "
        "same one; default: none)",
    )
    parser.add_argument(
        "--against",
        metavar="SPEC",
        help="run the stored encounters under this controller instead (paper, baseline2d or "
        "package.module:name, your fix): fixed, still violating, and how far the margin moved "
        "(default: the file's own controller)",
    )
    parser.add_argument("--trust-file", action="store_true", help=f"{TRUST_HELP}; here the "
                        "files' (their controllers' modules)")  # fmt: skip
    add_param_option(parser, "replay takes only dt=SECONDS, the time step the same horizon "
                     "is re-run at, a what-if", "the file's")  # fmt: skip
    add_deprecated(parser, "--dt", "--param dt=SECONDS", "param", convert="dt={}".format,
                   append=True)  # fmt: skip
    add_world_option(parser, "the file's world; other knobs are a what-if, like --param dt=")
    parser.add_argument(
        "--tolerance",
        type=float,
        default=REPLAY_TOLERANCE,
        metavar="REL",
        help="relative tolerance of 'equal within tolerance'",
    )
    parser.add_argument(
        "--plot",
        metavar="PNG",
        help="draw the run to this PNG file: the replayed one (one file; default: no plot); "
        "beside it STEM.sensing.png (who sees whom) and, for a spec or requirement file, "
        "STEM.robustness.png",
    )
    add_json_option(parser)


def _paths(names: list[str]) -> tuple[list[Path], list[Path]]:
    """The files to replay, and the other JSON files of the folders named (skipped)."""
    paths: list[Path] = []
    skipped: list[Path] = []
    for name in names:
        path = Path(name)
        if path.is_dir():
            found = sorted(path.glob("*.json"))
            other = [f for f in found if json_kind(f) == "other"]
            if len(other) == len(found):
                raise InputError(
                    f"{name!r}: a folder without counterexample files (*.json)"
                    + (f"; only {_names(other)}" if other else "")
                )
            paths += [f for f in found if f not in other]
            skipped += other
        else:
            paths.append(path)
    return paths, skipped


def _names(paths: list[Path]) -> str:
    return ", ".join(p.name for p in paths[:6]) + (f" and {len(paths) - 6} more" * (len(paths) > 6))


def time_step(assignments: list[str]) -> float | None:
    """The time step of replay's ``--param dt=SECONDS`` (the last given; None: the file's).

    Replay re-runs a stored encounter, so ``dt`` is the one parameter it takes (another
    would change the encounter, not the way it is run).
    """
    dt = None
    for text in assignments:
        name, sep, value = text.partition("=")
        if not sep or name.strip() != "dt":
            raise InputError(f"--param {text!r}: replay takes only dt=SECONDS (the time step)")
        try:
            dt = float(value)
        except ValueError:
            raise InputError(f"--param {text!r}: dt must be a number of seconds") from None
        if not dt > 0:  # NaN too
            raise InputError(f"--param {text!r}: dt must be > 0")
    return dt


def run(args: argparse.Namespace) -> int:
    args.dt = time_step(args.param)
    if not 0 <= args.tolerance < 1:  # NaN too
        raise InputError(f"--tolerance {args.tolerance}: must be in [0, 1)")
    if args.plot and not args.plot.endswith(".png"):
        raise InputError(f"--plot {args.plot!r}: the file name must end in .png")
    paths, skipped = _paths(args.files)
    table = len(paths) > 1 or Path(args.files[0]).is_dir()
    if args.plot and table:
        raise InputError(f"--plot {args.plot!r}: draws one file's run, not {len(paths)}")
    consent = Consent(
        controller=args.allow_import,
        trust_file=args.trust_file,
        options=("--allow-import", "--trust-file"),
        requirement=args.allow_requirement,
    )
    if args.against:  # the files' controllers are not run: nothing of theirs is imported
        files = [(str(path), Counterexample.load(path)) for path in paths]
    else:
        with respelling("--allow-import"):
            files = [(str(path), load_for_replay(path, consent)) for path in paths]  # all, first
    if args.allow_import and not table and not args.against:
        _check_named(args.allow_import, files[0][1])
    with respelling("--against"):
        against = load_controller(args.against) if args.against else None
    with respelling("--allow-requirement", REQUIREMENT):  # a requirement a file names
        checks = [_check(args, name, cx, consent, against) for name, cx in files]
    if args.plot:
        name, cx = files[0]
        controller = against or controller_from_spec(
            cx.controller, consent, f"counterexample file {name!r}"
        )
        cx.plot(writable_file("--plot", args.plot), controller)
    if args.json:
        print_json([c.to_dict() for c in checks] if table else checks[0].to_dict())
        if skipped:
            print(f"fovca replay: skipped {_names(skipped)} (JSON, not counterexample files)",
                  file=sys.stderr)  # fmt: skip
    elif table:
        _print_table(checks)
        if skipped:
            print(f"skipped    {_names(skipped)} (JSON, not counterexample files)")
    else:
        _print_one(checks[0], files[0][1], args.dt)
    return 1 if any(c.violated for c in checks) else 0


@contextmanager
def respelling(option: str, argument: Ref = CONTROLLER) -> Iterator[None]:
    """A controller (or ``argument``: a requirement) that fails to load names ``option``, the
    flag that chose it here (the library names ``--controller``, ``--requirement``)."""
    try:
        yield
    except InputError as exc:
        if argument not in exc.parts or (
            argument == CONTROLLER and not isinstance(exc, ControllerLoadError)
        ):
            raise
        raise InputError(*(option if part == argument else part for part in exc.parts)) from None


def _check(
    args: argparse.Namespace,
    name: str,
    cx: Counterexample,
    consent: Consent,
    against: Controller | None,
) -> ReplayCheck:
    """Replay one file: under its own controller, or ``--against``'s."""
    world = resolve_world(cx.scenario.world, args.world) if args.world else None
    if against is not None:
        return check_against(cx, name, args.against, against, args.dt, world, consent)
    return check_replay(cx, name, consent, args.dt, args.tolerance, world=world)


def _check_named(spec: str, cx: Counterexample) -> None:
    """``--allow-import`` with one file names that file's import path (replay runs the
    file's)."""
    named = cx.controller.get("import") if isinstance(cx.controller, Mapping) else None
    if named != spec:
        raise InputError(
            f"--allow-import {spec!r}: the file's controller is {cx.controller!r:.100}; "
            "replay runs the file's own (name it, or leave --allow-import out; --against runs "
            "another)"
        )


def _print_one(check: ReplayCheck, cx: Counterexample, dt: float | None) -> None:
    margin = check.margin
    print(
        f"{check.property_name} margin {fmt_margin(margin.value)} "
        f"(stored {fmt_margin(check.stored_margin)})"
    )
    if check.against is not None:
        _print_against(check)
        return
    if check.verdict is None:
        print(f"at dt = {dt or cx.scenario.params.dt:g} (stored dt = {cx.scenario.params.dt:g})"
              ", or in another world (--world): no verdict")  # fmt: skip
    elif check.verdict == "identical":
        print("verdict    identical (the stored margin, bit for bit)")
    else:
        print(f"verdict    {check.verdict} (difference {check.difference:+.3g})")
    if check.verdict != "identical":
        print(f"changed    {check.changed_text()}")
    print(f"outcome    {check.outcome}")
    if margin.time is not None and margin.applied:
        print(f"worst at t = {margin.time:.6g} s, {margin.where}")


def _print_against(check: ReplayCheck) -> None:
    """One file replayed under ``--against``: the stored margin, the new one, the move."""
    moved = f"moved by {check.difference:+.6g}" if math.isfinite(check.difference) else "moved"
    print(f"against    {check.against} (the file's controller: {check.changed[0].stored}), "
          f"{check.steps} steps: the search's horizon")  # fmt: skip
    if check.verdict is None:
        print(f"at dt = {check.dt:g}, or in another world (--world): margins not compared")
    elif check.verdict == "identical":
        print("verdict    identical (the stored margin, bit for bit: this encounter is unchanged)")
    else:
        print(f"verdict    {moved}")
    print(f"outcome    {check.outcome}")
    if check.margin.time is not None and check.margin.applied:
        print(f"worst at t = {check.margin.time:.6g} s, {check.margin.where}")


def _print_table(checks: list[ReplayCheck]) -> None:
    rows = [
        (
            Path(c.file).name,
            fmt_margin(c.stored_margin),
            fmt_margin(c.margin.value),
            c.verdict or f"at dt {c.dt:g}",
            c.outcome,
        )
        for c in checks
    ]
    head = ("file", "stored margin", "margin now", "verdict", "outcome")
    widths = [max(len(r[k]) for r in [head, *rows]) for k in range(len(head))]
    for row in [head, *rows]:
        print("  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip())
    for c in checks:
        if c.against is not None and c.verdict == "moved":
            print(f"{Path(c.file).name}: margin moved by {c.difference:+.6g} under {c.against}")
        elif c.verdict not in (None, "identical"):
            print(f"{Path(c.file).name}: changed {c.changed_text()}")
