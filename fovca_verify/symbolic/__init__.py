"""The proof ledger of Propositions 1 and 2 (Sec. V, eqs. 12–28).

``ledger(params=None)`` runs every obligation and returns :class:`LedgerEntry` rows, each with
its sub-steps (``<id>/<step>``), what it rests on and a status computed as the weakest link
(:func:`.obligation.weakest_link`); the ids (``L-beta`` ... ``E-eq3``) are stable.
Modules: :mod:`.lemmas` (eqs. 9–10, the blind cone, eq. 12), :mod:`.prop1` (eqs. 16–19 and
the geometric statement), :mod:`.prop2` (eqs. 20–28), :mod:`.errata` (eq. 3),
:mod:`.tolerances` (what the proofs absorb of bearing error, wind and a turn-rate limit);
:mod:`.certify` is the arb branch-and-bound, :mod:`.obligation` the data types and the
runner, :mod:`.tools` the sympy helpers and the steps.
"""

from __future__ import annotations

from ..model.params import Params
from . import errata, lemmas, prop1, prop2, tolerances
from .certify import Enclosure, minimize
from .obligation import (
    Evidence,
    LedgerEntry,
    Obligation,
    Resolver,
    Status,
    Step,
    any_refuted,
    resolver,
    run_ledger,
    weakest_link,
)
from .obligation import evaluate as evaluate_with

OBLIGATIONS: tuple[Obligation, ...] = (
    *lemmas.OBLIGATIONS, *prop1.OBLIGATIONS, *prop2.OBLIGATIONS, *errata.OBLIGATIONS,
    *tolerances.OBLIGATIONS,
)  # fmt: skip
REQUIRED_IDS = (
    "L-beta", "L-cone", "L-lsat", "P1-chain", "P1", "P2-eq20", "P2-eq21", "P2-integral",
    "P2-gain", "P2-eq24", "P2-limit", "P2-turn-away", "E-eq3",
)  # fmt: skip


def obligation(identifier: str) -> Obligation:
    """The obligation with this id (KeyError names the known ids)."""
    for ob in OBLIGATIONS:
        if ob.id == identifier:
            return ob
    raise KeyError(f"no obligation {identifier!r}; known: {', '.join(o.id for o in OBLIGATIONS)}")


def evaluate(
    ob: Obligation, params: Params | None = None, resolve: Resolver | None = None
) -> LedgerEntry:
    """Run one obligation, in general (``params=None``) or for one parameter set; what it
    rests on is resolved from the whole ledger at the same ``params`` unless ``resolve``
    says otherwise (see :func:`.obligation.evaluate`)."""
    return evaluate_with(ob, params, resolve or resolver(OBLIGATIONS, params))


def ledger(params: Params | None = None) -> list[LedgerEntry]:
    """Run the whole ledger, in general or for one parameter set."""
    return run_ledger(OBLIGATIONS, params)


__all__ = [
    "OBLIGATIONS",
    "REQUIRED_IDS",
    "Enclosure",
    "Evidence",
    "LedgerEntry",
    "Obligation",
    "Status",
    "Step",
    "any_refuted",
    "evaluate",
    "ledger",
    "minimize",
    "obligation",
    "weakest_link",
]
