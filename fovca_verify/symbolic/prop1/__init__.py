"""Proposition 1: two aircraft that do not see each other do not close their range.

Geometry (Fig. 2). Let ``n`` be the unit vector from j to i, ``h_i = [cos th_i, sin th_i, 0]``
and ``c = h_i . n``. With the faithful bearing (Fig. 1), ``lambda_ij = angle(h_i, -n)``, so i is
blind to j iff ``lambda_ij > alpha_s`` iff ``c > s := sin(alpha_s - pi/2) = -cos(alpha_s)``.
When neither aircraft sees the other every weight ``beta_a beta_d`` is 0, so (eqs. 11, 14)
``v = v_plus`` and ``l = clamp(K_z z_t, +-l_sat)`` with ``z_t`` from the navigation field alone,
which reaches any value in ``[-l_sat, l_sat]`` by the choice of destination (``P1-model``
proves these model facts by sympy, eq. by eq.; P1, P1-N and P1-closed-form rest on it). The
range rate is

    d/dt ||q_i - q_j|| = n . qdot_i + (-n) . qdot_j,

and i's share is ``v c + l n_z``. Writing ``n_z = sin e``, ``c = cos e cos az``:

    v c + l sin e >= v c - L sqrt(1 - c^2) =: phi(c),      L = l_sat,

with equality at ``az = 0``, ``l = -L sign(e)``. ``phi`` is convex and, for ``c >= 0``,
increasing, so the infimum over the (open) blind set is
``m* = phi(s) = v sin a - L cos a`` with ``a = alpha_s - pi/2`` — not attained. Prop. 1 holds
iff ``m* >= 0`` iff ``L <= v tan a``; the paper's chain (eqs. 16–19) asks for the stronger
``L < v sin a``.

Statuses come from certificates (:mod:`.certificate`, re-checked by :mod:`.checker`): ``P1``
(two aircraft) and ``P1-N`` (a blind pair among ``N >= 3``) prove ``c + lam sigma sin e > 0``
on the closure of the blind set by arb bisection, or hold a negative point that a state run
through the controller confirms; ``P1-closed-form`` is the sign of ``m*`` alone. From two
aircraft to many: others that i senses set ``v`` anywhere in ``[v_minus, v_plus]`` and, by
their avoidance terms, drive ``l`` to ``+-l_sat`` even with ``K_nav = 0``.

Parts, in order (each module imports only the ones before it): :mod:`.statements` (the
statements as sympy expressions), :mod:`.numbers` (the model's vertical bound and ``m*`` in
arb), :mod:`.blind_set` (the certificate's function, domain and root box), :mod:`.witnesses`
(blind states re-checked with the controller), :mod:`.law_model` (P1-model),
:mod:`.blind_pair` (P1, P1-N, P1-closed-form), :mod:`.reduction` (P1-reduction),
:mod:`.chain` (P1-chain, P1-angles), :mod:`.boundary` (P1-boundary, P1-alpha) and
:mod:`.obligations` (the ledger's rows).
"""

from __future__ import annotations

from ...model.params import rho_boundary
from . import (
    blind_pair,
    blind_set,
    boundary,
    chain,
    law_model,
    numbers,
    obligations,
    reduction,
    statements,
    witnesses,
)
from .blind_pair import OLD_RULE_PROBE, check_p1n, closed_form_instance, p1_instance, p1n_instance
from .blind_set import (
    ALPHA,
    RHO,
    C,
    E,
    blind_domain_expr,
    blind_exact_params,
    blind_root,
    certify_blind_set,
    closed_form_expr,
    share_per_speed_expr,
    sigma_expr,
)
from .boundary import boundary_instance
from .law_model import V_MINUS, check_model, model_steps, vertical_target_expr
from .numbers import infimum_per_speed, margin_sign, reachable_climb, vertical_drive
from .obligations import OBLIGATIONS, P1_HYPOTHESES
from .statements import contribution_expr, margin_expr, phi_expr, rho_boundary_expr
from .witnesses import blind_state, recheck_state

__all__ = [
    "ALPHA",
    "OBLIGATIONS",
    "OLD_RULE_PROBE",
    "P1_HYPOTHESES",
    "RHO",
    "V_MINUS",
    "C",
    "E",
    "blind_domain_expr",
    "blind_exact_params",
    "blind_pair",
    "blind_root",
    "blind_set",
    "blind_state",
    "boundary",
    "boundary_instance",
    "certify_blind_set",
    "chain",
    "check_model",
    "check_p1n",
    "closed_form_expr",
    "closed_form_instance",
    "contribution_expr",
    "infimum_per_speed",
    "law_model",
    "margin_expr",
    "margin_sign",
    "model_steps",
    "numbers",
    "obligations",
    "p1_instance",
    "p1n_instance",
    "phi_expr",
    "reachable_climb",
    "recheck_state",
    "reduction",
    "rho_boundary",
    "rho_boundary_expr",
    "share_per_speed_expr",
    "sigma_expr",
    "statements",
    "vertical_drive",
    "vertical_target_expr",
    "witnesses",
]
