"""The CLI's vocabulary: each flag, its one meaning and metavar, and the commands that take it.

A flag means one thing in every command: its help starts with the same clause (its
*meaning*, the text before the first ``; ``, `` (`` or ``: ``; what follows is the command's
detail and default) and it has one metavar. A deprecated spelling (its help suppressed) is
not part of the vocabulary. :func:`table` renders the vocabulary as the reStructuredText
table of ``docs/cli.rst``; ``python -m fovca_verify.cli.vocabulary`` prints it, and a test
fails when the two differ.
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Iterator
from dataclasses import dataclass

__all__ = ["Word", "commands", "meaning", "table", "words"]

_CLAUSE = re.compile(r"; | \(|: ")


@dataclass(frozen=True)
class Word:
    """One flag of the vocabulary.

    Parameters
    ----------
    flag : str
        The flag, e.g. ``--budget``.
    meanings : tuple of str
        Its meaning in each command that takes it (one when the vocabulary holds).
    metavars : tuple of str
        Its metavar in each command (``-`` for a switch; one when the vocabulary holds).
    commands : tuple of str
        The commands that take it (``reproduce envelopes`` for a figure of ``reproduce``).
    """

    flag: str
    meanings: tuple[str, ...]
    metavars: tuple[str, ...]
    commands: tuple[str, ...]


def meaning(help_text: str) -> str:
    """The meaning of a flag from its help: the first clause, spaces normalised."""
    first = _CLAUSE.split(" ".join(help_text.split()), maxsplit=1)[0]
    return first.strip()


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def commands(parser: argparse.ArgumentParser) -> Iterator[tuple[str, argparse.ArgumentParser]]:
    """Every command of the ``fovca`` ``parser`` that takes options, with its parser (each
    figure of ``reproduce`` is one)."""
    for name, sub in _subparsers(parser).items():
        nested = _subparsers(sub)
        if nested:
            yield from ((f"{name} {figure}", p) for figure, p in nested.items())
        else:
            yield name, sub


def _shown(parser: argparse.ArgumentParser) -> Iterator[argparse.Action]:
    for action in parser._actions:
        hidden = action.help is argparse.SUPPRESS or isinstance(action, argparse._HelpAction)
        if action.option_strings and not hidden:
            yield action


def words(parser: argparse.ArgumentParser) -> list[Word]:
    """The vocabulary of the ``fovca`` ``parser``, one :class:`Word` per flag, sorted."""
    seen: dict[str, list[tuple[str, str, str]]] = {}
    for name, sub in commands(parser):
        for action in _shown(sub):
            metavar = "-" if action.nargs == 0 else str(action.metavar or action.dest.upper())
            entry = (name, meaning(action.help or ""), metavar)
            seen.setdefault(action.option_strings[-1], []).append(entry)
    return [
        Word(flag, tuple(dict.fromkeys(m for _, m, _ in uses)),
             tuple(dict.fromkeys(v for _, _, v in uses)), tuple(c for c, _, _ in uses))
        for flag, uses in sorted(seen.items())
    ]  # fmt: skip


def _commands_text(names: tuple[str, ...]) -> str:
    """``reproduce envelopes, reproduce all`` as ``reproduce (envelopes, all)``."""
    out: dict[str, list[str]] = {}
    for name in names:
        head, _, figure = name.partition(" ")
        out.setdefault(head, []).extend([figure] if figure else [])
    return ", ".join(f"{h} ({', '.join(f)})" if f else h for h, f in out.items())


def table(parser: argparse.ArgumentParser) -> str:
    """The vocabulary as a reStructuredText list-table (flag, meaning, metavar, commands)."""
    lines = [
        ".. list-table::",
        "   :header-rows: 1",
        "   :widths: 20 45 10 25",
        "",
        "   * - flag",
        "     - meaning",
        "     - metavar",
        "     - commands",
    ]
    for word in words(parser):
        lines += [
            f"   * - ``{word.flag}``",
            f"     - {' | '.join(word.meanings)}",
            f"     - {' | '.join(f'``{m}``' if m != '-' else '(switch)' for m in word.metavars)}",
            f"     - {_commands_text(word.commands)}",
        ]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    from . import build_parser

    print(table(build_parser()), end="")
