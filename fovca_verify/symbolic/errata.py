"""Errata: eq. (3) as printed versus Fig. 1.

Eq. (3) prints ``lambda_ij = arccos(h_i . (q_i - q_j) / ||q_i - q_j||)``: the angle between i's
heading and the direction *from j to i*, i.e. ``pi`` minus the bearing drawn in Fig. 1. With
it, "j inside i's field of view" means j lies *behind* i, and two aircraft flying straight at
each other are both blind — Prop. 1 fails at once. The faithful reading (Fig. 1,
``q_j - q_i``) is the one under which Prop. 1 is certified (P1).
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import sympy as sp

from ..controller import PaperLaw
from ..params import Params
from .obligation import Evidence, Obligation, Status
from .prop1 import p1_instance, recheck_state


def eq3_statement() -> sp.Expr:
    """Eq. (3) printed vs faithful: ``lambda_printed = pi - lambda_faithful``."""
    y = sp.Symbol("y", real=True)  # h_i . (q_j - q_i) / ||q_j - q_i||
    return sp.Eq(sp.acos(-y), sp.pi - sp.acos(y))


def head_on_state(params: Params, gap: float = 1.0) -> tuple[np.ndarray, ...]:
    """i and j on the x axis flying straight at each other, ``gap`` apart."""
    q = np.array([[2.0 * params.r + gap, 0.0, 0.0], [0.0, 0.0, 0.0]])
    theta = np.array([math.pi, 0.0])
    dest = np.array([[-100.0, 0.0, 0.0], [100.0, 0.0, 0.0]])
    return q, theta, dest


def eq3_instance(params: Params) -> Evidence:
    """Which reading of eq. (3) makes Prop. 1 true at ``params``."""
    printed_law = PaperLaw(bearing="printed")
    q, theta, dest = head_on_state(params)
    printed = recheck_state(q, theta, dest, params, printed_law)
    printed_fails = printed["both_blind"] and printed["range_rate"] < 0
    faithful = p1_instance(params)
    details = {
        "printed_witness": {"q": q.tolist(), "theta": theta.tolist(), "dest": dest.tolist(),
                            **printed},
        "faithful": {"status": str(faithful.status), **faithful.details},
    }  # fmt: skip
    if printed_fails and faithful.status is Status.CERTIFIED:
        return Evidence(
            Status.ERRATUM,
            "printed eq. 3 (q_i - q_j) is pi minus Fig. 1's bearing: head-on pair is mutually "
            f"blind (bearings {printed['bearings_deg'][0]:.4g}, {printed['bearings_deg'][1]:.4g}"
            f" deg), range rate {printed['range_rate']:.3g} < 0: P1 refuted; corrected "
            "(q_j - q_i, Fig. 1): P1 certified, margin "
            f"{faithful.details['exact_infimum_per_speed']:.4g} v",
            details,
        )
    if not printed_fails:
        return Evidence(
            Status.CERTIFIED if faithful.status is Status.CERTIFIED else faithful.status,
            "the printed reading is not refuted by the head-on witness at these values",
            details,
        )
    return Evidence(
        faithful.status,
        f"printed reading refuted, and the faithful one is {faithful.status} here",
        details,
    )


@cache
def check_eq3() -> Evidence:
    return eq3_instance(Params())


OBLIGATIONS = (
    Obligation(
        "E-eq3", "eq. (3), Fig. 1", "bearing as printed (q_i - q_j) vs Fig. 1 (q_j - q_i)",
        eq3_statement, ("fov-wider-than-hemisphere",), check_eq3, eq3_instance,
    ),
)  # fmt: skip
