"""A campaign's result does not depend on the executor or the number of workers."""

from __future__ import annotations

import json

import pytest

from fovca_verify.campaigns.fuzz import TIMING_FIELDS, FuzzConfig, fuzz
from fovca_verify.campaigns.runner import ExecutorChoice, Pool
from fovca_verify.model.law import PaperLaw
from fovca_verify.model.loading import controller_spec
from fovca_verify.model.mutants import MUTANTS
from fovca_verify.search.spaces import PairSpace, mutant_space

pytest.importorskip("distributed")


def comparable(folder) -> dict:
    """summary.json without its timing fields, and every counterexample file (verbatim but
    for the folder named in its replay command)."""
    summary = json.loads((folder / "summary.json").read_text())
    for key in TIMING_FIELDS:
        summary.pop(key)
    files = {
        name: (folder / name).read_bytes().replace(str(folder).encode(), b"DIR")
        for name in summary["counterexamples"]
    }
    return {"summary": summary, "files": files}


@pytest.fixture(scope="module")
def dask_pool():
    with Pool(ExecutorChoice.parse("dask-local:2", None)) as pool:
        yield pool


@pytest.mark.parametrize(
    ("method", "mutant", "budget"),
    [
        pytest.param("random", None, 2000, marks=pytest.mark.slow),
        ("cem", "yaw-gain-tenth", 2000),
        ("de", "coarse-dt", 600),
        pytest.param("hypothesis", "printed-eq3", 1500, marks=pytest.mark.slow),
        ("auto", "printed-eq3", 1500),
    ],
)
def test_serial_two_processes_and_dask_agree_bit_for_bit(
    tmp_path, dask_pool, method, mutant, budget
):
    law = MUTANTS[mutant].law if mutant else PaperLaw()
    space = mutant_space(MUTANTS[mutant], steps=400) if mutant else PairSpace(steps=400)
    config = FuzzConfig(
        space=space,
        controller=law,
        controller_spec=controller_spec(law),
        method=method,
        budget=budget,
        seed=3,
        mutant=mutant,
        max_reports=1,
        triage=False,
    )
    results = {}
    for name, pool in [
        ("serial", Pool()),
        ("processes:2", Pool(ExecutorChoice("processes", 2))),
        ("dask-local:2", dask_pool),
    ]:
        out = tmp_path / name.replace(":", "-")
        if pool is dask_pool:
            summary = fuzz(config, out, pool)
        else:
            with pool:
                summary = fuzz(config, out, pool)
        assert summary.executor == name
        assert summary.simulations == budget
        results[name] = comparable(out)
    assert results["serial"] == results["processes:2"] == results["dask-local:2"]
    if mutant:
        assert results["serial"]["summary"]["counterexamples"], "the mutant should be found"


def test_cli_serial_and_dask_local_agree(cli, tmp_path):
    runs = {}
    for name, executor in [
        ("serial", ["--workers", "1"]),
        ("dask", ["--executor", "dask-local:2"]),
    ]:
        code, _, err = cli(
            "fuzz", "--method", "random", "--budget", 1500, "--steps", 300, "--seed", 7,
            *executor, "--out", tmp_path / name,
        )  # fmt: skip
        assert code == 0, err
        runs[name] = comparable(tmp_path / name)
    assert runs["serial"] == runs["dask"]


def test_envelope_cells_are_the_same_on_two_processes():
    from fovca_verify.campaigns.runner import ExecutorChoice, Pool
    from fovca_verify.model.params import Params
    from fovca_verify.studies.envelope.axes import parse_axis
    from fovca_verify.studies.envelope.study import run_envelope

    x = parse_axis("dt=0.6:1.0", "--x", Params())
    y = parse_axis("min-gap=0.25:1.0", "--y", Params())
    serial = run_envelope(x, y, (3, 2), budget_per_cell=120, space_options={"steps": 400})
    with Pool(ExecutorChoice.parse(None, 2)) as pool:
        parallel = run_envelope(x, y, (3, 2), budget_per_cell=120, space_options={"steps": 400},
                                pool=pool)  # fmt: skip
    assert serial.margins.tolist() == parallel.margins.tolist()
    assert serial.simulations.tolist() == parallel.simulations.tolist()
    assert (serial.margins < 0).any()  # the map crosses zero: the comparison means something


def test_envelope_and_reproduce_take_workers(cli, tmp_path):
    argv = ["--x", "dt=0.5:1", "--grid", "3", "--budget-per-cell", "20", "--json"]
    one = cli("envelope", *argv, "--workers", "1", "--out", tmp_path / "one")
    two = cli("envelope", *argv, "--workers", "2", "--out", tmp_path / "two")
    assert one[0] == two[0] and one[0] in (0, 1)
    first, second = json.loads(one[1]), json.loads(two[1])
    for key in ("margins", "simulations"):
        assert first[key] == second[key]
    code, _, err = cli("reproduce", "envelopes", "--workers", "0", "--out", tmp_path / "bad")
    assert code == 2 and "--workers 0" in err


def test_hypothesis_points_do_not_depend_on_the_process():
    """The points of a hypothesis task are the same in a fresh process and in one where
    hypothesis has already run (and may have cached constants of the modules it imported)."""
    import subprocess
    import sys

    from hypothesis import given, settings
    from hypothesis import strategies as st

    from fovca_verify.search.evaluate import Evaluator
    from fovca_verify.search.hypothesis_run import hypothesis_points

    @settings(max_examples=300, database=None)
    @given(st.floats(0.0, 1.0))
    def draws_floats(x):
        pass

    draws_floats()
    here = hypothesis_points(Evaluator(PairSpace(steps=50), PaperLaw(), "separation"), 120, 3, 0)
    code = (
        "from fovca_verify.model.law import PaperLaw;"
        "from fovca_verify.search.evaluate import Evaluator;"
        "from fovca_verify.search.hypothesis_run import hypothesis_points;"
        "from fovca_verify.search.spaces import PairSpace;"
        "x, m = hypothesis_points(Evaluator(PairSpace(steps=50), PaperLaw(), 'separation'),"
        " 120, 3, 0); print(x.tobytes().hex(), m.tobytes().hex())"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == [here[0].tobytes().hex(), here[1].tobytes().hex()]
