"""The obligations of Prop. 2, in the ledger's order."""

from __future__ import annotations

from ..obligation import Obligation
from .turn import (
    check_eq20,
    check_eq21,
    check_gain,
    check_integral,
    eq20_statement,
    eq21_statement,
    gain_instance,
    gain_statement,
    integral_instance,
    integral_statement,
)
from .turn_away import check_turn_away, turn_away_instance, turn_away_statement
from .vertical import (
    check_eq24,
    check_eq24_third,
    check_limit,
    eq24_statement,
    eq24_third_statement,
    limit_statement,
)

__all__ = ["ALL_HYPOTHESES", "OBLIGATIONS"]

ALL_HYPOTHESES = (
    "fov-wider-than-hemisphere", "margin-angle-positive", "margin-angle-below-fov",
    "vertical-gain-positive", "yaw-coefficient-2pi",
)  # fmt: skip

OBLIGATIONS = (
    Obligation(
        "P2-eq20",
        "eq. (20)",
        "Delta t = R / v_max before a gap 2R closes",
        eq20_statement,
        (),
        check_eq20,
    ),
    Obligation(
        "P2-eq21",
        "eqs. (15), (21)",
        "u_i bound when beta_a beta_d = 1",
        eq21_statement,
        (),
        check_eq21,
    ),
    Obligation(
        "P2-integral",
        "eqs. (22)-(23)",
        "the turn over Delta t is at least pi",
        integral_statement,
        ("yaw-coefficient-2pi",),
        check_integral,
        integral_instance,
        rests_on=("P2-eq20", "P2-eq21/corrected"),
    ),
    Obligation(
        "P2-gain",
        "eqs. (15), (23), footnote 1",
        "smallest k in u = -k pi v_max/d with a turn of pi",
        gain_statement,
        (),
        check_gain,
        gain_instance,
        rests_on=("P2-integral/bound",),
    ),
    Obligation(
        "P2-eq24",
        "eq. (24)",
        "vertical command never drives i towards j (w = 1)",
        eq24_statement,
        ("vertical-gain-positive",),
        check_eq24,
    ),
    Obligation(
        "P2-eq24-N",
        "eq. (24), N >= 3",
        "a third sensed aircraft can turn i's vertical command towards j",
        eq24_third_statement,
        ("vertical-gain-positive",),
        check_eq24_third,
    ),
    Obligation(
        "P2-limit",
        "eqs. (25), (27)-(28)",
        "the near-contact limit",
        limit_statement,
        (),
        check_limit,
    ),
    Obligation(
        "P2-turn-away",
        "Prop. 2 proof, after eq. (23)",
        "more than half a turn, thus moving away from the collision point",
        turn_away_statement,
        ALL_HYPOTHESES,
        check_turn_away,
        turn_away_instance,
        rests_on=("P2-integral", "P2-eq24", "P2-limit"),
    ),
)
