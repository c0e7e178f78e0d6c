"""``fovca envelope``, ``fovca reproduce envelopes`` and ``fovca verify`` when the machine fails.

The envelope commands hand their cells out through the pool's health-aware window
(:meth:`~fovca_verify.campaigns.runner.Pool.map`): a scheduler closed mid-map is a fault within
``lost_after``. A full disk at every write of a short map exits 3 with one line that says which
cell journal is kept and the ``--resume`` command, which ends with the uninterrupted map.
``verify`` without ``--out`` names its default directory in that command.
"""

from __future__ import annotations

import json
import threading
import time

import numpy as np
import pytest
from fault_tools import FullDisk, assert_nothing_half_written, continuation, local_cluster

import fovca_verify.files as files
from fovca_verify.campaigns.checkpoint import CellJournal
from fovca_verify.campaigns.runner import ExecutorChoice, Pool
from fovca_verify.errors import EnvironmentFault
from fovca_verify.studies.envelope.axes import parse_axis
from fovca_verify.studies.envelope.study import run_envelope

ENVELOPE = ["envelope", "--x", "dt=0.02:0.1", "--grid", "3", "--budget-per-cell", "20",
            "--method", "random", "--steps", "100", "--workers", "1"]  # fmt: skip
REPRODUCE = ["reproduce", "envelopes", "--grid", "2x2", "--budget-per-cell", "4", "--workers", "1"]


REAL_WRITE = files._write_file


def disk(monkeypatch: pytest.MonkeyPatch, k: int, stays: bool = False) -> FullDisk:
    """A fresh :class:`FullDisk` over the real writer (not over the last one, which may stay
    full)."""
    monkeypatch.setattr(files, "_write_file", REAL_WRITE)
    return FullDisk(monkeypatch, k, stays)


def fault_line(err: str, command: str) -> str:
    (line,) = err.strip().splitlines()
    assert line.startswith(f"fovca {command}: environment failed: "), line
    return line


def the_map(path) -> dict:
    data = json.loads(path.read_text())
    data.pop("seconds")
    data.pop("files")  # where: the folders differ
    return data


def cells_in(journal) -> int:
    return len(json.loads(journal.read_text())["cells"])


def test_a_full_disk_at_every_write_of_an_envelope_resumes_to_the_same_map(
    cli, monkeypatch, tmp_path
):
    clean = disk(monkeypatch, 0)
    assert cli(*ENVELOPE, "--out", tmp_path / "straight")[0] == 0
    writes = clean.calls
    assert writes >= 6  # the journal (start, first cell, end), then the map's four files
    for k in range(1, writes + 1):
        folder = tmp_path / f"k{k}"
        disk(monkeypatch, k)
        code, _, err = cli(*ENVELOPE, "--out", folder)
        line = fault_line(err, "envelope")
        assert code == 3, err
        journal = folder / "envelope.cells.json"
        if journal.exists():
            kept = f"; kept: {journal} with {cells_in(journal)} of 3 cells; continue with: "
            assert kept in line and line.endswith(f"--resume {folder}"), line
        else:  # its first write failed: nothing to resume
            assert f"kept: no cell journal in {folder}; once fixed, run again: " in line, line
        assert_nothing_half_written(folder)
        disk(monkeypatch, 0)  # space freed
        code, _, err = cli(*continuation(line))
        assert code == 0, (k, err)
        assert the_map(folder / "envelope.json") == the_map(tmp_path / "straight/envelope.json")


def test_a_full_disk_in_reproduce_envelopes_names_every_journal_kept(cli, monkeypatch, tmp_path):
    clean = disk(monkeypatch, 0)
    assert cli(*REPRODUCE, "--out", tmp_path / "straight")[0] in (0, 1)
    journals = [i for i, name in enumerate(clean.names, 1) if ".cells.json." in name]
    second_map = journals[3]  # the first map's start, first cell and end, then the second's
    disk(monkeypatch, second_map)
    code, _, err = cli(*REPRODUCE, "--out", tmp_path / "run")
    line = fault_line(err, "reproduce")
    assert code == 3
    kept = line.split("; kept: ")[1].split("; continue with: ")[0].split(", ")
    assert len(kept) == 1 and kept[0].endswith("with 4 of 4 cells"), line  # map 2: none
    disk(monkeypatch, second_map + 1, stays=True)  # full again, for good, within map 2
    code, _, err = cli(*continuation(line))
    kept = (
        fault_line(err, "reproduce").split("; kept: ")[1].split("; continue with: ")[0].split(", ")
    )
    assert code == 3 and len(kept) == 2, err  # both maps' journals
    disk(monkeypatch, 0)
    code, _, err = cli(*continuation(fault_line(err, "reproduce")))
    assert code in (0, 1), err
    for stem in [p.stem for p in (tmp_path / "straight").glob("*.png")]:
        assert the_map(tmp_path / "run" / f"{stem}.json") == the_map(
            tmp_path / "straight" / f"{stem}.json"
        )


def envelope(folder, pool=None, resume=False):
    folder.mkdir(exist_ok=True)
    x, y = parse_axis("dt=0.02:0.1", "x"), parse_axis("min_gap=1:3", "y")
    return run_envelope(x, y, (5, 4), method="random", budget_per_cell=400, pool=pool,
                        journal=CellJournal(folder, "envelope", resume))  # fmt: skip


@pytest.mark.slow
def test_a_cluster_closed_mid_envelope_is_a_fault_and_resumes_to_the_same_map(tmp_path):
    cluster = local_cluster(1)
    journal = tmp_path / "envelope.cells.json"
    try:

        def close_after_a_cell() -> None:  # the whole cluster: its scheduler and its worker
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline:
                try:
                    if cells_in(journal):
                        break
                except (OSError, ValueError):
                    pass
                time.sleep(0.02)
            cluster.close()

        threading.Thread(target=close_after_a_cell, daemon=True).start()
        start = time.monotonic()
        pool = Pool(ExecutorChoice("dask", 0, cluster.scheduler_address), lost_after=3)
        with pytest.raises(EnvironmentFault) as caught, pool:
            envelope(tmp_path, pool)
        assert time.monotonic() - start < 60
    finally:
        cluster.close()
    fault = caught.value
    assert "the scheduler of dask tcp://" in fault.failed and fault.resumable, str(fault)
    assert f"kept: {journal} with {cells_in(journal)} of 20 cells" in str(fault)
    assert 0 < cells_in(journal) < 20
    with Pool(ExecutorChoice("processes", 2)) as pool:
        resumed = envelope(tmp_path, pool, resume=True)
    straight = envelope(tmp_path / "straight")
    assert np.array_equal(resumed.margins, straight.margins)
    assert np.array_equal(resumed.simulations, straight.simulations)
    assert not np.isinf(resumed.margins).any()


def test_verify_without_out_names_the_command_that_resumes_its_default_directory(
    cli, monkeypatch, tmp_path
):
    monkeypatch.chdir(tmp_path)
    argv = ["verify", "--budget-per-campaign", "50", "--space", "pair", "--property", "separation",
            "--no-figures", "--workers", "1"]  # fmt: skip
    disk(monkeypatch, 3)  # the campaign's second checkpoint
    code, _, err = cli(*argv)
    line = fault_line(err, "verify")
    assert code == 3 and line.endswith(f"continue with: fovca {' '.join(argv)} --resume "
                                       "fovca-report"), line  # fmt: skip
    disk(monkeypatch, 0)
    code, _, err = cli(*continuation(line))
    assert code in (0, 1), err
    assert (tmp_path / "fovca-report" / "report.html").exists()
