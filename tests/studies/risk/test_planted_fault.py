"""What ``fovca risk`` must show on a planted fault of per-encounter probability 1e-5..1e-3.

The fault: ``weak-avoidance`` (both avoidance gains cut to 8%) under the Fig. 5 model, whose
collision probability the recorded crude run of ``reference.json`` puts at 4.6e-4 (400,000
simulations, >= 100/p). Subset simulation with at most 20,000 simulations must land within
30% of it with a 95% interval that covers it, for each of 5 seeds; crude Monte Carlo with the
same 20,000 runs alongside for comparison (its cv at this p is about 0.33).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fovca_verify.studies.risk import study as risk

REFERENCE = json.loads((Path(__file__).parent / "reference.json").read_text())["separation_0"]


def test_the_reference_is_in_the_band_the_demonstration_needs():
    assert 1e-5 <= REFERENCE["probability"] <= 1e-3
    assert REFERENCE["simulations"] >= 100 / REFERENCE["probability"]


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(5))
def test_subset_finds_the_planted_fault_probability_in_20000_simulations(seed, risk_config):
    p_ref = REFERENCE["probability"]
    e = risk.estimate(risk_config("separation<0", "subset", 20_000, seed)).estimate
    c = risk.estimate(risk_config("separation<0", "crude", 20_000, seed)).estimate
    said = f"subset {risk.fmt_probability(e)}; crude {risk.fmt_probability(c)}; ref {p_ref:.3g}"
    assert e.simulations <= 20_000 and e.probability is not None, said
    assert abs(e.probability - p_ref) <= 0.3 * p_ref, said
    assert e.interval is not None and e.interval[0] <= p_ref <= e.interval[1], said
    assert c.simulations == 20_000 and c.interval is not None, said
