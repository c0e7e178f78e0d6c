"""The statements of Prop. 1 as sympy expressions (eqs. 12, 16-19)."""

from __future__ import annotations

import sympy as sp

from .. import symbols as sym

__all__ = [
    "chain_statement",
    "contribution_expr",
    "margin_expr",
    "p1_statement",
    "p1n_statement",
    "phi_expr",
    "reduction_statement",
    "rho_boundary_expr",
]

# -- the statements ------------------------------------------------------------------------


def contribution_expr() -> sp.Expr:
    r"""i's share of the range rate on the blind set, ``v cos e cos az + lam L sin e``.

    .. math::

        v_n = v \cos e \cos az + \lambda L \sin e, \qquad L = l_{sat}

    Eq. (16) compares its two parts: ``v_{h,n} = v c`` and ``v_{z,n} = l n_z``, ``l = lam L``.
    """
    return sym.v * sp.cos(sym.e) * sp.cos(sym.az) + sym.lam * sym.L * sp.sin(sym.e)


def phi_expr(arg: sp.Expr = sym.c) -> sp.Expr:
    r"""The worst case over the vertical command at fixed ``c``: ``v c - L sqrt(1 - c^2)``.

    .. math::

        \phi(c) = v c - L \sqrt{1 - c^2}
    """
    return sym.v * arg - sym.L * sp.sqrt(1 - arg**2)


def margin_expr() -> sp.Expr:
    r"""The exact infimum ``m* = v sin a - L cos a`` (``a = alpha_s - pi/2``), Prop. 1.

    .. math::

        m^* = v \sin a - l_{sat} \cos a, \qquad a = \alpha_s - \frac{\pi}{2}
    """
    return sym.v * sp.sin(sym.a) - sym.L * sp.cos(sym.a)


def rho_boundary_expr() -> sp.Expr:
    r"""``rho* = a - asin(tan a)``: below it (and for ``tan a < 1``) Prop. 1 fails.

    .. math::

        \rho^* = a - \arcsin(\tan a)
    """
    return sym.a - sp.asin(sp.tan(sym.a))


def p1_statement() -> sp.Expr:
    """Prop. 1: on the mutual-blind set the commanded velocities do not reduce the range."""
    return sp.Ge(sp.Symbol("range_rate_on_blind_set", real=True), 0)


def p1n_statement() -> sp.Expr:
    """Prop. 1 for N aircraft: ``n . qdot_i >= 0`` and ``-n . qdot_j >= 0`` on the blind set."""
    return sp.Ge(sp.Symbol("own_share_on_blind_set", real=True), 0)


def reduction_statement() -> sp.Expr:
    """``inf_{blind} (n . qdot_i) = v sin a - L cos a`` (Prop. 1, eqs. 16–19 made exact)."""
    return sp.Eq(sp.Symbol("inf_blind_share", real=True), margin_expr())


def chain_statement() -> sp.Expr:
    r"""Eq. (19): ``v sin mu >= v sin a > v sin(a - rho) = l_sat >= |l| cos gamma``.

    .. math::

        v \sin\mu \ge v \sin a > v \sin(a - \rho) = l_{sat} \ge |l| \cos\gamma
    """
    mu, gamma = sp.symbols("mu gamma", positive=True)
    return sp.And(
        sym.v * sp.sin(mu) >= sym.v * sp.sin(sym.a),
        sym.v * sp.sin(sym.a) > sym.v * sp.sin(sym.a - sym.rho_pos),
        sym.v * sp.sin(sym.a - sym.rho_pos) >= sym.L * sp.cos(gamma),
    )
