"""Proposition 2: two aircraft that sense each other turn away (eqs. 20–28).

The yaw-avoidance term of eq. (15) is ``-k pi v_max / d_ij`` with ``k = 2`` as printed
(``Params.k_yaw``). The proof bounds the turn over the last ``Delta t = R / v_max`` before a
collision (eqs. 20–23), argues that more than half a turn moves the aircraft away (informal),
and that the vertical command points away from j (eq. 24) or dominates the navigation term
near contact (eqs. 25–28).

Parts, in order: :mod:`.turn` (P2-eq20, P2-eq21, P2-integral, P2-gain: the turn over the
last ``Delta t``), :mod:`.vertical` (P2-eq24, P2-eq24-N, P2-limit: the vertical command),
:mod:`.turn_away` (P2-turn-away, closed-loop runs), :mod:`.searched` (the three informal
steps about runs as STL specs, and the records of their searches) and :mod:`.obligations`
(the ledger's rows).
"""

from __future__ import annotations

from . import obligations, searched, turn, turn_away, vertical
from .obligations import ALL_HYPOTHESES, OBLIGATIONS
from .turn import EQ15_COEFFICIENT, EQ21_COEFFICIENT, eq15_yaw, turn_bound_expr
from .turn_away import worst_case_encounters
from .vertical import stacked_state, stacked_target_expr, vertical_target_expr

__all__ = [
    "ALL_HYPOTHESES",
    "EQ15_COEFFICIENT",
    "EQ21_COEFFICIENT",
    "OBLIGATIONS",
    "eq15_yaw",
    "obligations",
    "searched",
    "stacked_state",
    "stacked_target_expr",
    "turn",
    "turn_away",
    "turn_bound_expr",
    "vertical",
    "vertical_target_expr",
    "worst_case_encounters",
]
