"""Compiled controllers: the kernel runs a user's njit law with its own margins and statuses."""

import pickle
import sys

import compiled_laws
import numpy as np
import pytest

from examples.compiled_faulty_law import controller as faulty
from examples.compiled_paper_law import controller as compiled_paper
from fovca_verify import compiled, paper_law
from fovca_verify.campaigns.runner import EvalSpec
from fovca_verify.engines.adapter import checked_commands
from fovca_verify.engines.compiled import (
    CompiledController,
    parameter_vector,
    runs_on_kernel,
)
from fovca_verify.engines.kernel import STATUS_NONFINITE, simulate_batch
from fovca_verify.engines.properties import trace_margins
from fovca_verify.engines.reference import simulate, summarize_scenarios
from fovca_verify.errors import ControllerError, InputError
from fovca_verify.model.law import PaperLaw
from fovca_verify.model.loading import controller_spec, load_controller
from fovca_verify.model.mutants import MUTANTS
from fovca_verify.model.params import Params, field_names
from fovca_verify.model.scenarios import example, fig5_scenario
from fovca_verify.search.evaluate import Evaluator, scenario_margins
from fovca_verify.search.spaces import PairSpace, SwarmSpace

cmod = sys.modules[
    "fovca_verify.engines.compiled"
]  # the attribute fovca_verify.compiled is the decorator


def _encounters(space, n=64, seed=0):
    x = np.random.default_rng(seed).random((n, space.dim))
    return space.decode(x)


def _run(law, enc, monitor=True):
    return simulate_batch(enc.q0, enc.theta0, enc.dest, enc.steps, enc.params, law, monitor=monitor)


def test_fields_are_the_declaration_order_and_the_index_names():
    assert field_names() == Params.FIELDS
    for k, name in enumerate(Params.FIELDS):
        assert getattr(cmod, name.upper()) == k
    p = Params(alpha_s=2.0, dt=0.1)
    assert parameter_vector(p)[cmod.ALPHA_S] == 2.0 and parameter_vector(p)[cmod.DT] == 0.1


@pytest.mark.parametrize("space", [PairSpace(steps=400), SwarmSpace(fleet=4, steps=200)])
def test_compiled_paper_law_equals_the_builtin_kernel(space):
    enc = _encounters(space)
    for monitor in (True, False):
        builtin, user = _run(paper_law, enc, monitor), _run(compiled_paper, enc, monitor)
        np.testing.assert_allclose(user.margins, builtin.margins, rtol=1e-9, atol=1e-9)
        np.testing.assert_array_equal(user.status, builtin.status)
        np.testing.assert_array_equal(user.where, builtin.where)


def test_compiled_faulty_law_is_the_printed_eq3_mutant():
    enc = _encounters(PairSpace(steps=400))
    mutant = MUTANTS["printed-eq3"].law
    a, b = _run(mutant, enc), _run(faulty, enc)
    np.testing.assert_allclose(b.margins, a.margins, rtol=1e-9, atol=1e-9)
    assert np.any(a.margins[:, 0] != _run(paper_law, enc).margins[:, 0])  # the fault shows


def test_runs_are_deterministic_and_copies_of_the_state():
    enc = _encounters(PairSpace(steps=300), n=16)
    first, second = _run(compiled_paper, enc), _run(compiled_paper, enc)
    np.testing.assert_array_equal(first.margins, second.margins)
    np.testing.assert_array_equal(first.final_q, second.final_q)
    dest = enc.dest.copy()
    np.testing.assert_array_equal(
        _run(compiled_laws.scribbler, enc).margins, _run(compiled_laws.straight, enc).margins
    )
    np.testing.assert_array_equal(enc.dest, dest)


@pytest.mark.parametrize("law", [compiled_laws.nan_after_ten_seconds, compiled_laws.forgets_v])
def test_nonfinite_or_unwritten_commands_are_a_nonfinite_run(law):
    s = example("head-on")
    result = simulate_batch(s.q0[None], s.theta0[None], s.dest[None], s.steps, s.params, law)
    assert result.status[0] == STATUS_NONFINITE and np.all(np.isnan(result.margins[0]))
    assert simulate(s, law).status == "nonfinite"
    ok = simulate_batch(s.q0[None], s.theta0[None], s.dest[None], s.steps, s.params,
                        compiled_laws.straight)  # fmt: skip
    assert ok.status[0] != STATUS_NONFINITE and np.isfinite(ok.margins[0, 0])


def test_plain_controller_form_matches_the_law_on_every_path():
    s = fig5_scenario(0, 3, steps=400)
    got = checked_commands(compiled_paper, s.q0, s.theta0, s.dest, s.params)
    want = paper_law(s.q0, s.theta0, s.dest, s.params)
    for a, b in zip(got, want, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)
    kernel = scenario_margins(s, compiled_paper)
    engine = trace_margins(simulate(s, compiled_paper))
    assert kernel["separation"].value == pytest.approx(engine["separation"].value, abs=1e-6)
    assert summarize_scenarios([s], compiled_paper) == summarize_scenarios([s], paper_law)


def test_routing_and_the_worker_rebuild():
    space = PairSpace(steps=300)
    x = np.random.default_rng(1).random((40, space.dim))
    for prop in ("separation", "blind-approach"):
        a = Evaluator(space, paper_law, prop)(x)
        b = Evaluator(space, compiled_paper, prop)(x)
        np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-9)
    assert runs_on_kernel(compiled_paper) and runs_on_kernel(PaperLaw())
    assert not runs_on_kernel(compiled_paper.__call__)
    path = "examples.compiled_paper_law:controller"
    assert load_controller(path) is compiled_paper
    assert controller_spec(compiled_paper) == {"import": path}
    spec = EvalSpec(space, compiled_paper, "separation", {"import": path})
    rebuilt = pickle.loads(pickle.dumps(spec))
    assert rebuilt.controller is compiled_paper  # re-imported by path (the same module here)


def test_bad_laws_are_one_clear_error():
    assert compiled is cmod.compiled
    with pytest.raises(InputError, match=r"not a numba\.njit function"):
        compiled(lambda q, theta, dest, p, u, l, v: None)
    with pytest.raises(ControllerError, match="wrong_arity does not compile"):
        compiled_laws.wrong_arity.kernel_law()
    assert isinstance(compiled_laws.straight, CompiledController)
    assert repr(compiled_laws.straight) == "compiled(compiled_laws:straight)"
