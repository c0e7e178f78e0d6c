"""The sympy symbols of the ledger, each declared with its assumptions.

Angles of the paper: ``alpha_s`` (FOV half-angle, ``pi/2 < alpha_s <= pi``), ``rho`` (margin
angle), and the shorthand ``a = alpha_s - pi/2`` (the width of eq. 8's ramp). Speeds are
positive; ``lam`` (the worst-case vertical command as a fraction of ``l_sat``) is real.
"""

from __future__ import annotations

import sympy as sp

__all__ = [
    "K_avoid",
    "K_z",
    "L",
    "R",
    "a",
    "alpha_s",
    "az",
    "c",
    "d",
    "dz",
    "e",
    "gap",
    "k",
    "lam",
    "phi",
    "r",
    "rho",
    "rho_pos",
    "t",
    "t_c",
    "v",
    "v_max",
    "v_plus",
    "x",
]

alpha_s = sp.Symbol("alpha_s", positive=True)
rho = sp.Symbol("rho", real=True)
rho_pos = sp.Symbol("rho", positive=True)
a = sp.Symbol("a", positive=True)
"""``alpha_s - pi/2`` under the hypothesis ``alpha_s > pi/2``."""
v = sp.Symbol("v", positive=True)
v_plus = sp.Symbol("v_plus", positive=True)
v_max = sp.Symbol("v_max", positive=True)
L = sp.Symbol("L", nonnegative=True)
"""The vertical-speed bound ``l_sat`` (eq. 12)."""
c = sp.Symbol("c", real=True)
"""``h_i . n``: cosine of the angle between i's heading and the unit vector from j to i."""
e = sp.Symbol("e", real=True)
"""Elevation of ``n`` above the horizontal plane, in ``[-pi/2, pi/2]``."""
az = sp.Symbol("az", real=True)
"""Horizontal angle between i's heading and the horizontal projection of ``n``."""
lam = sp.Symbol("lam", real=True)
"""The vertical command as a fraction of ``l_sat``: ``l = lam * l_sat``, ``|lam| <= 1``."""
x = sp.Symbol("x", real=True)
t = sp.Symbol("t", real=True)
t_c = sp.Symbol("t_c", real=True)
R = sp.Symbol("R", positive=True)
d = sp.Symbol("d", positive=True)
k = sp.Symbol("k", nonnegative=True)
K_z = sp.Symbol("K_z", positive=True)
K_avoid = sp.Symbol("K_avoid", positive=True)
r = sp.Symbol("r", positive=True)
gap = sp.Symbol("g", positive=True)
"""The range ``d_ij = ||q_i - q_j|| - 2r > 0`` before contact."""
dz = sp.Symbol("dz", real=True)
"""``z_i - z_j``."""
phi = sp.Symbol("phi", real=True)
