import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from fovca_verify.model.mutants import MUTANTS
from fovca_verify.search.portfolio import Portfolio

HERE = Path(__file__).parent


@pytest.mark.parametrize("name", [n for n, m in MUTANTS.items() if m.killable])
def test_fuzz_finds_each_mutant_and_replay_reproduces_it(cli, tmp_path, name):
    m = MUTANTS[name]
    extra = []
    for key, value in m.space_options.items():
        extra += [f"--{key.replace('_', '-')}", value]
    code, out, _ = cli(
        "fuzz",
        "--mutant",
        name,
        "--property",
        m.breaks,
        "--budget",
        3000,
        "--max-reports",
        1,
        "--out",
        tmp_path,
        "--json",
        *extra,
    )
    summary = json.loads(out)
    assert code == 1 and summary["counterexamples"], summary
    assert (tmp_path / "summary.md").exists()
    cx = tmp_path / summary["counterexamples"][0]
    assert cx.with_suffix(".png").stat().st_size > 10_000
    stored = json.loads(cx.read_text())
    assert stored["mutant"] == name and stored["triage"]["verdict"]
    code, out, _ = cli("replay", cx, "--json")
    replayed = json.loads(out)
    assert code == 1
    assert replayed["margin"] == stored["margin"] and replayed["reproduced"]


def test_paper_law_short_campaign_finds_nothing(cli, tmp_path):
    code, out, _ = cli("fuzz", "--budget", 1000, "--out", tmp_path, "--json")
    summary = json.loads(out)
    assert code == 0 and summary["counterexamples"] == [] and summary["simulations"] == 1000
    assert summary["best_margin"] > 0 and summary["first_counterexample_at"] is None


@pytest.mark.parametrize("method", [None, "cem"])
def test_the_summary_names_the_method_that_found_the_first(cli, tmp_path, method):
    chosen = ["--method", method] if method else []
    argv = ["fuzz", "--mutant", "printed-eq3", "--budget", 400, "--steps", 300,
            "--max-reports", 1, "--no-triage", *chosen, "--out", tmp_path, "--json"]  # fmt: skip
    code, out, _ = cli(*argv)
    summary = json.loads(out)
    assert code == 1 and summary["method"] == (method or "auto")
    first, by = summary["first_counterexample_at"], summary["found_by"]
    if method:
        assert by == method
    elif first < Portfolio().sizes(400, None)[0]:  # the first batch
        assert by == "first-batch"
    else:
        assert by in ("cem", "de", "random")
    assert f"(found by `{by}`)" in (tmp_path / "summary.md").read_text()


def test_fuzz_user_controller_and_search_param(cli, tmp_path, monkeypatch):
    monkeypatch.chdir(HERE)
    code, out, _ = cli(
        "fuzz",
        "--controller",
        "broken_controllers:chaser",
        "--budget",
        20,
        "--method",
        "random",
        "--max-reports",
        1,
        "--out",
        tmp_path,
        "--json",
        "--search-param",
        "v_plus=0.45:0.6",
        "--no-triage",
    )
    summary = json.loads(out)
    assert code == 1
    stored = json.loads((tmp_path / summary["counterexamples"][0]).read_text())
    assert stored["controller"] == {"import": "broken_controllers:chaser"}
    assert 0.45 <= stored["params"]["v_plus"] <= 0.6
    found = tmp_path / summary["counterexamples"][0]
    code, _, err = cli("replay", found)  # the file names a module: not imported unasked
    assert code == 2 and "--allow-import broken_controllers:chaser" in err, err
    code, out, _ = cli("replay", found, "--allow-import", "broken_controllers:chaser", "--json")
    assert json.loads(out)["reproduced"] and json.loads(out)["verdict"] == "identical"


def test_replay_at_another_dt(cli, tmp_path):
    source = sorted((HERE.parent.parent / "fuzz" / "corpus").glob("*.json"))[0]
    code, out, _ = cli("replay", source, "--param", "dt=0.01", "--json")
    data = json.loads(out)
    assert code in (0, 1) and data["dt"] == 0.01 and not data["reproduced"]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["fuzz", "--budget", "0", "--out", "{tmp}"], "--budget: 0: must be >= 1"),
        (["fuzz", "--search-param", "K_avoid=9", "--out", "{tmp}"], "expected NAME=LO:HI"),
        (["fuzz", "--search-param", "v_plus=0.1:0.9", "--out", "{tmp}"], "v_minus"),
        (["fuzz", "--search-param", "nope=1:2", "--out", "{tmp}"], "unknown parameter"),
        (["fuzz", "--min-gap", "-1", "--out", "{tmp}"], "--min-gap"),
        (["fuzz", "--space", "swarm", "--fleet", "1", "--out", "{tmp}"], "--fleet 1"),
        (["fuzz", "--out", "/proc/fovca"], "--out '/proc/fovca'"),
        (["fuzz", "--controller", "broken_controllers:nothing", "--out", "{tmp}"], "no attribute"),
        (["fuzz", "--mutant", "nope", "--out", "{tmp}"], "invalid choice"),
        (["replay", "/no/file.json"], "cannot be read"),
        (["replay", "{bad}"], "not valid JSON"),
        (["replay", "{wrong}"], "field 'schema'"),
    ],
)
def test_bad_fuzz_and_replay_input(cli, tmp_path, monkeypatch, argv, message):
    monkeypatch.chdir(HERE)
    (tmp_path / "bad.json").write_text('{"schema": ')
    (tmp_path / "wrong.json").write_text('{"schema": "something-else"}')
    argv = [
        a.format(tmp=tmp_path / "out", bad=tmp_path / "bad.json", wrong=tmp_path / "wrong.json")
        for a in argv
    ]
    code, _, err = cli(*argv)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err


def test_controller_faults_exit_2_with_the_state(cli, tmp_path, monkeypatch):
    monkeypatch.chdir(HERE)
    for name, message in [("raises", "sensor offline at q="), ("wrong_shape", "of shape (1,)")]:
        code, _, err = cli(
            "fuzz",
            "--controller",
            f"broken_controllers:{name}",
            "--budget",
            2,
            "--out",
            tmp_path,
        )
        assert code == 2 and message in err, err


@pytest.mark.slow
def test_suite_fails_on_a_broken_controller_and_passes_on_the_paper(tmp_path):
    pytest_cmd = [
        sys.executable,
        "-m",
        "pytest",
        "--pyargs",
        "fovca_verify.suite",
        "-q",
        "-p",
        "no:cacheprovider",
        "--fovca-out",
        str(tmp_path),
    ]
    broken = subprocess.run(
        [
            *pytest_cmd,
            "--fovca-controller",
            "broken_controllers:chaser",
            "--fovca-examples",
            "15",
            "--fovca-steps",
            "200",
        ],
        cwd=HERE,
        capture_output=True,
        text=True,
        check=False,
    )
    assert broken.returncode == 1, broken.stdout
    assert "separation violated by broken_controllers:chaser" in broken.stdout
    assert "fovca replay" in broken.stdout and (tmp_path / "suite-separation").is_dir()
    assert "fovca: separation: 15 simulations by" in broken.stdout
    paper = subprocess.run(
        [*pytest_cmd, "--fovca-examples", "50"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
    )
    assert paper.returncode == 0, paper.stdout
    shutil.rmtree(tmp_path, ignore_errors=True)


@pytest.mark.parametrize("made", [None, "folder", "checkpoint"])
def test_a_stop_offers_to_resume_only_a_checkpoint_that_exists(monkeypatch, capsys, tmp_path, made):
    from fovca_verify.cli import fuzz as fuzz_cli
    from fovca_verify.cli import main
    from fovca_verify.interrupts import Terminated

    out = tmp_path / "run"

    def stopped(args):
        if made:
            out.mkdir()  # a campaign makes its folder before its first checkpoint
        if made == "checkpoint":
            (out / "checkpoint.json").write_text("{}")
        raise Terminated

    monkeypatch.setattr(fuzz_cli, "run", stopped)
    assert main(["fuzz", "--budget", "10", "--out", str(out)]) == 143
    err = capsys.readouterr().err.strip()
    if made == "checkpoint":
        assert err.startswith("fovca fuzz: terminated; continue with: fovca fuzz ")
        assert err.endswith(f"--resume {out}")
    else:
        assert err == f"fovca fuzz: terminated; nothing to resume in {out} yet: run it again"
