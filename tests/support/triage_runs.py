"""Hand-built runs for the triage tests: a head-on pair flown straight, and a law that goes NaN."""

from __future__ import annotations

import math

import numpy as np

from fovca_verify.model.law import Commands
from fovca_verify.model.scenarios import Scenario

__all__ = ["HEAD_ON", "straight", "straight_then_nan"]

HEAD_ON = Scenario(
    np.array([[-10, 0, 0], [10, 0, 0]]),
    np.array([0.0, math.pi]),
    np.array([[100, 0, 0], [-100, 0, 0]]),
    400,
)
"""Flown straight, the pair collides at t = (20 - 2) / (2 * 0.5) = 18 s of a 20 s horizon."""


def straight(q, theta, dest, params):
    """Every aircraft straight ahead at the top speed."""
    n = len(theta)
    return Commands(np.zeros(n), np.zeros(n), np.full(n, params.v_plus))


def straight_then_nan(q, theta, dest, params):
    """Straight, until the pair is within 6 of each other: then the yaw rate goes NaN."""
    cmd = straight(q, theta, dest, params)
    close = np.linalg.norm(q[1] - q[0]) < 6.0
    return Commands(cmd.u * np.nan if close else cmd.u, cmd.l, cmd.v)
