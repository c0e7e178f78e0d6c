"""A full disk, a read-only or vanished directory: exit 3, one line, a resume that ends exactly.

The writer every file goes through (``files._write_file``) is patched to write half its data
and raise ``ENOSPC`` at its k-th call, for every k of a short campaign: each run stops with
exit code 3 and one line (what failed, what was kept, the command that continues), leaves no
half-written file, and running the command it names ends with the uninterrupted summary.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
from pathlib import Path

import pytest
from fault_tools import FullDisk, assert_nothing_half_written, continuation, fault_line, summary_of

import fovca_verify.files as files

SHORT = ["fuzz", "--mutant", "printed-eq3", "--method", "random", "--budget", "1000",
         "--steps", "100", "--no-triage", "--workers", "1"]  # fmt: skip
"""A finding at simulation 820: a raw finding, and with --max-reports a report and a plot."""


def every_k(cli, monkeypatch, tmp_path, argv) -> int:
    """Fail the k-th write for every k of the campaign ``argv``; the number of writes."""
    straight = tmp_path / "straight"
    clean = FullDisk(monkeypatch, 0)
    expected = cli(*argv, "--out", straight)[0]
    assert expected == 1, "the short campaign finds its counterexample"
    writes = clean.calls
    for k in range(1, writes + 1):
        folder = tmp_path / f"k{k}"
        disk = FullDisk(monkeypatch, k)
        code, _, err = cli(*argv, "--out", folder)
        line = fault_line(err)
        assert code == 3, err
        temporary = Path(disk.names[k - 1])  # DIR/.NAME.XXXXXXXX.tmp
        target = temporary.parent / temporary.name[1:].rsplit(".", 2)[0]
        assert f"disk full writing {target}; kept: " in line, line
        assert_nothing_half_written(folder)
        FullDisk(monkeypatch, 0)  # space freed
        code, _, err = cli(*continuation(line))
        assert code == expected, (k, err)
        assert summary_of(folder) == summary_of(straight), k
        assert_nothing_half_written(folder)
    return writes


@pytest.mark.slow
def test_a_full_disk_at_every_write_stops_with_exit_3_and_resumes_exactly(
    cli, monkeypatch, tmp_path
):
    writes = every_k(cli, monkeypatch, tmp_path, [*SHORT, "--max-reports", "1"])
    assert writes >= 7  # checkpoints, the raw finding, a report and its PNG, the summaries


@pytest.mark.slow
def test_a_full_disk_at_every_write_of_a_triaged_cem_campaign(cli, monkeypatch, tmp_path):
    argv = ["fuzz", "--mutant", "printed-eq3", "--method", "cem", "--budget", "4000",
            "--steps", "200", "--max-reports", "2", "--workers", "1"]  # fmt: skip
    writes = every_k(cli, monkeypatch, tmp_path, argv)
    assert writes >= 9  # several raw findings, two reports with their plots


def test_the_first_write_failing_keeps_nothing_and_says_to_run_again(cli, monkeypatch, tmp_path):
    FullDisk(monkeypatch, 1)
    code, _, err = cli(*SHORT, "--max-reports", "1", "--out", tmp_path)
    line = fault_line(err)
    assert code == 3 and "kept: nothing" in line and "once fixed, run again: fovca fuzz" in line
    assert "--out" in line and "--resume" not in line
    assert_nothing_half_written(tmp_path)


def test_a_resume_on_the_same_full_disk_stops_again_and_keeps_the_checkpoint(
    cli, monkeypatch, tmp_path
):
    FullDisk(monkeypatch, 3, stays=True)
    code, _, err = cli(*SHORT, "--max-reports", "1", "--out", tmp_path)
    line = fault_line(err)
    checkpoint = (tmp_path / "checkpoint.json").read_bytes()
    code_again, _, err_again = cli(*continuation(line))
    assert code == code_again == 3
    assert fault_line(err_again).split("; kept")[0].startswith("fovca fuzz: environment failed")
    assert (tmp_path / "checkpoint.json").read_bytes() == checkpoint
    assert_nothing_half_written(tmp_path)


def test_a_vanished_output_directory_is_exit_3(cli, monkeypatch, tmp_path):
    folder = tmp_path / "out"
    real = files._write_file
    calls = []

    def remove_then_write(fd: int, data: bytes) -> None:
        calls.append(fd)
        if len(calls) == 2:  # the first fold's checkpoint: its folder is gone meanwhile
            shutil.rmtree(folder)
        real(fd, data)

    monkeypatch.setattr(files, "_write_file", remove_then_write)
    code, _, err = cli(*SHORT, "--max-reports", "1", "--out", folder)
    assert code == 3 and "directory vanished writing" in fault_line(err), err


def test_the_lock_on_a_full_disk_is_exit_3(cli, monkeypatch, tmp_path):
    def full(*args: object) -> int:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "pwrite", full)
    code, _, err = cli(*SHORT, "--max-reports", "1", "--out", tmp_path)
    line = fault_line(err)
    assert code == 3 and f"disk full locking {tmp_path / '.lock'}" in line, line
    assert not (tmp_path / "checkpoint.json").exists()


def test_a_small_disk_is_warned_of_before_the_run(cli, monkeypatch, tmp_path):
    monkeypatch.setattr("fovca_verify.cli.fuzz.free_bytes", lambda path: 10 * 1024)
    code, _, err = cli(*SHORT, "--max-reports", "1", "--out", tmp_path)
    assert code == 1
    (warning,) = err.strip().splitlines()
    assert warning.startswith(f"fovca fuzz: warning: --out '{tmp_path}' has 10 KB free")
    monkeypatch.setattr("fovca_verify.cli.fuzz.free_bytes", lambda path: 10 * 1024**3)
    assert cli(*SHORT, "--max-reports", "1", "--out", tmp_path / "roomy")[2] == ""


def test_a_cem_campaign_stopped_after_its_search_resumes_to_its_reports(cli, monkeypatch, tmp_path):
    # the checkpoint says complete, with no optimiser state: the resume writes the reports
    argv = ["fuzz", "--mutant", "printed-eq3", "--method", "cem", "--budget", "400",
            "--steps", "100", "--max-reports", "1", "--no-triage", "--workers", "1"]  # fmt: skip
    clean = FullDisk(monkeypatch, 0)
    assert cli(*argv, "--out", tmp_path / "straight")[0] == 1
    k = next(i for i, name in enumerate(clean.names, 1) if "/.summary.json." in name)
    FullDisk(monkeypatch, k)
    code, _, err = cli(*argv, "--out", tmp_path / "run")
    assert code == 3 and json.loads((tmp_path / "run" / "checkpoint.json").read_text())["complete"]
    FullDisk(monkeypatch, 0)
    assert cli(*continuation(fault_line(err)))[0] == 1
    assert summary_of(tmp_path / "run") == summary_of(tmp_path / "straight")
