"""Every property of fovca-verify, searched as ``fovca fuzz`` searches it, against the
controller under test.

Each property is one campaign of :func:`fovca_verify.campaigns.fuzz.fuzz`: the same falsifier
(``fovca fuzz``'s default method), the same space (``pair``, its default horizon), the same
shrinking, triage and counterexample files. Its strength (simulations per property) is
``--fovca-examples N``, or what ``--fovca-time SECONDS`` fits, or by default what
:data:`~fovca_verify.suite.strength.DEFAULT_SECONDS` fits at the throughput a short probe
measures, never fewer than :data:`~fovca_verify.suite.strength.FLOOR` nor more than fuzz's
default budget. A failing test names its counterexample file and the command that replays it;
the terminal summary gives per property the simulations, the method and the best margin.
A user's requirement (``--fovca-spec``, ``--fovca-spec-file``, ``--fovca-requirement``) is one
more property, searched, shrunk and triaged as ``fovca fuzz --spec`` does it; its test's id
is ``spec`` or ``requirement``.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

import pytest

from ..campaigns.fuzz import FuzzConfig, fuzz
from ..campaigns.runner import Pool
from ..engines.properties import PROPERTIES, campaign_properties
from ..findings.counterexample import Counterexample, replay_command
from ..model.loading import BUILTIN_CONTROLLERS, controller_spec, load_controller
from ..model.world import IDEAL
from ..requirements.property import RequirementProperty
from ..search.falsifiers import DEFAULT_FALSIFIER
from ..search.spaces import make_space
from .plugin import RESULTS
from .requirement import REQUIREMENT
from .strength import Strength, suite_strength

__all__ = [
    "pytest_generate_tests",
    "subject",
    "test_property_holds",
]


@pytest.fixture(scope="session")
def subject(pytestconfig: Any) -> dict[str, Any]:
    spec = pytestconfig.getoption("--fovca-controller")
    controller = load_controller(spec)
    space = make_space("pair", steps=pytestconfig.getoption("--fovca-steps"))
    out = pytestconfig.getoption("--fovca-out") or tempfile.mkdtemp(prefix="fovca-suite-")
    strength = suite_strength(
        space,
        controller,
        controller_spec(controller, None if spec in BUILTIN_CONTROLLERS else spec),
        DEFAULT_FALSIFIER,
        examples=pytestconfig.getoption("--fovca-examples"),
        seconds=pytestconfig.getoption("--fovca-time"),
        campaigns=len(PROPERTIES) + (pytestconfig.stash.get(REQUIREMENT, None) is not None),
    )
    pytestconfig.stash[RESULTS] = {"strength": strength.describe(), "properties": []}
    return {
        "spec": spec,
        "controller": controller,
        "strength": strength,
        "out": Path(out),
        "space": space,
    }


def pytest_generate_tests(metafunc: Any) -> None:
    """``prop``: every property worth a campaign in the pair space (ideal), then the user's
    requirement if one is given."""
    if "prop" not in metafunc.fixturenames:
        return
    props: list[str | RequirementProperty] = list(campaign_properties(IDEAL))
    own = metafunc.config.stash.get(REQUIREMENT, None)
    props += [] if own is None else [own]
    metafunc.parametrize("prop", props, ids=[p if isinstance(p, str) else p.name for p in props])


def test_property_holds(
    subject: dict[str, Any], prop: str | RequirementProperty, pytestconfig: Any,
    record_property: Any,
) -> None:  # fmt: skip
    strength: Strength = subject["strength"]
    controller = subject["controller"]
    spec = subject["spec"]
    config = FuzzConfig(
        space=subject["space"],
        controller=controller,
        controller_spec=controller_spec(controller, None if spec in BUILTIN_CONTROLLERS else spec),
        property=prop,
        method=DEFAULT_FALSIFIER,
        budget=strength.budget,
        max_reports=1,
        triage=True,
    )
    name = prop if isinstance(prop, str) else prop.name
    label = prop if isinstance(prop, str) else f"{prop.name} {prop.label!r}"
    out = subject["out"] / f"suite-{name}"
    summary = fuzz(config, out, Pool())
    line = (
        f"{label}: {summary.simulations} simulations by {summary.method} on "
        f"{summary.space['space']}, best margin "
        f"{summary.best_margin_words()}"
    )
    record_property("fovca", line)
    if not summary.counterexamples:
        pytestconfig.stash[RESULTS]["properties"].append(
            f"{line}: not refuted in {summary.simulations}"
        )
        return
    path = out / summary.counterexamples[0]
    cx = Counterexample.load(path)
    pytestconfig.stash[RESULTS]["properties"].append(
        f"{line}: REFUTED at simulation {summary.first_counterexample_at} ({path})"
    )
    what = (
        "a numerical fault (the run went non-finite)"
        if cx.kind == "numerical-fault"
        else f"margin {cx.margin:+.6g}"
    )
    verdict = (cx.triage or {}).get("verdict", "not triaged")
    pytest.fail(
        f"{label} violated by {spec}: {what}, first at simulation "
        f"{summary.first_counterexample_at} of {summary.simulations} by {summary.method} "
        f"(shrunk encounter in {path}; triage: {verdict}); "
        f"replay: {replay_command(path, cx.controller, cx.requirement)}",
        pytrace=False,
    )
