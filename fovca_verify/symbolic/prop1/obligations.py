"""The obligations of Prop. 1, in the ledger's order."""

from __future__ import annotations

from ..obligation import Obligation
from .blind_pair import (
    check_closed_form,
    check_p1,
    check_p1n,
    closed_form_instance,
    p1_instance,
    p1n_instance,
)
from .boundary import boundary_instance, check_alpha, check_boundary
from .chain import chain_instance, check_angles, check_chain
from .law_model import MODEL_REQUIRES, check_model, model_instance, model_statement
from .reduction import check_reduction
from .statements import (
    chain_statement,
    margin_expr,
    p1_statement,
    p1n_statement,
    reduction_statement,
    rho_boundary_expr,
)

__all__ = ["OBLIGATIONS", "P1_HYPOTHESES"]

P1_HYPOTHESES = ("fov-wider-than-hemisphere", "margin-angle-positive", "margin-angle-below-fov")

OBLIGATIONS = (
    Obligation(
        "P1-chain", "eqs. (16)-(19)", "the chain of inequalities of the proof of Prop. 1",
        chain_statement, P1_HYPOTHESES, check_chain, chain_instance,
        rests_on=("L-lsat", "P1-angles/corrected"),
    ),
    Obligation(
        "P1-angles", "eqs. (17)-(18)", "the ranges pi/2 > mu, gamma >= alpha_s - pi/2",
        chain_statement, ("fov-wider-than-hemisphere",), check_angles,
    ),
    Obligation(
        "P1-reduction", "eq. (16), Fig. 2", "exact infimum of i's share of the range rate",
        reduction_statement, ("fov-wider-than-hemisphere",), check_reduction,
    ),
    Obligation(
        "P1-model", "eqs. (1), (6), (8)-(9), (11)-(14)", "on the mutual-blind set the "
        "law's commands give (n . qdot_i)/v = c + lam sigma sin e (the certificate's function)",
        model_statement, (), check_model, model_instance, rests_on=MODEL_REQUIRES,
    ),
    Obligation(
        "P1", "Prop. 1, eqs. (1), (3), (11)-(15)",
        "mutually blind aircraft: commanded velocities never reduce their range",
        p1_statement, P1_HYPOTHESES, check_p1, p1_instance, direct=True, rests_on=("P1-model",),
    ),
    Obligation(
        "P1-closed-form", "Prop. 1, eqs. (12), (16)", "the closed form m* = v sin a - l_sat cos a "
        "is > 0 (two aircraft)", margin_expr, P1_HYPOTHESES, check_closed_form,
        closed_form_instance, direct=True,
        # m* is the infimum by P1-reduction (at these values: alpha_s > pi/2 too), sigma by P1-model
        rests_on=("P1-model", "P1-reduction"),
    ),
    Obligation(
        "P1-N", "Prop. 1, eqs. (6), (11)-(15)", "N >= 3 aircraft: neither member of a mutually "
        "blind pair reduces their range by its own velocity", p1n_statement, P1_HYPOTHESES,
        check_p1n, p1n_instance, direct=True, rests_on=("P1-model",),
    ),
    Obligation(
        "P1-boundary", "Prop. 1, eqs. (12)-(13)", "the exact rho boundary of Prop. 1",
        rho_boundary_expr, ("fov-wider-than-hemisphere",), check_boundary, boundary_instance,
        rests_on=("P1-reduction",),
    ),
    Obligation(
        "P1-alpha", "Prop. 1, Sec. II", "alpha_s > pi/2 is tight for rho >= 0",
        margin_expr, (), check_alpha,
        # general facts (P1-alpha quantifies over alpha_s): the steps, not P1-reduction at values
        rests_on=("P1-reduction/tight", "P1-reduction/increasing", "P1-reduction/at-s",
                  "L-lsat/below-sin-a"),
    ),
)  # fmt: skip
