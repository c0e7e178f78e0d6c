"""A request whose arrays would not fit is refused up front: exit 3, the estimate and the limit."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from fovca_verify.campaigns import memory
from fovca_verify.engines.reference import simulate
from fovca_verify.errors import EnvironmentFault
from fovca_verify.findings.triage import SUBSTEPS, triage
from fovca_verify.model.law import PaperLaw
from fovca_verify.search.spaces import make_space


def test_an_oversized_request_is_refused_before_anything_is_written(cli, tmp_path):
    code, _, err = cli("fuzz", "--space", "swarm", "--fleet", "50", "--steps", "1000000",
                       "--workers", "1", "--out", tmp_path)  # fmt: skip
    (line,) = err.strip().splitlines()
    assert code == 3, err
    assert line.startswith("fovca fuzz: environment failed: memory: this campaign needs an "
                           "estimated ")  # fmt: skip
    assert "fleet 50 x 1000000 steps" in line and " is available (" in line, line
    assert "kept: nothing" in line and "continue with" not in line and "run again" not in line
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def pair(steps: int = 200, triaged: bool = True, workers: int = 1, kernel: bool = True) -> int:
    return memory.campaign_bytes(2, steps, kernel=kernel, triaged=triaged, reports=3,
                                 workers=workers)[0]  # fmt: skip


def test_the_limit_decides(monkeypatch):
    need = pair()
    monkeypatch.setattr(memory, "available_bytes", lambda: (need, "a test's limit"))
    memory.check_memory((need, "counted so"), "this campaign")  # fits exactly
    monkeypatch.setattr(memory, "available_bytes", lambda: (need - 1, "a test's limit"))
    with pytest.raises(EnvironmentFault, match=r"needs an estimated .* \(a test's limit\)"):
        memory.check_memory((need, "counted so"), "this campaign")


def test_the_estimate_grows_with_steps_fleet_workers_and_triage():
    assert pair(steps=400) > pair() > pair(triaged=False)
    generic = pair(triaged=False, kernel=False)
    assert pair(triaged=False, kernel=False, workers=8) == 8 * generic
    assert memory.trace_bytes(10, 100) > memory.trace_bytes(2, 100)


@pytest.mark.slow
@pytest.mark.parametrize(("space", "fleet"), [("pair", None), ("swarm", 6)])
def test_the_estimate_bounds_the_measured_peak(space, fleet):
    """Triage's peak, and the generic engine's whole-run trace, under the estimate (and not
    far under: an estimate too big would refuse runs that fit)."""
    steps = 100
    chosen = make_space(space, steps=steps, fleet=fleet)
    scenario = chosen.decode(np.full((1, chosen.dim), 0.5)).scenario(0)
    n = scenario.n_aircraft
    runs = (
        (
            lambda: triage(scenario, PaperLaw(), "separation"),
            memory.trace_bytes(n, steps, SUBSTEPS),
        ),
        (lambda: simulate(scenario, PaperLaw()), memory.trace_bytes(n, steps)),
    )
    for run, estimate in runs:
        run()  # a first run: its imports and caches are not the run's arrays
        tracemalloc.start()
        run()
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        assert peak <= estimate <= 4 * peak, (space, estimate, peak)


def test_available_memory_is_known_here():
    limit, source = memory.available_bytes()
    assert 0 < limit < 2**63 and source
