"""One CLI vocabulary: a flag means one thing, with one metavar, in every command; the table
of docs/cli.rst is the parsers'; every old spelling still works, says so once, and is hidden."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import pytest

from fovca_verify.cli import build_parser
from fovca_verify.cli.common import DEPRECATION_NOTES
from fovca_verify.cli.vocabulary import commands, meaning, table, words

DOCS = Path(__file__).resolve().parents[2] / "docs" / "cli.rst"


def _walk(parser: argparse.ArgumentParser) -> dict[str, list[tuple[str, str, str]]]:
    """flag -> (command, normalised help meaning, metavar) for every shown option, walked
    independently of :func:`words` (the parser as the ``fovca`` entry point builds it)."""
    found: dict[str, list[tuple[str, str, str]]] = {}
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    for name, sub in subs[0].choices.items():
        nested = [a for a in sub._actions if isinstance(a, argparse._SubParsersAction)]
        pairs = nested[0].choices.items() if nested else [("", sub)]
        for figure, command in pairs:
            for action in command._actions:
                if not action.option_strings or isinstance(action, argparse._HelpAction):
                    continue
                if action.help is argparse.SUPPRESS:
                    continue
                metavar = "-" if action.nargs == 0 else str(action.metavar)
                text = " ".join((action.help or "").split())
                first = re.split(r"; | \(|: ", text, maxsplit=1)[0].strip()
                found.setdefault(action.option_strings[-1], []).append(
                    (f"{name} {figure}".strip(), first, metavar)
                )
    return found


FLAGS = _walk(build_parser())


@pytest.mark.parametrize("flag", sorted(FLAGS))
def test_a_flag_has_one_meaning_and_one_metavar(flag):
    uses = FLAGS[flag]
    meanings = {m for _, m, _ in uses}
    metavars = {v for _, _, v in uses}
    assert len(meanings) == 1, (flag, uses)
    assert len(metavars) == 1, (flag, uses)
    assert meanings != {""}, (flag, "a help text that starts with its meaning")


def test_the_walk_and_the_vocabulary_agree():
    vocabulary = {w.flag: w for w in words(build_parser())}
    assert set(vocabulary) == set(FLAGS)
    for flag, uses in FLAGS.items():
        assert vocabulary[flag].commands == tuple(c for c, _, _ in uses)


def test_the_check_catches_two_meanings():
    """The check above fails on the kind of drift it is there for."""
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers()
    sub.add_parser("a").add_argument("--budget", metavar="N", help="simulations in all")
    sub.add_parser("b").add_argument("--budget", metavar="S", help="simulations per search")
    (word,) = words(parser)
    assert len(word.meanings) == 2 and len(word.metavars) == 2
    assert len({m for _, m, _ in _walk(parser)["--budget"]}) == 2


def test_meaning_is_the_first_clause():
    assert meaning("output directory (required)") == "output directory"
    assert meaning("print the result as JSON: risk.json") == "print the result as JSON"
    assert meaning("the falsifier; one of cem, de") == "the falsifier"
    assert meaning("steps  per\nsimulation") == "steps per simulation"


def test_docs_table_is_the_parsers():
    text = DOCS.read_text()
    start, end = ".. vocabulary-start\n\n", "\n.. vocabulary-end"
    assert start in text and end in text
    documented = text[text.index(start) + len(start) : text.index(end)]
    assert documented == table(build_parser()), (
        "docs/cli.rst's vocabulary table differs from the parsers: regenerate it with "
        "python -m fovca_verify.cli.vocabulary"
    )
    for flag, uses in FLAGS.items():  # and each row says what the parsers say
        row = documented.split(f"   * - ``{flag}``\n", 1)[1].split("   * - ", 1)[0]
        assert f"     - {uses[0][1]}\n" in row, flag


def test_the_old_collisions_are_gone():
    assert [c for c, _, _ in FLAGS["--budget"]] == ["fuzz", "risk"]
    assert "replay" not in [c for c, _, _ in FLAGS["--controller"]]
    assert "--runs" not in FLAGS and "--dt" not in FLAGS and "--certificates" not in FLAGS
    assert "--robustness-budget" not in FLAGS
    metavars = {v for uses in FLAGS.values() for _, _, v in uses}
    assert "S" not in metavars and {"SEED", "SECONDS"} <= metavars
    assert {c for c, _, _ in FLAGS["--min-gap"]} == {"fuzz", "risk"}
    assert {c for c, _, _ in FLAGS["--steps"]} >= {"fuzz", "risk"}


def _parsers() -> dict[str, argparse.ArgumentParser]:
    return dict(commands(build_parser()))


ALIASES = [
    ("verify", ["--budget", "7"], ["--budget-per-campaign", "7"], "budget_per_campaign", 7),
    ("verify", ["--robustness-budget", "0"], ["--budget-per-probe", "0"], "budget_per_probe", 0),
    ("mutants", ["--budget", "9"], ["--budget-per-search", "9"], "budget_per_search", 9),
    ("mutants", ["--runs", "3"], ["--seeds-per-cell", "3"], "seeds_per_cell", 3),
    ("reproduce fig6", ["--runs", "11"], ["--encounters", "11"], "encounters", 11),
    ("reproduce all", ["--runs", "11"], ["--encounters", "11"], "encounters", 11),
    ("replay", ["--controller", "m:f"], ["--allow-import", "m:f"], "allow_import", "m:f"),
    ("replay", ["--dt", "0.01"], ["--param", "dt=0.01"], "param", ["dt=0.01"]),
    ("prove", ["--certificates", "certs"], ["--out", "certs"], "out", Path("certs")),
]  # fmt: skip
"""Each old spelling, the new one, where both store, and the value."""

NEEDS = {"replay": ["x.json"]}


@pytest.mark.parametrize(("command", "old", "new", "dest", "value"), ALIASES,
                         ids=[f"{c} {o[0]}" for c, o, *_ in ALIASES])  # fmt: skip
def test_a_deprecated_alias_sets_the_new_flag_and_says_so_once(
    command, old, new, dest, value, capsys
):
    parser = _parsers()[command]
    line = NEEDS.get(command, [])
    parsed = parser.parse_args([*line, *old])
    assert getattr(parsed, dest) == value
    replacement = new[0] if new[0] != "--param" else "--param dt=SECONDS"
    # left for fovca to print once the command has run (never beside an input error's line)
    note = f"fovca: {old[0]} is deprecated; use {replacement}"
    assert getattr(parsed, DEPRECATION_NOTES) == [note]
    assert capsys.readouterr().err == ""
    parsed = parser.parse_args([*line, *new])
    assert getattr(parsed, dest) == value
    assert getattr(parsed, DEPRECATION_NOTES, None) is None  # the new spelling says nothing


@pytest.mark.parametrize(("argv", "old"), [
    (["replay"], "--controller"),
    (["replay"], "--dt"),
    (["verify"], "--robustness-budget"),
    (["verify"], "--budget "),
    (["prove"], "--certificates"),
    (["mutants"], "--runs"),
    (["mutants"], "--budget "),
    (["reproduce", "fig6"], "--runs"),
    (["reproduce", "all"], "--runs"),
])  # fmt: skip
def test_an_old_spelling_is_not_in_help(cli, argv, old):
    code, out, _ = cli(*argv, "--help")
    assert code == 0 and "usage" in out
    assert old not in " ".join(out.split()) + " ", (argv, old)


def test_old_spellings_run_end_to_end(cli, monkeypatch):
    """``mutants --runs 3 --budget 9`` runs the table ``--seeds-per-cell 3
    --budget-per-search 9`` runs, with one deprecation line per old flag."""
    seen = []

    def fake(methods, runs, budget, names, seed=0, pool=None, progress=None):
        seen.append((methods, runs, budget, names, seed))
        return []

    monkeypatch.setattr("fovca_verify.cli.mutants.mutant_table", fake)
    code, _, err = cli("mutants", "--runs", 3, "--budget", 9, "--workers", 1)
    assert code == 0
    assert err.splitlines() == [
        "fovca: --runs is deprecated; use --seeds-per-cell",
        "fovca: --budget is deprecated; use --budget-per-search",
    ]
    code, _, err = cli("mutants", "--seeds-per-cell", 3, "--budget-per-search", 9,
                       "--workers", 1)  # fmt: skip
    assert code == 0 and err == ""
    assert seen[0] == seen[1] and seen[0][1:3] == (3, 9)


def test_an_old_spelling_beside_an_input_error_leaves_the_error_alone_on_its_line(cli):
    code, _, err = cli("replay", "--controller", "nan")  # FILE missing: an input error
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "required: FILE" in err and "deprecated" not in err
