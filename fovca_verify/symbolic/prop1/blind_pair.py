"""P1, P1-N and P1-closed-form: the statement, by its checked certificates."""

from __future__ import annotations

import math
from functools import cache
from typing import Any

from ...model.law import PaperLaw
from ...model.params import HALF_PI, Params
from ..certificate import Attempt, attempt
from ..obligation import Evidence, Status
from .blind_set import blind_exact_params, certify_blind_set, closed_form_expr
from .numbers import infimum_per_speed, reachable_climb
from .witnesses import find_witness, point_witness

__all__ = [
    "CHANGES_FROM_TWO",
    "GRID_ALPHA_DEG",
    "GRID_RHO_FRACTIONS",
    "OLD_RULE_PROBE",
    "blind_pair_instance",
    "check_closed_form",
    "check_p1",
    "check_p1n",
    "closed_form_instance",
    "p1_instance",
    "p1n_instance",
]

# -- P1 and P1-N: the statement, by its checked certificate ---------------------------------------


def _bnb_details(result: Attempt, params: Params, aircraft: int) -> dict[str, Any]:
    exact = infimum_per_speed(params, aircraft)
    # two aircraft blind to each other fly at v_plus (eq. 11, nothing sensed); among N >= 3 a
    # third one sensed can slow both to v_minus, so the pair's infimum is at v_minus
    speed = params.v_plus if aircraft == 2 else params.v_minus
    return {
        "aircraft": "2" if aircraft == 2 else ">= 3", "alpha_s": params.alpha_s,
        "rho": params.rho, "climb_sine": reachable_climb(params, aircraft),
        "exact_infimum_per_speed": exact, "pair_range_rate_infimum": 2 * speed * exact,
        "pair_range_rate_speed": "v_plus" if aircraft == 2 else "v_minus",
        "bnb": {**result.summary(), "complete": result.proof.outcome == "proved"},
    }  # fmt: skip


def blind_pair_instance(
    params: Params, aircraft: int = 2, law: PaperLaw = PaperLaw(), max_boxes: int = 20_000
) -> Evidence:
    """P1 (``aircraft=2``) or P1-N at ``params``: the status is the certificate's, or a witness.

    ``certified``: the checker accepts the certificate of ``share/v > 0`` on the blind set.
    ``refuted``: the prover holds a point with ``share/v <= 0`` and its state, run through
    ``law``, closes the range with both blind. ``inconclusive`` otherwise, with the bounds.
    """
    ident = "P1" if aircraft == 2 else "P1-N"
    result = certify_blind_set(params, aircraft, max_boxes, ident)
    details = _bnb_details(result, params, aircraft)
    bounds = f"inf share/v in [{result.proof.lower:.6g}, {result.proof.upper:.6g}]"
    speed = params.v_plus if aircraft == 2 else params.v_minus
    if result.certified:
        assert result.certificate is not None and result.check is not None
        details["certificate"] = result.certificate
        low = result.proof.lower
        name = "v_plus" if aircraft == 2 else "v_minus"
        each = "" if aircraft == 2 else f"each member's share >= {name} x {low:.6g}, "
        return Evidence(
            Status.CERTIFIED,
            f"{each}range rate >= 2 {name} x {low:.6g} = {2 * speed * low:.6g} > 0 on the "
            f"blind set: certificate of {result.check.leaves} leaves ({result.proof.boxes} "
            f"boxes) accepted by the checker; {bounds}",
            details,
        )
    if result.proof.outcome == "refuted" and result.proof.point is not None:
        witness = point_witness(result.proof.point, params, aircraft, law)
        witness = witness or find_witness(params, law, aircraft)
        if witness is not None:
            details["witness"] = witness
            return Evidence(
                Status.REFUTED,
                f"prover's point share/v <= 0 at (c, e, lam) = ({witness['c']:.6g}, "
                f"{witness['e']:.6g}, {witness['lam']:g}); re-checked with {witness['aircraft']} "
                f"aircraft: both blind (bearings {witness['bearings_deg'][0]:.9g}, "
                f"{witness['bearings_deg'][1]:.9g} deg), i's share {witness['share_i']:.3g}, "
                f"range rate {witness['range_rate']:.3g}",
                details,
            )
        return Evidence(
            Status.INCONCLUSIVE,
            "prover's point has share/v <= 0, but no state re-checked by the controller closes "
            f"the range (too near the edge of the blind set); {bounds}",
            details,
        )
    reason = result.check.reason if result.check is not None else f"{result.proof.outcome}"
    return Evidence(
        Status.INCONCLUSIVE,
        f"no checked certificate ({reason} after {result.proof.boxes} boxes); {bounds}",
        details,
    )


def p1_instance(params: Params, law: PaperLaw = PaperLaw(), max_boxes: int = 20_000) -> Evidence:
    """Prop. 1 for two aircraft at ``params`` (see :func:`blind_pair_instance`)."""
    return blind_pair_instance(params, 2, law, max_boxes)


def p1n_instance(params: Params, law: PaperLaw = PaperLaw(), max_boxes: int = 20_000) -> Evidence:
    """Prop. 1 for a blind pair among ``N >= 3`` aircraft (see :func:`blind_pair_instance`)."""
    return blind_pair_instance(params, 3, law, max_boxes)


GRID_ALPHA_DEG = (95.0, 100.0, 110.0, 120.0, 135.0, 160.0, 180.0)
GRID_RHO_FRACTIONS = (0.1, 0.25, 0.5, 0.9)


@cache
def check_p1() -> Evidence:
    """Prop. 1 certified for the Sec. VI values and a grid of ``(alpha_s, rho)``."""
    main = p1_instance(Params())
    if main.status is not Status.CERTIFIED:
        return main
    grid = []
    for alpha_deg in GRID_ALPHA_DEG:
        for frac in GRID_RHO_FRACTIONS:
            alpha = math.radians(alpha_deg)
            p = Params(alpha_s=alpha, rho=frac * (alpha - HALF_PI))
            ev = p1_instance(p)
            grid.append({"alpha_s_deg": alpha_deg, "rho_deg": math.degrees(p.rho),
                         "status": str(ev.status), "boxes": ev.details["bnb"]["boxes"],
                         "lower": ev.details["bnb"]["lower"]})  # fmt: skip
            if ev.status is not Status.CERTIFIED:
                return Evidence(ev.status, f"grid point {alpha_deg} deg: {ev.summary}", ev.details)
    boxes = sum(g["boxes"] for g in grid)
    return Evidence(
        Status.CERTIFIED,
        f"Sec. VI: {main.summary}; also {len(grid)} grid points (alpha_s 95-180 deg, "
        f"0 < rho < alpha_s - pi/2) certified and checked, {boxes} boxes",
        {**main.details, "grid": grid},
    )


CHANGES_FROM_TWO = (
    "from 2 to N >= 3 aircraft: others that i senses make v range over [v_minus, v_plus] "
    "(eq. 11) and, through their avoidance terms, drive l up to +-l_sat(v) even with K_nav = 0 "
    "(eqs. 6, 14); share/v = c + lam sigma sin e is unchanged, so the sign is the same "
    "certificate with reach = 1 whenever K_z > 0 and K_nav + K_avoid > 0, and the bound on each "
    "member's share is v_minus x lower instead of v_plus x lower"
)
OLD_RULE_PROBE = {"K_nav": 0.0, "rho": -0.1}
"""Where the two-aircraft rule (``l = 0`` when ``K_nav = 0``) certifies what N = 3 refutes."""


@cache
def check_p1n() -> Evidence:
    """Prop. 1 for ``N >= 3`` aircraft at the Sec. VI values, and what changes from two.

    The evidence also runs both statements at ``K_nav = 0, rho = -0.1``: two aircraft are
    certified (no vertical drive), N >= 3 is refuted by a re-checked three-aircraft state.
    """
    main = p1n_instance(Params())
    probe = Params().replace(**OLD_RULE_PROBE)
    two, many = p1_instance(probe), p1n_instance(probe)
    details = {
        **main.details, "changes_from_two": CHANGES_FROM_TWO,
        "K_nav_0": {"params": OLD_RULE_PROBE, "two_aircraft": str(two.status),
                    "n_aircraft": str(many.status), "witness": many.details.get("witness")},
    }  # fmt: skip
    return Evidence(
        main.status,
        f"{main.summary}; N >= 3 vs 2: v in [v_minus, v_plus] and l up to +-l_sat through "
        f"others' avoidance terms even at K_nav = 0 (at K_nav = 0, rho = -0.1: two aircraft "
        f"{two.status}, N >= 3 {many.status} by a three-aircraft state)",
        details,
    )


# -- P1-closed-form: the sign of m* = v sin a - l_sat cos a ---------------------------------------


def closed_form_instance(params: Params, law: PaperLaw = PaperLaw()) -> Evidence:
    """The closed form ``m*/v`` is ``> 0`` at ``params``: a certificate with no variables.

    By P1-reduction ``m*`` is the infimum of i's share on the blind set (two aircraft). Its
    sign is certified by the checker; a negative sign is refuted only by a re-checked state.
    """
    result = attempt(
        "P1-closed-form",
        closed_form_expr(),
        (),
        (),
        blind_exact_params(params, 2),
        note="m*/v = sin a - sigma cos a, a = alpha_s - pi/2 (P1-reduction: the infimum)",
    )
    exact = infimum_per_speed(params)
    details: dict[str, Any] = {"exact_infimum_per_speed": exact, **result.summary()}
    if result.certified:
        details["certificate"] = result.certificate
        return Evidence(Status.CERTIFIED, f"m*/v = {exact:.6g} > 0 (checked certificate)",
                        details)  # fmt: skip
    if result.proof.outcome == "refuted":
        witness = find_witness(params, law)
        if witness is not None:
            details["witness"] = witness
            return Evidence(Status.REFUTED, f"m*/v = {exact:.6g} <= 0; re-checked state with "
                            f"range rate {witness['range_rate']:.3g}", details)  # fmt: skip
    return Evidence(
        Status.INCONCLUSIVE,
        f"m*/v = {exact:.3g}: sign not certified ({result.proof.outcome})",
        details,
    )


@cache
def check_closed_form() -> Evidence:
    return closed_form_instance(Params())
