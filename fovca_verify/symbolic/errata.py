"""Errata: eq. (3) as printed versus Fig. 1.

Eq. (3) prints ``lambda_ij = arccos(h_i . (q_i - q_j) / ||q_i - q_j||)``: the angle between i's
heading and the direction *from j to i*, i.e. ``pi`` minus the bearing drawn in Fig. 1. With
it, "j inside i's field of view" means j lies *behind* i, and two aircraft flying straight at
each other are both blind — Prop. 1 fails at once. The faithful reading (Fig. 1,
``q_j - q_i``) is the one under which Prop. 1 is certified (P1): the erratum rests on P1.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import sympy as sp

from ..model.law import PaperLaw
from ..model.params import Params
from .obligation import Evidence, Obligation, Status
from .prop1 import recheck_state
from .tools import numeric_step

__all__ = ["OBLIGATIONS", "check_eq3", "eq3_instance", "eq3_statement", "head_on_state"]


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
    """Whether the printed reading of eq. (3) fails Prop. 1 at ``params`` (a re-checked witness).

    The erratum's corrected form, Fig. 1's reading, is Prop. 1 itself: the obligation rests
    on ``P1`` and on the bearing identity of ``L-cone``.
    """
    q, theta, dest = head_on_state(params)
    printed = recheck_state(q, theta, dest, params, PaperLaw(bearing="printed"))
    printed_fails = printed["both_blind"] and printed["range_rate"] < 0
    witness = {"q": q.tolist(), "theta": theta.tolist(), "dest": dest.tolist(), **printed}
    step = numeric_step(
        "printed-witness",
        f"head-on pair under the printed reading, re-checked with PaperLaw: both blind "
        f"{printed['both_blind']}, range rate {printed['range_rate']:.3g}",
        printed_fails,
        rests=False,
    )
    if not printed_fails:
        return Evidence(
            Status.INCONCLUSIVE,
            "the printed reading is not refuted by the head-on witness at these values",
            {"printed_witness": witness},
            (step,),
        )
    return Evidence(
        Status.ERRATUM,
        "printed eq. 3 (q_i - q_j) is pi minus Fig. 1's bearing: head-on pair is mutually "
        f"blind (bearings {printed['bearings_deg'][0]:.4g}, {printed['bearings_deg'][1]:.4g}"
        f" deg), range rate {printed['range_rate']:.3g} < 0: P1 refuted; corrected "
        "(q_j - q_i, Fig. 1): P1",
        {"printed_witness": witness},
        (step,),
    )


@cache
def check_eq3() -> Evidence:
    """The erratum at the Sec. VI values (see :func:`eq3_instance`)."""
    return eq3_instance(Params())


OBLIGATIONS = (
    Obligation(
        "E-eq3", "eq. (3), Fig. 1", "bearing as printed (q_i - q_j) vs Fig. 1 (q_j - q_i)",
        eq3_statement, ("fov-wider-than-hemisphere",), check_eq3, eq3_instance,
        rests_on=("L-cone/bearing", "P1"),
    ),
)  # fmt: skip
