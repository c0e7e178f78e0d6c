"""The trusted checker: accepts a real certificate, rejects each way of breaking one."""

from __future__ import annotations

import copy
import json

import pytest
from narrow import present

from fovca_verify import Params
from fovca_verify.symbolic.checker import check, parse_srepr
from fovca_verify.symbolic.prop1 import certify_blind_set, rho_boundary


@pytest.fixture(scope="module")
def certificate():
    """P1's certificate near the rho boundary: a tree of many leaves, some infeasible."""
    rho = present(rho_boundary(Params().alpha_s))[0] + 1e-6
    result = certify_blind_set(Params(rho=rho))
    assert result.certified and result.certificate is not None
    return json.loads(json.dumps(result.certificate.to_dict()))


@pytest.fixture
def cert(certificate):
    return copy.deepcopy(certificate)


def nodes(node):
    yield node
    for child in node.get("children", []):
        yield from nodes(child)


def first(cert, key):
    return next(n for n in nodes(cert["tree"]) if key in n)


def contains(node, c, e):
    (c_lo, c_hi), (e_lo, e_hi), _ = (tuple(map(eval_exact, pair)) for pair in node["box"])
    return c_lo <= c <= c_hi and e_lo <= e <= e_hi


def eval_exact(text):
    from fractions import Fraction

    return Fraction(text)


def rejected(cert, *words):
    result = check(cert)
    assert not result.valid, "checker accepted a broken certificate"
    for word in words:
        assert word in result.reason, result.reason
    return result.reason


def test_accepts_a_real_certificate(cert):
    result = check(cert)
    assert result.valid, result.reason
    assert result.leaves == sum(1 for n in nodes(cert["tree"]) if "split" not in n) > 20
    assert any("infeasible" in n for n in nodes(cert["tree"]))


def test_rejects_a_truncated_tree(cert):
    inner = first(cert, "split")
    del inner["split"], inner["children"]
    rejected(cert, "truncated")


def test_rejects_a_missing_child(cert):
    first(cert, "split")["children"].pop()
    rejected(cert, "two halves")


def test_rejects_overlapping_children(cert):
    inner = first(cert, "split")
    k = cert["variables"].index(inner["split"]["variable"])
    lo = inner["box"][k][0]
    inner["children"][1]["box"][k][0] = lo  # the second half starts where the first does
    rejected(cert, "half")


def test_rejects_a_gap(cert):
    inner = first(cert, "split")
    k = cert["variables"].index(inner["split"]["variable"])
    at, hi = eval_exact(inner["split"]["at"]), eval_exact(inner["box"][k][1])
    inner["children"][1]["box"][k][0] = str((at + hi) / 2)
    rejected(cert, "half")


def test_rejects_a_split_outside_its_interval(cert):
    inner = first(cert, "split")
    k = cert["variables"].index(inner["split"]["variable"])
    inner["split"]["at"] = inner["box"][k][1]  # at the end: not strictly inside
    rejected(cert, "strictly inside")


@pytest.mark.parametrize("value", [0.5, "1e-3", "0.5e0", "nan", "inf", None])
def test_rejects_a_float_endpoint(cert, value):
    cert["root"][0][0] = value
    rejected(cert, "root", "exact")


@pytest.mark.parametrize("value", [0.0872664625997165, "8.7e-2"])
def test_rejects_a_float_param(cert, value):
    cert["params"]["rho"] = value
    rejected(cert, "param rho", "exact")


def test_rejects_a_float_in_the_function(cert):
    cert["function"] = cert["function"].replace("Integer(-1)", "Float('-1.0', precision=53)", 1)
    rejected(cert, "Float")


def test_rejects_a_lower_bound_that_does_not_hold(cert):
    first(cert, "lower")["lower"] = "1"
    rejected(cert, "not >= lower")


def test_rejects_a_zero_lower_bound(cert):
    first(cert, "lower")["lower"] = "0"
    rejected(cert, "lower")


def test_rejects_a_wrong_function(cert):
    # the share with its vertical part doubled: the stated bounds no longer hold
    cert["function"] = cert["function"].replace("Symbol('lam')", "Mul(Integer(2), Symbol('lam'))")
    rejected(cert, "not >= lower")


def test_rejects_an_unknown_symbol(cert):
    cert["function"] = cert["function"].replace("Symbol('reach')", "Symbol('K_nav')")
    rejected(cert, "K_nav")


def test_rejects_a_feasible_leaf_marked_infeasible(cert):
    leaf = next(n for n in nodes(cert["tree"]) if "lower" in n and contains(n, 0.6, 0.1))
    del leaf["lower"]
    leaf["infeasible"] = "claimed"
    rejected(cert, "infeasible")


def test_rejects_infeasible_leaves_without_a_domain(cert):
    cert["domain"] = None
    rejected(cert, "infeasible")


def test_rejects_a_variable_claimed_affine_that_is_not(cert):
    cert["affine"] = ["e"]
    rejected(cert, "affine")


@pytest.mark.parametrize(
    "text",
    ["__import__('os').system('true')", "Add('x', Integer(1))", "Symbol(Symbol('x'))",
     "Integer(1.5)", "exp(Symbol('x'))", "Add(", "Symbol('x').evalf()"],
)  # fmt: skip
def test_srepr_outside_the_whitelist_is_refused(text):
    from fovca_verify.symbolic.checker import CertificateError

    with pytest.raises(CertificateError):
        parse_srepr(text, "function")


def test_not_an_object():
    assert not check([1, 2]).valid
