"""A compiled law with a planted fault: eq. (3) read as printed (the bearing of the point
behind the aircraft), the same fault as the built-in mutant ``printed-eq3``.

``fovca fuzz --controller examples.compiled_faulty_law:controller --out runs/faulty`` finds a
collision at the same simulation as ``fovca fuzz --mutant printed-eq3`` (same seed, same
space): the kernel steps both the same way.
"""

from __future__ import annotations

import numba

import fovca_verify
from examples.compiled_paper_law import paper_commands


@fovca_verify.compiled
@numba.njit(cache=True, error_model="numpy")
def controller(q, theta, dest, p, u, l, v):
    """The paper's law with eq. (3)'s bearing as printed (sign reversed)."""
    paper_commands(q, theta, dest, p, u, l, v, -1.0)
