"""A planted fault a user might type: the paper's law with its turn rate clipped to 0.15 rad/s.

An airframe limit of 1.5 rad/s typed as 0.15: the yaw command of eq. (15) is held within
``+-TURN_LIMIT``, too little to turn away in time, so two aircraft on a head-on course
collide. Four controllers, for the user's workflow (fuzz, verify, the pytest suite, replay
against the fix)::

    fovca fuzz --controller examples.clipped_turn_law:buggy --space pair --budget 300
    fovca replay runs/cx.json --against examples.clipped_turn_law:correct

``buggy`` and ``correct`` are plain per-encounter callables (the limit 0.15, then 1.5);
``batched_buggy`` and ``batched_correct`` are the same in the batched form
(``@fovca_verify.batched``, :mod:`examples.batched_paper_law`).
"""

from __future__ import annotations

import numpy as np

import fovca_verify
from fovca_verify import Commands, paper_law

from .batched_paper_law import paper_law as batched_paper_law

TURN_LIMIT = 0.15
"""The typo: rad/s."""
INTENDED_LIMIT = 1.5
"""The airframe's limit, rad/s (the paper's law stays within it on the pair space)."""


def _clipped(limit, q, theta, dest, params):
    cmd = paper_law(q, theta, dest, params)
    return Commands(u=np.clip(cmd.u, -limit, limit), l=cmd.l, v=cmd.v)


def buggy(q, theta, dest, params):
    """The paper's law, eq. (15)'s yaw rate clipped to ``+-TURN_LIMIT`` (the planted fault)."""
    return _clipped(TURN_LIMIT, q, theta, dest, params)


def correct(q, theta, dest, params):
    """The repaired wrapper: eq. (15)'s yaw rate clipped to ``+-INTENDED_LIMIT``."""
    return _clipped(INTENDED_LIMIT, q, theta, dest, params)


def _batched_clipped(limit, q, theta, dest, params):
    u, l, v = batched_paper_law(q, theta, dest, params)
    return np.clip(u, -limit, limit), l, v


@fovca_verify.batched
def batched_buggy(q, theta, dest, params):
    """:func:`buggy` in the batched form: ``(B, N)`` commands."""
    return _batched_clipped(TURN_LIMIT, q, theta, dest, params)


@fovca_verify.batched
def batched_correct(q, theta, dest, params):
    """:func:`correct` in the batched form."""
    return _batched_clipped(INTENDED_LIMIT, q, theta, dest, params)
