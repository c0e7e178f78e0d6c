"""A planted fault in the batched form: the paper's law without eq. (14)'s vertical saturation.

The same fault as the built-in mutant ``no-saturation`` of :mod:`fovca_verify.model.mutants`
(``PaperLaw(saturate_vertical=False)``): the climb rate ``l = K_z z_t`` is not held within
``l_sat = v sin(alpha_s - pi/2 - rho)`` (eq. 12), so the input-bounds property breaks::

    fovca fuzz --controller examples.batched_faulty_law:controller --property input-bounds
"""

from __future__ import annotations

import fovca_verify

from .batched_paper_law import paper_law


@fovca_verify.batched
def controller(q, theta, dest, params):
    """The paper's law with no vertical saturation, batched."""
    return paper_law(q, theta, dest, params, saturate=False)
