"""Pieces shared by the ``fovca`` subcommands: the help format and the option builders.

The grammar every subcommand follows: a flag that may name several things is singular and
repeatable (``--property P --property Q``), one that names one thing is singular; metavars
are upper case and say what a value is; every help line ends with the default (``default:``
the value, or what happens without the flag). ``--out DIR`` is the one rule for output: the
directory a command writes into, created if need be; required, unless the command resumes
(``--resume DIR`` is then the directory) or names its default.

The library's errors name its arguments (``param``, ``workers``); :func:`flag` is how the CLI
names them, so a user reads the flag they typed.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from ..campaigns.runner import LOST_AFTER, ExecutorChoice, Pool
from ..campaigns.timebudget import Estimate, duration
from ..engines.compiled import runs_on_kernel
from ..errors import InputError
from ..model.batched_law import is_batched
from ..model.law import Controller
from ..model.loading import load_controller
from ..model.params import Params, params_with
from ..model.world import World, world_with
from ..requirements.property import RequirementProperty
from ..requirements.python import load_requirement
from ..requirements.stl import parse_spec
from ..search.spaces import SearchSpace

__all__ = [
    "CONTROLLER_HELP",
    "DEPRECATION_NOTES",
    "FLAGS",
    "MAX_BUDGET",
    "MAX_RUNS",
    "MAX_STEPS",
    "Deprecated",
    "HelpFormatter",
    "InputError",
    "add_choice_option",
    "add_control_points_option",
    "add_controller_option",
    "add_deprecated",
    "add_executor_options",
    "add_json_option",
    "add_out_option",
    "add_param_option",
    "add_requirement_options",
    "add_seed_option",
    "add_time_option",
    "add_world_option",
    "budget_or_time",
    "chosen_requirement",
    "count",
    "flag",
    "load_controller",
    "make_pool",
    "plain_callable",
    "print_json",
    "resolve_params",
    "resolve_world",
    "say_estimate",
    "seconds",
    "seed",
    "split_names",
    "writable_file",
]


FLAGS = {
    "budget_per_cell": "--budget-per-cell",
    "control_points": "--control-points",
    "controller": "--controller",
    "disturbance": "--disturbance",
    "event": "--event",
    "executor": "--executor",
    "fleet": "--fleet",
    "interpolation": "--interpolation",
    "max_gap": "--max-gap",
    "method": "--method",
    "min_gap": "--min-gap",
    "model": "--model",
    "mutant": "--mutant",
    "out": "--out",
    "param": "--param",
    "property_name": "--property",
    "resume": "--resume",
    "search_param": "--search-param",
    "shared_destination": "--shared-destination",
    "sobol": "--sobol",
    "space": "--space",
    "steps": "--steps",
    "workers": "--workers",
    "world": "--world",
    "x": "--x",
    "y": "--y",
}
"""The flag of each library argument that an error may name."""


def flag(argument: str) -> str:
    """The CLI's name for the library's ``argument`` (itself when no flag gives it)."""
    return FLAGS.get(argument, argument)


class HelpFormatter(argparse.HelpFormatter):
    """argparse's help, with ``(default: X)`` after every option that has a default value.

    An option whose help already says ``default`` (what happens without it) is left as it
    is, and so are switches (``store_true``) and repeatables that start empty.
    """

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        unset = action.default is None or action.default is argparse.SUPPRESS
        if "default" in text or unset or action.default == []:
            return text
        if not action.option_strings or action.nargs == 0:  # a positional, a switch
            return text
        return f"{text} (default: %(default)s)"


def add_param_option(
    parser: argparse.ArgumentParser, only: str = "", default: str = "the paper's values"
) -> None:
    """``--param NAME=VALUE``, repeatable; ``only``: the command's restriction."""
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a parameter of the paper's law"
        + (f"; {only}" if only else " (radians, or suffix deg), e.g. alpha_s=100deg")
        + f"; repeatable (default: {default})",
    )


def add_world_option(
    parser: argparse.ArgumentParser, default: str = "the paper's ideal world"
) -> None:
    parser.add_argument(
        "--world",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a disturbance or imperfection knob (docs/model.md), e.g. latency=0.1, "
        f"wind=0.05,0,0, modes=avoid,straight; repeatable (default: {default})",
    )


def add_control_points_option(
    parser: argparse.ArgumentParser, default: int, which: str = ""
) -> None:
    """``--control-points K``: the points that parameterise each adversarial signal
    (``which``: the command's signals)."""
    here = f"; here {which}" if which else ""
    parser.add_argument(
        "--control-points",
        type=count(1000),
        default=default,
        metavar="K",
        help=f"control points per adversarial signal{here} (default: {default})",
    )


CONTROLLER_HELP = "the controller: paper, baseline2d, or your own package.module:name"
"""The meaning of ``--controller`` (every command that runs a controller)."""


def add_controller_option(
    parser: argparse.ArgumentParser | argparse._ArgumentGroup,
    default: str | None = "paper",
    on_resume: str | None = None,
) -> None:
    """``--controller SPEC``; ``on_resume``: whose controller ``--resume`` takes without it."""
    then = f"; on --resume, {on_resume}" if on_resume else ""
    parser.add_argument("--controller", default=default, metavar="SPEC",
                        help=f"{CONTROLLER_HELP} (default: paper{then})")  # fmt: skip


def add_requirement_options(parser: argparse.ArgumentParser, use: str) -> None:
    """``--spec FORMULA``, ``--spec-file FILE`` or ``--requirement MOD:NAME`` (one of them): a
    user's requirement as the command's property; ``use``: what the command does with it."""
    own = parser.add_mutually_exclusive_group()
    own.add_argument("--spec", metavar="FORMULA", help="an STL formula over the run's signals: "
                     f"{use} (docs/requirements.md; default: none)")  # fmt: skip
    own.add_argument(
        "--spec-file", metavar="FILE", help="the same, the formula read from FILE (default: none)"
    )
    own.add_argument(
        "--requirement", metavar="MOD:NAME", help="the same, for a Python requirement "
        "(@fovca_verify.requirement) by import path (default: none)"
    )  # fmt: skip


def chosen_requirement(
    args: argparse.Namespace, spaces: Iterable[SearchSpace], controller: Controller
) -> RequirementProperty | None:
    """The requirement of ``--spec``, ``--spec-file`` or ``--requirement`` (None: none given),
    checked against every space's fleet and ``dt`` and tried on the first space's centre: a
    faulty requirement is one line, exit 2, before anything is written."""
    if args.spec is None and args.spec_file is None and args.requirement is None:
        return None
    if args.requirement is not None:
        prop = RequirementProperty(python=load_requirement(args.requirement))
    else:
        text = args.spec
        if args.spec_file is not None:
            try:
                text = Path(args.spec_file).read_text(encoding="utf-8").strip()
            except (OSError, UnicodeDecodeError) as exc:
                raise InputError(
                    f"--spec-file {args.spec_file!r}: cannot be read ({exc})"
                ) from None
        prop = RequirementProperty(spec=parse_spec(text))
    first = None
    for space in spaces:
        centre = space.decode(np.full((1, space.dim), 0.5))
        prop.check(int(centre.q0.shape[1]), centre.params[0].dt)
        first = centre if first is None else first
    if first is not None:
        prop.batch_margins(first, controller)
    return prop


def add_choice_option(
    parser: argparse.ArgumentParser | argparse._ArgumentGroup,
    flag: str,
    choices: list[str],
    default: str | None = None,
    help: str = "",
    repeatable: bool = False,
    unset: str | None = None,
) -> None:
    """``--NAME VALUE`` with ``VALUE`` one of ``choices``; ``repeatable`` appends to a list.

    The metavar is the flag's name in upper case and the help lists the choices, so a long
    list does not stretch the usage line. ``unset`` says what happens without the flag when
    there is no ``default``.
    """
    name = flag.removeprefix("--")
    text = f"{help}; one of {', '.join(choices)}" if help else f"one of {', '.join(choices)}"
    parser.add_argument(
        flag,
        action="append" if repeatable else "store",
        default=default,
        choices=choices,
        metavar=name.upper().replace("-", "_"),
        help=text
        + ("; repeatable" if repeatable else "")
        + (f" (default: {unset})" if unset else ""),
    )


def add_seed_option(parser: argparse.ArgumentParser, detail: str = "") -> None:
    """``--seed SEED`` (``detail``: how the command uses it, after the meaning)."""
    parser.add_argument("--seed", type=seed, default=0, metavar="SEED",
                        help="random seed" + (f"; {detail}" if detail else ""))  # fmt: skip


def add_json_option(parser: argparse.ArgumentParser, what: str = "") -> None:
    """``--json``: print the result as JSON (``what``: which, e.g. the file it equals)."""
    parser.add_argument(
        "--json",
        action="store_true",
        help="print the result as JSON" + (f": {what}" if what else ""),
    )


def add_out_option(
    parser: argparse.ArgumentParser, default: str | None = None, resumes: bool = True
) -> None:
    """``--out DIR`` (the module docstring's rule): required unless ``default`` is given."""
    where = f"default: {default}" if default else "required" + (", or --resume DIR" * resumes)
    parser.add_argument("--out", metavar="DIR", help=f"output directory ({where})")


DEPRECATION_NOTES = "deprecation_notes"
"""Where :class:`Deprecated` leaves its lines on the parsed namespace: ``fovca`` prints them
once the command has run, unless it ended on an input error (then its one line stands alone)."""


class Deprecated(argparse.Action):
    """An old spelling of a flag, kept for one release: it sets what the new flag sets and
    leaves one line naming the new one (:data:`DEPRECATION_NOTES`); hidden from ``--help``."""

    def __init__(self, option_strings: list[str], dest: str, new: str = "",
                 convert: Callable[[Any], Any] | None = None, append: bool = False,
                 **kwargs: Any) -> None:  # fmt: skip
        kwargs.update(default=argparse.SUPPRESS, help=argparse.SUPPRESS)
        super().__init__(option_strings, dest, **kwargs)
        self.new, self.convert, self.append = new, convert, append

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:  # fmt: skip
        notes = getattr(namespace, DEPRECATION_NOTES, None) or []
        note = f"fovca: {option_string} is deprecated; use {self.new}"
        setattr(namespace, DEPRECATION_NOTES, [*notes, note])
        value = self.convert(values) if self.convert else values
        if self.append:
            value = [*(getattr(namespace, self.dest, None) or []), value]
        setattr(namespace, self.dest, value)


def add_deprecated(
    parser: argparse.ArgumentParser | argparse._ArgumentGroup,
    old: str,
    new: str,
    dest: str,
    **kwargs: Any,
) -> None:
    """``old``, the deprecated spelling of ``new`` (which stores into ``dest``); ``kwargs``
    as for :class:`Deprecated` and ``add_argument`` (``type``, ``nargs``, ``convert``)."""
    parser.add_argument(old, action=Deprecated, dest=dest, new=new, **kwargs)


def split_names(flag: str, given: list[str], known: Iterable[str]) -> list[str]:
    """The names of a repeatable ``flag``, each value also split at commas; InputError on one
    that is not ``known`` (naming the flag, the value and the choices)."""
    known = list(known)
    names = [name for text in given for name in text.split(",") if name]
    for name in names:
        if name not in known:
            raise InputError(f"{flag} {name!r}: unknown; choose from {', '.join(known)}")
    return names


def seed(text: str) -> int:
    """An argparse type: a whole number >= 0 (numpy's seed sequences take no negatives)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"invalid seed {text!r}: expected a whole number"
        ) from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"invalid seed {value}: must be >= 0")
    return value


MAX_BUDGET = 10**12
"""Simulations one search may be given (years on one core; a bigger study is several seeds)."""
MAX_STEPS = 10**6
"""Steps per simulation (14 hours of flight at the paper's dt; a trace is kept per finding)."""
MAX_RUNS = 10**6
"""Fig. 6 encounters (held in memory at once)."""


def count(limit: int) -> Callable[[str], int]:
    """An argparse type: a whole number in ``[1, limit]``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid int value: {text!r}") from None
        if value < 1:
            raise argparse.ArgumentTypeError(f"{value}: must be >= 1")
        if value > limit:
            raise argparse.ArgumentTypeError(f"{value}: must be <= {limit:,}")
        return value

    return parse


def seconds(most: float = math.inf) -> Callable[[str], float]:
    """An argparse type: a finite number of seconds, > 0 and at most ``most``."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid number of seconds: {text!r}") from None
        if not math.isfinite(value) or value <= 0:
            raise argparse.ArgumentTypeError(f"{text}: must be a number of seconds > 0")
        if value > most:
            raise argparse.ArgumentTypeError(f"{text}: must be at most {most:g} seconds")
        return value

    return parse


def add_time_option(
    parser: argparse.ArgumentParser, counts: str = "--budget", default: str = "none, a count"
) -> None:
    """``--time SECONDS``: the alternative to ``counts`` (giving both is one error line)."""
    parser.add_argument(
        "--time",
        type=seconds(),
        metavar="SECONDS",
        help=f"search for about this long instead of a count: a short probe measures the "
        f"throughput and picks the count, recorded so that {counts} N replays it "
        f"(default: {default})",
    )


def budget_or_time(args: argparse.Namespace, counts: str = "--budget") -> None:
    """Refuse ``counts`` and ``--time`` together (one line, exit 2)."""
    value = getattr(args, counts.removeprefix("--").replace("-", "_"))
    if value is not None and args.time is not None:
        raise InputError(f"{counts} {value} and --time {args.time:g}: give one or the other")


def add_executor_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--workers",
        type=int,
        metavar="K",
        help="local worker processes; 1 runs in this process (default: one per CPU)",
    )
    parser.add_argument(
        "--executor",
        metavar="SPEC",
        help="the executor: dask-local:K (start a local Dask cluster of K workers) or "
        "dask://HOST:PORT "
        "(default: local processes, see --workers)",
    )
    parser.add_argument(
        "--lost-after",
        type=seconds(86400.0),
        default=LOST_AFTER,
        metavar="SECONDS",
        help="a Dask scheduler unreachable, or no live worker, for this long stops the run "
        "(exit 3; --resume continues it)",
    )


def writable_file(flag: str, path: str) -> Path:
    """``path`` as a file that can be written: its folder exists and is writable (else
    InputError, exit 2: the user's path); a write that fails later is the machine's (exit 3)."""
    folder = Path(path).parent
    if not folder.is_dir() or not os.access(folder, os.W_OK):
        raise InputError(f"{flag} {path!r}: cannot be written (no writable folder {str(folder)!r})")
    return Path(path)


def make_pool(args: argparse.Namespace) -> Pool:
    """The pool of ``--workers`` / ``--executor`` / ``--lost-after`` (ExecutorError on a bad
    value)."""
    return Pool(ExecutorChoice.parse(args.executor, args.workers), args.lost_after)


def resolve_params(base: Params, assignments: list[str]) -> Params:
    """``base`` with the ``--param`` assignments applied."""
    return params_with(base, assignments)


def resolve_world(base: World, assignments: list[str]) -> World:
    """``base`` with the ``--world`` assignments applied."""
    return world_with(base, assignments)


def print_json(data: Any) -> None:
    json.dump(data, sys.stdout, indent=2, allow_nan=False, default=str)
    sys.stdout.write("\n")


def plain_callable(controller: Controller) -> bool:
    """Whether ``controller`` is called once per encounter (neither batched nor compiled)."""
    return not (is_batched(controller) or runs_on_kernel(controller))


def say_estimate(
    command: str,
    estimate: Estimate,
    name: str,
    work: str,
    batched: bool,
    on_top: str = "shrinking and triage",
) -> None:
    """Print, on stderr before the work starts, how long a probe says ``work`` will take.

    ``name`` is the controller's; ``batched``: it already runs a batch per call (or on the
    kernel), so only ``--time`` is suggested when the estimate is long; ``on_top``: what the
    estimate leaves out.
    """
    line = (
        f"fovca {command}: a {estimate.probe_seconds:.1f} s probe ran {name} at "
        f"{estimate.rate:.3g} simulations/s: {work} ({estimate.simulations} simulations) "
        f"will take about {duration(estimate.seconds)} of search, {on_top} on top"
    )
    if estimate.long:
        line += "; that is long: --time SECONDS bounds it (a probe picks the count)"
        if not batched:
            line += (
                ", and the batched form (@fovca_verify.batched, docs/controller.md) runs a "
                "whole batch of encounters per call"
            )
    print(line, file=sys.stderr, flush=True)
