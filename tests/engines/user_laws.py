"""User controllers for the adapter tests, loaded by import path (``user_laws:NAME``)."""

import numpy as np

from fovca_verify import paper_law


def tuple_law(q, theta, dest, params):
    """The paper's law, answered as a plain tuple ``(u, l, v)``."""
    cmd = paper_law(q, theta, dest, params)
    return (cmd.u, cmd.l, cmd.v)


def list_law(q, theta, dest, params):
    """The paper's law, answered as a list of three lists."""
    return [list(x) for x in paper_law(q, theta, dest, params)]


def tuple_chaser(q, theta, dest, params):
    """Steers each aircraft at the other (a collision to find), answered as a tuple."""
    d = q[::-1] - q
    error = np.arctan2(d[:, 1], d[:, 0]) - theta
    u = 2.0 * np.arctan2(np.sin(error), np.cos(error))
    return (u, np.clip(d[:, 2], -0.3, 0.3), np.full(len(theta), params.v_plus))


def raising_law(q, theta, dest, params):
    raise RuntimeError("sensor offline")


def nan_when_close(q, theta, dest, params):
    """The paper's law, but its yaw rate goes NaN once the aircraft are within 6 of each other
    (a numerical fault that only some encounters reach)."""
    cmd = paper_law(q, theta, dest, params)
    close = np.linalg.norm(q[1] - q[0]) < 6.0
    return (np.full(len(theta), np.nan) if close else cmd.u, cmd.l, cmd.v)
