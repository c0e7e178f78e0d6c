"""The ``fovca`` command. Exit codes: 0 all held, 1 something failed, 2 bad usage or input,
3 the environment failed (disk, scheduler, workers, memory)."""

from __future__ import annotations

import argparse
import shlex
import sys
from collections.abc import Sequence
from contextlib import nullcontext
from pathlib import Path
from typing import NoReturn

from ..campaigns.checkpoint import holds_progress
from ..errors import EnvironmentFault, FovcaError
from ..interrupts import Terminated, sigterm_unwinds
from . import (
    bench,
    check_certificate,
    envelope,
    fuzz,
    mutants,
    prove,
    replay,
    reproduce,
    risk,
    simulate,
    verify,
)
from .common import DEPRECATION_NOTES, HelpFormatter, flag

__all__ = [
    "DESCRIPTION",
    "EPILOG",
    "SUBCOMMANDS",
    "build_parser",
    "continuation",
    "main",
    "one_line",
    "resume_command",
    "version_text",
]

DESCRIPTION = """\
Formal verification and property testing of the paper's collision-avoidance law.

Start with: fovca verify --out DIR (the proof ledger, then every campaign, one report).
Each command has its own help: fovca COMMAND --help."""

EPILOG = """\
exit codes: 0 everything held, 1 something failed (a refuted claim, a counterexample),
2 bad usage or input (one line on stderr naming the flag, the value and the rule),
3 the environment failed: disk full, output directory read-only or gone, scheduler or
every worker lost, memory refused (one line: what failed, what was kept, the command
that continues)."""

SUBCOMMANDS = (verify, simulate, prove, check_certificate, fuzz, replay, mutants, bench, reproduce,
               envelope, risk)  # fmt: skip


def one_line(text: str) -> str:
    """``text`` with its control characters escaped (a user's value may hold a newline)."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (``fovca: error: ...``) and exit code 2."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"{self.prog}: error: {one_line(message)} (see {self.prog} --help)\n")
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    """The ``fovca`` parser: one subcommand per module of :data:`SUBCOMMANDS`."""
    parser = _Parser(
        prog="fovca",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="store_true", help="print the version and exit")
    parser.add_argument(
        "--verbose", action="store_true", help="with --version: Python's and every library's"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in SUBCOMMANDS:
        command = sub.add_parser(
            module.NAME, help=module.HELP, description=module.HELP, formatter_class=HelpFormatter
        )
        module.add_arguments(command)
        command.set_defaults(run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``fovca ARGV``; the exit code (an error of the family is one line, exit 2; an
    :class:`~fovca_verify.errors.EnvironmentFault` one line, exit 3)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.version:
        sys.stdout.write(version_text(args.verbose))
        return 0
    if args.command is None:
        parser.error("the following arguments are required: COMMAND")
    code = _run(args, argv)
    if code != 2:  # an input error is one line: the old spellings' notes are not shown with it
        for note in getattr(args, DEPRECATION_NOTES, None) or []:
            sys.stderr.write(note + "\n")
    return code


def _run(args: argparse.Namespace, argv: Sequence[str] | None) -> int:
    """The parsed command, run; its exit code (the errors of :func:`main`'s rule)."""
    # the long commands that resume, and reproduce envelopes (all: its figures run unchecked)
    # and risk with crude Monte Carlo (the adaptive estimators' state is OpenTURNS')
    resumable = (
        hasattr(args, "resume")
        and getattr(args, "figure", "envelopes") == "envelopes"
        and getattr(args, "estimator", "crude") == "crude"
    )
    try:
        with sigterm_unwinds() if resumable else nullcontext():
            code: int = args.run(args)
    except EnvironmentFault as exc:
        then = continuation(exc, args, list(sys.argv[1:] if argv is None else argv), resumable)
        sys.stderr.write(f"fovca {args.command}: environment failed: {one_line(str(exc) + then)}\n")
        return 3
    except FovcaError as exc:
        sys.stderr.write(f"fovca {args.command}: error: {one_line(exc.render(flag))}\n")
        return 2
    except (KeyboardInterrupt, Terminated) as exc:
        what = "terminated" if isinstance(exc, Terminated) else "interrupted"
        argv_now = list(sys.argv[1:] if argv is None else argv)
        folder = getattr(args, "resume", None) or getattr(args, "out", None)
        again = ""
        if resumable and folder and holds_progress(Path(folder)):
            again = f"; continue with: {resume_command(argv_now, folder)}"
        elif resumable and folder:  # stopped before its first checkpoint: nothing to resume
            again = f"; nothing to resume in {folder} yet: run it again"
        sys.stderr.write(f"fovca {args.command}: {what}{again}\n")
        return 143 if isinstance(exc, Terminated) else 130
    return code


def version_text(verbose: bool) -> str:
    """``fovca-verify X``; verbose: one line per library in use, ``name version``."""
    from .. import __version__
    from ..libraries import versions

    if not verbose:
        return f"fovca-verify {__version__}\n"
    found = versions()
    width = max(map(len, found))
    return "".join(f"{name:<{width}}  {version}\n" for name, version in found.items())


def continuation(
    fault: EnvironmentFault, args: argparse.Namespace, argv: list[str], resumable: bool
) -> str:
    """The end of a fault's line: the command that continues the run once the machine is
    fixed (``--resume DIR`` in place of ``--out DIR`` when a checkpoint was kept)."""
    if not fault.retry:
        return ""
    words = [str(word) for word in argv]
    folder = getattr(args, "resume", None) or getattr(args, "out", None)
    if not resumable or fault.resumable is False or folder is None:
        return f"; once fixed, run again: {shlex.join(['fovca', *words])}"
    return f"; continue with: {resume_command(words, folder)}"


def resume_command(argv: list[str], folder: object) -> str:
    """``fovca ARGV`` with ``--out DIR`` (and ``--resume DIR``) replaced by ``--resume
    FOLDER``: the command that continues an interrupted run in ``folder``."""
    kept, skip = [], False
    for word in map(str, argv):  # drop --out DIR (and --resume DIR), then name the folder once
        if skip:
            skip = False
        elif word in ("--out", "--resume"):
            skip = True
        elif not word.startswith(("--out=", "--resume=")):
            kept.append(word)
    return shlex.join(["fovca", *kept, "--resume", str(folder)])
