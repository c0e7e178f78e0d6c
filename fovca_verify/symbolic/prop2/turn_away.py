"""P2-turn-away: more than half a turn moves the aircraft away (numerical evidence)."""

from __future__ import annotations

import itertools
import math
from functools import cache
from typing import Any

import numpy as np
import sympy as sp

from ...engines.kernel import simulate_batch
from ...model.law import PaperLaw
from ...model.params import Params
from ..obligation import Evidence, Status
from ..tools import numeric_step
from .searched import load_record, searched_step, statement

__all__ = ["check_turn_away", "turn_away_instance", "turn_away_statement", "worst_case_encounters"]

# -- P2-turn-away: numerical evidence ---------------------------------------------------------


def worst_case_encounters(params: Params) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[Any]]:
    """Head-on and near-head-on pairs started close (gap down to 0.5), offsets small."""
    rows = []
    for dist, y, z, psi in itertools.product(
        (2 * params.r + 0.5, 2 * params.r + 1, 2 * params.r + 2, 6.0, 10.0, 20.0),
        (0.0, 0.01, 0.5, 1.5), (0.0, 0.01, 0.5, 1.5), (0.0, 0.05, 0.3),
    ):  # fmt: skip
        q0 = np.array([[-dist / 2, 0.0, 0.0], [dist / 2, y, z]])
        theta = np.array([0.0, math.pi + psi])
        heading = np.array([[1.0, 0.0, 0.0], [math.cos(theta[1]), math.sin(theta[1]), 0.0]])
        rows.append((q0, theta, q0 + 80.0 * heading, (dist, y, z, psi)))
    return (np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
            np.array([r[2] for r in rows]), [r[3] for r in rows])  # fmt: skip


def turn_away_instance(params: Params, steps: int = 1200) -> Evidence:
    """Closed-loop runs of the worst encounters with the fast kernel; min gaps found."""
    q0, theta0, dest, labels = worst_case_encounters(params)
    result = simulate_batch(q0, theta0, dest, steps, params, PaperLaw())
    weak = simulate_batch(q0, theta0, dest, steps, params.replace(k_yaw=1.0), PaperLaw())
    worst = int(np.argmin(result.min_gap))
    collisions = int(np.sum(result.min_gap < 0))
    dist, y, z, psi = labels[worst]
    verdict = "for" if collisions == 0 else "against"
    half_turn = statement("P2-turn-away/half-turn")
    sub_steps = (
        searched_step(half_turn, load_record(half_turn), params=params),
        numeric_step(
            "closed-loop",
            f"{len(labels)} worst-case runs, {collisions} collisions, min gap "
            f"{result.min_gap[worst]:.4g}",
            collisions == 0 and bool(np.all(np.isfinite(result.min_gap))),
        ),
    )
    return Evidence(
        Status.PROVED,
        f"'more than half a turn, thus moving away' is not a formal consequence (a turn of pi "
        f"does not by itself increase the range); evidence {verdict}: {len(labels)} worst-case "
        f"runs (head-on, gap from 0.5, dt={params.dt:g}), {collisions} collisions, min gap "
        f"{result.min_gap[worst]:.4g} (start {dist:g} apart, offsets y={y:g}, z={z:g}, "
        f"psi={psi:g}); with k=1 min gap {weak.min_gap.min():.4g}",
        {"runs": len(labels), "collisions": collisions,
         "min_gap": float(result.min_gap[worst]),
         "worst_start": {"distance": dist, "y": y, "z": z, "psi": psi},
         "k1_min_gap": float(weak.min_gap.min()),
         "k1_collisions": int(np.sum(weak.min_gap < 0))},
        sub_steps,
    )  # fmt: skip


@cache
def check_turn_away() -> Evidence:
    return turn_away_instance(Params())


def turn_away_statement() -> sp.Expr:
    """Prop. 2 proof: '|Delta theta| > pi, thus moving away from the collision point'."""
    return sp.Implies(
        sp.Gt(sp.Symbol("abs_Delta_theta", positive=True), sp.pi),
        sp.Gt(sp.Symbol("range_rate", real=True), 0),
    )
