"""Every property of fovca-verify, as a hypothesis test against the controller under test."""

from __future__ import annotations

import contextlib
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, target
from hypothesis import strategies as st

from fovca_verify.campaigns.fuzz import FuzzConfig, make_counterexample
from fovca_verify.campaigns.runner import Pool
from fovca_verify.campaigns.timebudget import budget_for_time, campaign_probe
from fovca_verify.compiled import runs_on_kernel
from fovca_verify.controller import PaperLaw
from fovca_verify.findings.counterexample import replay_command
from fovca_verify.loading import controller_spec, load_controller
from fovca_verify.properties import campaign_properties
from fovca_verify.search.evaluate import Evaluator, ranked
from fovca_verify.search.spaces import PairSpace
from fovca_verify.suite.plugin import TIME_NOTE
from fovca_verify.world import IDEAL


@pytest.fixture(scope="session")
def subject(pytestconfig: Any) -> dict[str, Any]:
    spec = pytestconfig.getoption("--fovca-controller")
    controller = load_controller(spec)
    space = PairSpace(steps=pytestconfig.getoption("--fovca-steps"))
    out = pytestconfig.getoption("--fovca-out") or tempfile.mkdtemp(prefix="fovca-suite-")
    return {
        "spec": spec,
        "controller": controller,
        "examples": _examples(pytestconfig, controller, space),
        "out": Path(out),
        "space": space,
    }


def _examples(pytestconfig: Any, controller: Any, space: PairSpace) -> int:
    """``--fovca-examples``, or what ``--fovca-time`` fits (a probe of hypothesis on this
    controller; the count is noted in the summary so that ``--fovca-examples`` replays it)."""
    examples = pytestconfig.getoption("--fovca-examples")
    seconds = pytestconfig.getoption("--fovca-time")
    if seconds is None:
        return int(examples or (200 if runs_on_kernel(controller) else 25))
    measure = campaign_probe(space, controller, None, "separation", "hypothesis", 0, Pool())
    timed = budget_for_time(seconds, measure, share=1.0 / len(campaign_properties(IDEAL)))
    pytestconfig.stash[TIME_NOTE] = (
        f"fovca: --fovca-time {seconds:g} -> --fovca-examples {timed.budget} per property "
        f"({timed.rate:.3g} examples/s measured)"
    )
    return timed.budget


def _report(subject: dict[str, Any], prop: str, x: np.ndarray, margin: float) -> str:
    controller = subject["controller"]
    spec = controller_spec(
        controller, None if isinstance(controller, PaperLaw) else subject["spec"]
    )
    config = FuzzConfig(
        space=subject["space"],
        controller=controller,
        controller_spec=spec,
        property=prop,
        method="hypothesis",
        triage=True,
    )
    cx = make_counterexample(config, 0, x)
    subject["out"].mkdir(parents=True, exist_ok=True)
    path = cx.save(subject["out"] / f"suite-{prop}.json", controller=controller)
    verdict = (cx.triage or {}).get("verdict", "")
    what = (
        "a numerical fault (the run went non-finite)"
        if cx.kind == "numerical-fault"
        else (f"margin {margin:+.6g}")
    )
    return (
        f"{prop} violated by {subject['spec']}: {what} "
        f"(shrunk state in {path}; triage: {verdict}); "
        f"replay: {replay_command(path, cx.controller)}"
    )


@pytest.mark.parametrize("prop", list(campaign_properties(IDEAL)))  # the pair space: ideal
def test_property_holds(subject: dict[str, Any], prop: str) -> None:
    evaluator = Evaluator(subject["space"], subject["controller"], prop)
    unit = st.floats(0.0, 1.0, allow_nan=False)
    failures: list[tuple[np.ndarray, float]] = []

    @settings(
        max_examples=subject["examples"],
        deadline=None,
        database=None,
        suppress_health_check=list(HealthCheck),
    )
    @given(st.lists(unit, min_size=evaluator.dim, max_size=evaluator.dim))
    def check(point: list[float]) -> None:
        margin = float(evaluator(np.array([point]))[0])
        target(-float(ranked(np.array([margin]))[0]), label="margin")
        if evaluator.violated(margin):
            failures.append((np.array(point), margin))
            raise AssertionError(f"margin {margin}")

    with contextlib.suppress(AssertionError):  # the failures list holds what failed
        check()
    if failures:
        x, margin = failures[-1]  # hypothesis replays the shrunk example last
        pytest.fail(_report(subject, prop, x, margin), pytrace=False)
