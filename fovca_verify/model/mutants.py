"""Named planted faults of the paper's law: the toolkit's own self-test.

A search that cannot find these cannot be trusted to find real faults. Each mutant is the
paper's law with one fault, plus the property it is expected to break; all run on the kernel.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..errors import InputError, Ref
from .law import PaperLaw
from .params import Params

__all__ = [
    "MUTANTS",
    "Mutant",
    "mutant",
]


@dataclass(frozen=True)
class Mutant:
    """A planted fault: a variant of the paper's law or parameters the search must kill."""

    name: str
    description: str
    law: PaperLaw = PaperLaw()
    param_changes: dict[str, Any] = field(default_factory=dict)
    breaks: str = "separation"
    """The property this fault is expected to violate."""
    space_options: dict[str, Any] = field(default_factory=dict)
    """Options of the ``pair`` space under which it is hunted (e.g. a smaller initial gap; see
    :func:`~fovca_verify.search.spaces.mutant_space`)."""
    killable: bool = True
    """False for a *survivor*: a fault that no search here has made break its property.
    Not a claim of equivalence (a test shows its commands differ from the law's); ``why``
    says what was tried."""
    why: str = ""
    real: bool | None = True
    """Whether the default falsifier's kills are confirmed real in sampled data or continuous
    time (measured by ``fovca mutants``). False: its kills are time-step artefacts of forward
    Euler; other falsifiers may still find a rare, grazing sampled-data collision. None: mixed,
    some of its kills confirmed in sampled data (never in continuous time), the others
    artefacts."""

    def params(self, base: Params = Params()) -> Params:
        return base.replace(**self.param_changes) if self.param_changes else base


MUTANTS: dict[str, Mutant] = {
    m.name: m
    for m in [
        Mutant(
            "printed-eq3",
            "eq. 3 as printed: the bearing of the point behind the aircraft",
            PaperLaw(bearing="printed"),
        ),
        Mutant(
            "yaw-gain-pi",
            "the yaw-avoidance gain of the earlier work: pi instead of 2 pi",
            param_changes={"k_yaw": 1.0},
            breaks="turn-bound",
        ),
        Mutant(
            "yaw-gain-tenth",
            "a tenth of eq. 15's yaw-avoidance gain",
            param_changes={"k_yaw": 0.2},
            real=False,
        ),
        Mutant(
            "no-saturation",
            "no vertical saturation: eq. 14 without l_sat",
            PaperLaw(saturate_vertical=False),
            breaks="input-bounds",
        ),
        Mutant(
            "no-saturation-blind",
            "no vertical saturation, seen by Prop. 1's property",
            PaperLaw(saturate_vertical=False),
            breaks="blind-approach",
        ),
        Mutant(
            "no-heading-wrap",
            "theta_t - theta_i left unwrapped: turns the long way",
            PaperLaw(wrap_heading_error=False),
            killable=False,
            real=False,
            why="a survivor, not an equivalent mutant: its yaw command differs wherever the "
            "heading error passes +-pi, but the wrap only steers navigation and at full weight "
            "the avoidance term alone turns, so no falsifier has broken separation in 20000 "
            "simulations",
        ),
        Mutant(
            "weak-avoidance",
            "the avoidance gains cut to 8%: K_avoid (eq. 5) and k (eq. 15); rare collisions under "
            "the Fig. 5 encounter model (the planted fault of fovca risk)",
            param_changes={"K_avoid": 6.4, "k_yaw": 0.16},
            real=None,  # the default's kill of seed 0 is confirmed in sampled data, 1 and 2 not
        ),
        Mutant(
            "coarse-dt",
            "a 1 s time step instead of 0.05 s, from gaps down to 0.5",
            param_changes={"dt": 1.0},
            space_options={"min_gap": 0.5, "steps": 100},
            real=False,
        ),
    ]
}


def mutant(name: str) -> Mutant:
    if name not in MUTANTS:
        raise InputError(Ref("mutant"), f" {name!r}: unknown; choose from {', '.join(MUTANTS)}")
    return MUTANTS[name]
