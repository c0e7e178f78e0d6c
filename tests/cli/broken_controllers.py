"""Deliberately broken user controllers, loaded by import path in the CLI and suite tests."""

import numpy as np

from fovca_verify import Commands


def chaser(q, theta, dest, params):
    """Turns toward the nearest other aircraft and climbs or dives straight at it."""
    n = len(theta)
    u, l = np.zeros(n), np.zeros(n)
    for i in range(n):
        others = [j for j in range(n) if j != i]
        j = min(others, key=lambda k: np.linalg.norm(q[k] - q[i]))
        d = q[j] - q[i]
        error = np.arctan2(d[1], d[0]) - theta[i]
        u[i] = 2.0 * np.arctan2(np.sin(error), np.cos(error))
        l[i] = np.clip(d[2], -1.0, 1.0)
    return Commands(u, l, np.full(n, params.v_plus))


def raises(q, theta, dest, params):
    raise RuntimeError("sensor offline")


def wrong_shape(q, theta, dest, params):
    return Commands(np.zeros(1), np.zeros(1), np.zeros(1))


def returns_nan(q, theta, dest, params):
    n = len(theta)
    return Commands(np.full(n, np.nan), np.zeros(n), np.full(n, params.v_plus))


def returns_inf(q, theta, dest, params):
    n = len(theta)
    return Commands(np.zeros(n), np.zeros(n), np.full(n, np.inf))
