"""One CLI grammar: defaults in every help, repeatable singular flags, one error family."""

from __future__ import annotations

import argparse
import json

import pytest

from fovca_verify import errors
from fovca_verify.campaigns.checkpoint import CampaignDirError
from fovca_verify.campaigns.runner import ExecutorError
from fovca_verify.cli import build_parser
from fovca_verify.cli.common import InputError
from fovca_verify.engines.adapter import ControllerError, NonFiniteCommandError
from fovca_verify.findings.counterexample import CounterexampleError
from fovca_verify.findings.triage import StalledError
from fovca_verify.model.loading import ConsentError, ControllerLoadError
from fovca_verify.model.params import ParamError
from fovca_verify.model.scenarios import ScenarioError
from fovca_verify.studies.envelope.study import EnvelopeError
from fovca_verify.symbolic.checker import CertificateError
from fovca_verify.symbolic.tools import ProofError

REQUIRED = {
    "simulate": ["--example", "head-on"],
    "envelope": ["--x", "dt=0.01:0.1"],
    "replay": ["finding.json"],
    "check-certificate": ["cert.json"],
}
"""What each command needs besides the flag under test, so that argparse accepts the line."""


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _commands() -> list[tuple[list[str], argparse.ArgumentParser]]:
    """Every (sub)command that takes options: its argv prefix and its parser."""
    found = []
    for name, sub in _subparsers(build_parser()).items():
        nested = _subparsers(sub)
        if nested:  # reproduce FIGURE
            found += [([name, figure], p) for figure, p in nested.items()]
        else:
            found.append(([name], sub))
    return found


COMMANDS = _commands()
IDS = [" ".join(argv) for argv, _ in COMMANDS]


def _options(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    return [a for a in parser._actions if a.option_strings and a.help is not argparse.SUPPRESS
            and not isinstance(a, argparse._HelpAction)]  # fmt: skip


def test_every_command_is_covered():
    names = {argv[0] for argv, _ in COMMANDS}
    assert names == {"verify", "simulate", "prove", "check-certificate", "fuzz", "replay",
                     "mutants", "bench", "reproduce", "envelope", "risk"}  # fmt: skip
    assert {argv[1] for argv, _ in COMMANDS if argv[0] == "reproduce"} == {
        "fig3", "fig4", "fig6", "envelopes", "robustness", "all"}  # fmt: skip


@pytest.mark.parametrize(("argv", "parser"), COMMANDS, ids=IDS)
def test_help_shows_every_default(argv, parser):
    formatter = parser._get_formatter()
    for action in _options(parser):
        text = formatter._expand_help(action)
        if action.nargs == 0 or action.required or "required" in text:  # a switch; no default
            continue
        assert "default" in text, (argv, action.option_strings, text)
        if action.default not in (None, []) and isinstance(action.default, int | str):
            assert str(action.default) in text, (argv, action.option_strings, text)


@pytest.mark.parametrize(("argv", "parser"), COMMANDS, ids=IDS)
def test_every_repeatable_flag_repeats(argv, parser):
    for action in _options(parser):
        if not isinstance(action, argparse._AppendAction):
            continue
        flag = action.option_strings[0]
        assert "repeatable" in (action.help or ""), (argv, flag)
        values = list(action.choices)[:2] if action.choices else ["dt=0.01", "r=1"]
        line = list(REQUIRED.get(argv[0], []))  # parser is the (sub)command's own
        for value in values:
            line += [flag, value]
        parsed = parser.parse_args(line)
        assert getattr(parsed, action.dest) == values, (argv, flag)


@pytest.mark.parametrize(("command", "flags"), [
    ("verify", {"--property", "--space", "--param"}),
    ("mutants", {"--method", "--mutant"}),
    ("fuzz", {"--param", "--search-param"}),
])  # fmt: skip
def test_the_plural_things_are_repeatable_singular_flags(command, flags):
    parser = _subparsers(build_parser())[command]
    repeatable = {a.option_strings[0] for a in _options(parser)
                  if isinstance(a, argparse._AppendAction)}  # fmt: skip
    assert flags <= repeatable


@pytest.mark.parametrize(("argv", "parser"), COMMANDS, ids=IDS)
def test_metavars_are_upper_case(argv, parser):
    for action in _options(parser):
        if action.nargs != 0:
            metavar = str(action.metavar)
            assert metavar == metavar.upper() or metavar == "NXxNY", (argv, metavar)


def test_top_level_help_is_plain_text(cli):
    code, out, _ = cli("--help")
    assert code == 0
    assert "`" not in out and ":class:" not in out
    assert "exit codes" in out and "fovca COMMAND --help" in out


@pytest.fixture
def table_args(monkeypatch):
    """The arguments ``fovca mutants`` hands to ``mutant_table`` (which then returns no rows)."""
    seen: dict = {}

    def fake(methods, runs, budget, names, seed=0, pool=None, progress=None):
        seen.update(methods=methods, runs=runs, budget=budget, names=names, seed=seed,
                    executor=pool.choice.describe())  # fmt: skip
        return []

    monkeypatch.setattr("fovca_verify.cli.mutants.mutant_table", fake)
    return seen


def test_mutants_flags_repeat_and_the_old_comma_forms_still_work(cli, table_args):
    assert cli("mutants", "--method", "cem", "--method", "de", "--mutant", "coarse-dt")[0] == 0
    new = dict(table_args)
    assert new["methods"] == ["cem", "de"] and new["names"] == ["coarse-dt"]
    assert cli("mutants", "--methods", "cem,de", "--mutants", "coarse-dt")[0] == 0
    assert table_args == new
    code, _, err = cli("mutants", "--methods", "cem,nope")
    assert code == 2 and err.count("\n") == 1 and "--methods 'nope': unknown" in err
    assert "--methods" not in cli("mutants", "--help")[1]


def test_mutants_defaults_and_seed(cli, table_args):
    assert cli("mutants")[0] == 0
    assert table_args["methods"] == ["cem", "hypothesis", "de", "random", "auto"]
    assert table_args["seed"] == 0 and table_args["runs"] == 5
    assert cli("mutants", "--seed", "7")[0] == 0 and table_args["seed"] == 7


def test_mutants_out_writes_the_table(cli, tmp_path):
    out = tmp_path / "self-test"
    argv = ["mutants", "--method", "random", "--mutant", "coarse-dt", "--seeds-per-cell", "1",
            "--budget-per-search", "20", "--seed", "2", "--out", out]  # fmt: skip
    code, printed, _ = cli(*argv)
    assert code == 0
    assert (out / "mutants.md").read_text() == printed
    (row,) = json.loads((out / "mutants.json").read_text())
    assert row["method"] == "random" and row["mutant"] == "coarse-dt" and row["runs"] == 1


def test_mutants_table_is_the_same_on_any_executor(cli, tmp_path):
    argv = ["mutants", "--method", "random", "--method", "cem", "--mutant", "yaw-gain-pi",
            "--seeds-per-cell", "2", "--budget-per-search", "40", "--json"]  # fmt: skip
    serial = cli(*argv, "--workers", "1")
    assert serial[0] == 0
    rows = json.loads(serial[1])
    assert [r["first_counterexample_at"] for r in rows] != [[None, None], [None, None]]
    assert cli(*argv, "--workers", "2") == serial


def test_mutants_executor_flags(cli, table_args):
    assert cli("mutants", "--workers", "3")[0] == 0 and table_args["executor"] == "processes:3"
    assert cli("mutants", "--workers", "1")[0] == 0 and table_args["executor"] == "serial"
    code, _, err = cli("mutants", "--workers", "2", "--executor", "dask-local:2")
    assert code == 2 and "--workers and --executor: give one or the other" in err


def test_mutants_out_unwritable_is_one_line(cli, tmp_path, table_args):
    blocker = tmp_path / "file"
    blocker.write_text("")
    code, _, err = cli("mutants", "--out", blocker)
    assert code == 2 and err.count("\n") == 1 and "--out" in err
    assert not table_args  # refused before the long work


def test_selftest_seed_offsets_the_searches():
    from fovca_verify.model.mutants import MUTANTS
    from fovca_verify.studies.selftest import hunt, mutant_table

    (row,) = mutant_table(["random"], 2, 30, ["coarse-dt"], seed=5)
    m = MUTANTS["coarse-dt"]
    assert row.hunts == (hunt(m, "random", 30, 5), hunt(m, "random", 30, 6))


FAMILY = [InputError, ParamError, ScenarioError, CounterexampleError, EnvelopeError,
          CertificateError, ControllerLoadError, ConsentError, ControllerError,
          NonFiniteCommandError, CampaignDirError, ExecutorError]  # fmt: skip


@pytest.mark.parametrize("error", FAMILY, ids=lambda e: e.__name__)
def test_every_error_is_of_the_family_and_keeps_its_builtin_base(error):
    assert issubclass(error, errors.FovcaError)
    assert issubclass(error, RuntimeError if issubclass(error, ControllerError) else ValueError)


def test_internal_signals_stay_outside_the_family():
    # a proof step not going through, or a stalled integrator, is no user's bad input
    assert not issubclass(ProofError, errors.FovcaError)
    assert not issubclass(StalledError, errors.FovcaError)


@pytest.mark.parametrize("error", FAMILY, ids=lambda e: e.__name__)
def test_the_cli_reports_any_error_of_the_family_as_one_line(cli, monkeypatch, error):
    def fail(*args, **kwargs):
        raise error("rule broken\non two lines")

    monkeypatch.setattr("fovca_verify.cli.mutants.mutant_table", fail)
    code, _, err = cli("mutants")
    assert code == 2
    assert err == "fovca mutants: error: rule broken\\non two lines\n"


def test_an_error_outside_the_family_is_not_swallowed(cli, monkeypatch):
    def fail(*args, **kwargs):
        raise ProofError("a bug, not bad input")

    monkeypatch.setattr("fovca_verify.cli.mutants.mutant_table", fail)
    with pytest.raises(ProofError):
        cli("mutants")
