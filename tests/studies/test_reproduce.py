"""``fovca reproduce`` (Figs. 3, 4, 6 and the envelope maps) and ``fovca envelope``."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import pickle
import tomllib
from fnmatch import fnmatch
from pathlib import Path

import numpy as np
import pytest

from fovca_verify.cli.common import flag
from fovca_verify.cli.envelope import parse_grid
from fovca_verify.studies.envelope.axes import EnvelopeError, parse_axis
from fovca_verify.studies.envelope.maps import prop1_boundary
from fovca_verify.studies.envelope.render import envelope_figure
from fovca_verify.studies.envelope.study import cell_seed, run_envelope
from fovca_verify.studies.fig6 import (
    FIG6_COLUMNS,
    NOTES_TEMPLATE,
    fig6_notes,
    reproduce_fig6,
)


def read_csv(path: Path) -> list[dict[str, str]]:
    with path.open() as handle:
        return list(csv.DictReader(handle))


# -- Fig. 6 --------------------------------------------------------------------------------------


def test_fig6_small_run_writes_consistent_files(cli, tmp_path):
    code, out, _ = cli("reproduce", "fig6", "--encounters", 20, "--seed", 3, "--out", tmp_path)
    assert code == 0, out
    for name in ("fig6.png", "fig6.csv", "claims.md", "summary.json"):
        assert (tmp_path / name).stat().st_size > 0
    rows = read_csv(tmp_path / "fig6.csv")
    assert tuple(rows[0]) == FIG6_COLUMNS
    assert len(rows) == 20
    data = json.loads((tmp_path / "summary.json").read_text())
    for key in (
        "median_rms_3d",
        "median_rms_2d",
        "ratio_2d_over_3d",
        "below_2r_3d",
        "below_2r_2d",
        "min_distance_3d",
        "readings",
        "claims",
        "files",
        "seconds",
    ):
        assert key in data
    rms3 = np.array([float(r["rms_u_3d"]) for r in rows])
    rms2 = np.array([float(r["rms_u_2d"]) for r in rows])
    assert data["median_rms_3d"] == pytest.approx(np.median(rms3))
    assert data["ratio_2d_over_3d"] == pytest.approx(np.median(rms2) / np.median(rms3))
    claims = (tmp_path / "claims.md").read_text()
    assert "| claim | paper claims | we measured |" in claims
    assert "ratio of medians 2D / 3D" in claims and "runs below 2r, 3D law" in claims


def test_fig6_notes_are_the_template_filled_and_shipped_as_package_data():
    notes = fig6_notes(seed=7, runs=12, half_length=30.0, steps=800, dt=0.05, duration=40.0,
                       l_max=0.123, ratio_low=1.05, ratio_high=1.2)  # fmt: skip
    assert len(notes) == 6
    assert notes[0].startswith("Encounters: `fig5_draw(seed=7, i)` for i < 12; geometry as in")
    assert "both start 30 before" in notes[0] and "800 steps of 0.05 s (40 s)." in notes[0]
    assert "= 0.123 at full speed" in notes[4] and notes[4].endswith("ranges 1.05 to 1.2.")
    assert not any("{" in n or "  " in n or "\n" in n for n in notes)
    with pytest.raises(KeyError):
        fig6_notes(seed=7)  # a placeholder left unfilled is an error, not literal braces
    pyproject = tomllib.loads((Path(__file__).parents[2] / "pyproject.toml").read_text())
    shipped = pyproject["tool"]["setuptools"]["package-data"]["fovca_verify.studies"]
    assert any(fnmatch(NOTES_TEMPLATE, pattern) for pattern in shipped)


def test_fig6_is_a_pure_function_of_the_seed(tmp_path):
    a = reproduce_fig6(tmp_path / "a", runs=8, seed=5, readings=False)
    b = reproduce_fig6(tmp_path / "b", runs=8, seed=5, readings=False)
    assert a.numbers == b.numbers
    assert (tmp_path / "a" / "fig6.csv").read_text() == (tmp_path / "b" / "fig6.csv").read_text()


@pytest.mark.slow
def test_fig6_thousand_runs_is_fast_and_honest(cli, tmp_path):
    import time

    start = time.perf_counter()
    code, _out, _ = cli("reproduce", "fig6", "--encounters", 1000, "--out", tmp_path)
    assert time.perf_counter() - start < 60
    data = json.loads((tmp_path / "summary.json").read_text())
    rows = read_csv(tmp_path / "fig6.csv")
    assert len(rows) == 1000
    d3 = np.array([float(r["min_distance_3d"]) for r in rows])
    d2 = np.array([float(r["min_distance_2d"]) for r in rows])
    assert data["below_2r_3d"] == int(np.sum(d3 < 2.0))
    assert data["below_2r_2d"] == int(np.sum(d2 < 2.0))
    assert data["min_distance_3d"] == pytest.approx(d3.min())
    assert code == (0 if data["below_2r_3d"] == 0 else 1)
    rms3 = np.array([float(r["rms_u_3d"]) for r in rows])
    rms2 = np.array([float(r["rms_u_2d"]) for r in rows])
    ratio = np.median(rms2) / np.median(rms3)
    assert data["ratio_2d_over_3d"] == pytest.approx(ratio)
    claims = (tmp_path / "claims.md").read_text()
    # The table says "no" exactly when the measured ratio is not about 3.
    row = next(line for line in claims.splitlines() if line.startswith("| ratio of medians"))
    assert ("**no**" in row) == (not 2.0 <= ratio <= 4.0)
    assert f"{ratio:.3g}" in row


# -- Figs. 3 and 4 -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "figure, rows", [pytest.param("fig3", 6, marks=pytest.mark.slow), ("fig4", 2)]
)
def test_trajectory_figures(cli, tmp_path, figure, rows):
    code, out, _ = cli("reproduce", figure, "--out", tmp_path)
    assert code == 0, out
    for name in (
        f"{figure}.png",
        f"{figure}-side.png",
        f"{figure}.csv",
        "claims.md",
        "summary.json",
    ):
        assert (tmp_path / name).stat().st_size > 0
    table = read_csv(tmp_path / f"{figure}.csv")
    assert len(table) == rows
    assert {r["law"] for r in table} == {"paper", "baseline2d"}
    assert all(float(r["min_distance"]) > 2.0 for r in table)


# -- envelopes -----------------------------------------------------------------------------------


def test_envelope_2d_map_crosses_zero_and_draws_the_contour(cli, tmp_path):
    code, out, err = cli(
        "envelope",
        "--x",
        "dt=0.05:1.0",
        "--y",
        "min-gap=0.25:3",
        "--grid",
        "4x3",
        "--budget-per-cell",
        48,
        "--out",
        tmp_path,
    )
    assert code == 1, (out, err)  # coarse steps from small gaps collide
    for name in ("envelope.png", "envelope.csv", "envelope.md", "envelope.json"):
        assert (tmp_path / name).stat().st_size > 0
    rows = read_csv(tmp_path / "envelope.csv")
    assert list(rows[0]) == ["dt", "min_gap", "margin", "violated", "simulations", "seed"]
    assert len(rows) == 12
    data = json.loads((tmp_path / "envelope.json").read_text())
    assert data["crosses_zero"] and data["cells_violated"] >= 1
    assert len(data["margins"]) == 3 and len(data["margins"][0]) == 4
    assert all(int(r["simulations"]) == 48 for r in rows)


def test_heatmap_has_a_zero_contour_only_when_the_map_crosses_zero():
    x, y = parse_axis("dt=0.05:1.0"), parse_axis("min-gap=0.25:3", "y")
    result = run_envelope(x, y, (4, 3), budget_per_cell=48)
    assert result.crosses_zero
    fig = envelope_figure(result)
    assert fig.axes[0].collections and any(
        type(c).__name__ in ("QuadContourSet", "ContourSet") for c in fig.axes[0].collections
    )
    result = dataclasses.replace(result, margins=np.abs(result.margins) + 0.1)
    assert not result.crosses_zero
    fig = envelope_figure(result)
    assert not any(type(c).__name__.endswith("ContourSet") for c in fig.axes[0].collections)


def test_envelope_x_alone_is_a_1d_sweep(cli, tmp_path):
    code, _out, _ = cli(
        "envelope",
        "--x",
        "fleet=2:4",
        "--grid",
        3,
        "--budget-per-cell",
        16,
        "--out",
        tmp_path,
    )
    assert code in (0, 1)
    rows = read_csv(tmp_path / "envelope.csv")
    assert list(rows[0]) == ["fleet", "margin", "violated", "simulations", "seed"]
    assert [r["fleet"] for r in rows] == ["2.0", "3.0", "4.0"]
    data = json.loads((tmp_path / "envelope.json").read_text())
    assert data["y"] is None and data["space"] == "swarm"


def test_cell_seeds_are_pure_functions_of_seed_and_index():
    assert cell_seed(0, 3) == cell_seed(0, 3)
    assert len({cell_seed(0, k) for k in range(50)}) == 50
    x = parse_axis("k_yaw=0:2")
    a = run_envelope(x, None, (3, 1), budget_per_cell=16, seed=4)
    b = run_envelope(x, None, (3, 1), budget_per_cell=16, seed=4)
    assert np.array_equal(a.margins, b.margins) and np.array_equal(a.seeds, b.seeds)


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["--x", "bogus=1:2"], "unknown name 'bogus'"),
        (["--x", "dt=0:1"], "dt=0.0"),
        (["--x", "dt=0.5:0.1"], "LO < HI"),
        (["--x", "dt=0.1"], "NAME=LO:HI"),
        (["--x", "dt=a:b"], "must be numbers"),
        (["--x", "fleet=1:4"], "fleet"),
        (["--x", "fleet=2:4", "--space", "pair"], "--space swarm"),
        (["--x", "min-gap=0:2"], "min-gap must be > 0"),
        (["--x", "dt=0.1:0.2", "--grid", "3y"], "--grid"),
        (["--x", "dt=0.1:0.2", "--grid", "1x5"], "--grid"),
        (["--x", "dt=0.1:0.2", "--budget-per-cell", "0"], "--budget-per-cell: 0"),
        (["--x", "dt=0.1:0.2", "--y", "dt=0.2:0.3"], "same quantity"),
    ],
)
def test_envelope_bad_input_is_one_line_exit_2(cli, tmp_path, argv, needle):
    code, _out, err = cli("envelope", *argv, "--out", tmp_path)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and needle in err, err


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["fig6", "--encounters", "0"], "--encounters: 0"),
        (["envelopes", "--grid", "0x3"], "--grid"),
        (["envelopes", "--budget-per-cell", "-1"], "--budget-per-cell"),
        (["fig9"], "invalid choice"),
    ],
)
def test_reproduce_bad_input_is_one_line_exit_2(cli, tmp_path, argv, needle):
    code, _, err = cli("reproduce", *argv, "--out", tmp_path)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and needle in err, err


def test_axis_parsing():
    a = parse_axis("alpha_s=95deg:150deg")
    assert a.low == pytest.approx(math.radians(95)) and a.is_param
    assert parse_axis("min_gap=1:2").name == "min_gap" == parse_axis("min-gap=1:2").name
    assert list(parse_axis("fleet=2:5").values(10)) == [2.0, 3.0, 4.0, 5.0]
    assert parse_grid("20x10", True) == (20, 10) and parse_grid("7", False) == (7, 1)
    with pytest.raises(EnvelopeError):
        parse_axis("K_avoid=-1:5")


def test_library_errors_name_the_argument_and_the_cli_its_flag():
    """The library names its own arguments; the CLI's spelling (its flags) is added there."""
    x, y = parse_axis("dt=0.1:0.2"), parse_axis("dt=0.2:0.3", "y")
    with pytest.raises(EnvelopeError) as caught:
        run_envelope(x, y, (2, 2))
    assert str(caught.value) == "y 'dt=0.2:0.3': names the same quantity as x"
    assert caught.value.render(flag) == "--y 'dt=0.2:0.3': names the same quantity as --x"
    with pytest.raises(EnvelopeError) as caught:
        run_envelope(x, property_name="nope")
    assert str(caught.value).startswith("property_name 'nope': choose from separation")
    assert caught.value.render(flag).startswith("--property 'nope': choose from")
    again = pickle.loads(pickle.dumps(caught.value))
    assert str(again) == str(caught.value) and again.argument == "property_name"


def test_prop1_boundary_matches_the_ledger():
    # README / fovca prove: rho* = -1.344 deg at alpha_s = 110 deg; every rho safe beyond 135.
    assert math.degrees(prop1_boundary(np.radians(110.0))) == pytest.approx(-1.344, abs=1e-3)
    assert math.isnan(prop1_boundary(np.radians(140.0)))


def test_reproduce_envelopes_small(cli, tmp_path):
    code, out, _ = cli(
        "reproduce",
        "envelopes",
        "--grid",
        "3x2",
        "--budget-per-cell",
        16,
        "--out",
        tmp_path,
    )
    assert code == 0, out
    data = json.loads((tmp_path / "summary.json").read_text())
    assert set(data["maps"]) == {
        "dt-vs-gap",
        "k_yaw-vs-gap",
        "alpha_s-vs-rho-blind",
        "alpha_s-vs-rho-separation",
        "fleet",
    }
    for stem in data["maps"]:
        for ext in ("png", "csv", "md", "json"):
            assert (tmp_path / f"{stem}.{ext}").exists()
    assert data["maps"]["fleet"]["y"] is None
    assert (tmp_path / "envelopes.md").exists()
