"""Issue 21: a third-party failure is a verdict, never a traceback; the versions on record.

Each wrapped call is fed every exception type its library documents (a fake raising it), and
must end as ``inconclusive`` (or "no estimate") with the library's own message, the exit code
keeping its meaning. The list of versions must name every library the package imports.
"""

from __future__ import annotations

import ast
import json
import sys
from pathlib import Path

import numpy as np
import pytest

import fovca_verify
from fovca_verify import libraries
from fovca_verify.errors import EnvironmentFault, InputError
from fovca_verify.libraries import LibraryFailure, calling, errors_of, own_callback

LIBRARIES = ("openturns", "scipy", "sympy", "flint", "distributed")


def documented(library: str) -> list[type[BaseException]]:
    return list(errors_of(library))


def an(error_type: type[BaseException], text: str = "the library's own words") -> BaseException:
    return error_type(text)


@pytest.mark.parametrize(
    ("library", "error_type"),
    [(lib, t) for lib in LIBRARIES for t in errors_of(lib)],
    ids=lambda v: v if isinstance(v, str) else v.__name__,
)
def test_every_documented_failure_becomes_a_library_failure(library, error_type):
    with pytest.raises(LibraryFailure) as caught, calling(library, "the call"):
        raise an(error_type, "first line\nsecond line")
    failure = caught.value
    assert failure.library == library and isinstance(failure, EnvironmentFault)
    assert failure.line == f"{library} the call failed: {error_type.__name__}: first line"
    assert not failure.retry  # the same command fails again on the same library


def test_the_toolkits_own_errors_and_callbacks_pass_through():
    with pytest.raises(InputError), calling("scipy", "x"):
        raise InputError("a user's mistake")

    @own_callback
    def objective() -> None:
        raise ValueError("the controller's own fault")

    with pytest.raises(ValueError, match="the controller's own fault"), calling("scipy", "x"):
        objective()
    with pytest.raises(KeyError), calling("scipy", "x"):  # not a type scipy documents
        raise KeyError("ours")


def test_several_libraries_name_the_one_whose_code_raised():
    import sympy as sp

    with pytest.raises(LibraryFailure) as caught, calling(("flint", "sympy"), "check"):
        sp.sympify("x +* 2")  # a ValueError raised inside sympy (a type flint documents too)
    assert caught.value.library == "sympy"


def test_an_unknown_library_is_refused():
    with pytest.raises(ValueError, match="library 'left-pad'"):
        errors_of("left-pad")


# --- scipy: differential evolution and solve_ivp -------------------------------------------


@pytest.mark.parametrize("error_type", documented("scipy"), ids=lambda t: t.__name__)
def test_differential_evolution_failing_stops_the_search_inconclusive(monkeypatch, tmp_path,
                                                                      error_type):  # fmt: skip
    import scipy.optimize

    from fovca_verify.campaigns.fuzz import FuzzConfig, fuzz
    from fovca_verify.model.law import PaperLaw
    from fovca_verify.model.loading import controller_spec
    from fovca_verify.search.spaces import PairSpace

    calls = []

    def failing(objective, bounds, **kwargs):
        calls.append(objective(np.full((len(bounds), 10), 0.5)))  # one generation, then fail
        raise an(error_type, "the population went degenerate")

    monkeypatch.setattr(scipy.optimize, "differential_evolution", failing)
    config = FuzzConfig(space=PairSpace(steps=60), controller=PaperLaw(),
                        controller_spec=controller_spec(PaperLaw()), method="de", budget=100,
                        triage=False)  # fmt: skip
    summary = fuzz(config, tmp_path)
    assert calls and summary.simulations == 10 and summary.first_counterexample_at is None
    assert summary.stopped is not None and "scipy differential_evolution failed" in summary.stopped
    assert "inconclusive" in (tmp_path / "summary.md").read_text()
    assert json.loads((tmp_path / "summary.json").read_text())["stopped"] == summary.stopped


@pytest.mark.parametrize("error_type", documented("scipy"), ids=lambda t: t.__name__)
def test_solve_ivp_failing_leaves_the_continuous_tier_inconclusive(monkeypatch, error_type):
    import scipy.integrate

    from fovca_verify.findings.triage import continuous_tier
    from fovca_verify.model.law import PaperLaw
    from fovca_verify.model.scenarios import Scenario

    def failing(*args, **kwargs):
        raise an(error_type, "step size underflow")

    monkeypatch.setattr(scipy.integrate, "solve_ivp", failing)
    head_on = Scenario(
        np.array([[-10, 0, 0], [10, 0, 0]]),
        np.array([0.0, np.pi]),
        np.array([[100, 0, 0], [-100, 0, 0]]),
        40,
    )
    tier = continuous_tier(head_on, PaperLaw(), "separation")
    assert tier.status == "inconclusive" and "scipy solve_ivp failed" in str(tier.reason)


# --- sympy and python-flint: the ledger ----------------------------------------------------


@pytest.mark.parametrize("error_type", documented("sympy"), ids=lambda t: t.__name__)
def test_a_sympy_step_that_raises_is_inconclusive(error_type):
    from fovca_verify.symbolic.obligation import Status
    from fovca_verify.symbolic.tools import sympy_step

    def check() -> str:
        raise an(error_type, "solveset cannot decide this")

    step = sympy_step("a-step", check)
    assert step.status is Status.INCONCLUSIVE and "solveset cannot decide this" in step.text


@pytest.mark.parametrize("library", ["sympy", "flint"])
def test_an_obligation_whose_check_raises_is_inconclusive_not_a_crash(library):
    from fovca_verify.symbolic.obligation import Obligation, Status, evaluate

    types = documented(library)

    for error_type in types:

        def check(error_type=error_type):
            raise an(error_type, "arb: the ball straddles the branch cut")

        ob = Obligation(id="T", equations="(0)", title="a test", statement=lambda: "x > 0",
                        hypotheses=(), check=check)  # fmt: skip
        entry = evaluate(ob, None, lambda identifier: Status.PROVED)
        assert entry.status is Status.INCONCLUSIVE, error_type
        assert "the ball straddles the branch cut" in entry.evidence


# --- Dask ----------------------------------------------------------------------------------


@pytest.mark.parametrize("error_type", [RuntimeError, ValueError], ids=lambda t: t.__name__)
def test_a_cluster_that_refuses_to_start_is_an_environment_fault(monkeypatch, error_type):
    distributed = pytest.importorskip("distributed")
    from fovca_verify.campaigns.runner import ExecutorChoice, Pool

    def refusing(*args, **kwargs):
        raise an(error_type, "unsupported configuration")

    monkeypatch.setattr(distributed, "LocalCluster", refusing)
    with (
        Pool(ExecutorChoice.parse("dask-local:2", None)) as pool,
        pytest.raises(LibraryFailure) as caught,
    ):
        pool.executor()
    assert isinstance(caught.value, EnvironmentFault)  # exit code 3 from the command
    assert "distributed dask-local:2 start-up failed" in str(caught.value)
    assert "unsupported configuration" in str(caught.value)


# --- the versions on record ----------------------------------------------------------------


def third_party_imports(package: Path) -> set[str]:
    """The top-level modules outside the standard library that the package imports."""
    names: set[str] = set()
    for path in package.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                names.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
                names.add(node.module.split(".")[0])
    return {n for n in names if n not in sys.stdlib_module_names and n != "fovca_verify"}


def test_every_library_the_package_imports_is_on_record():
    imported = third_party_imports(Path(fovca_verify.__file__).parent)
    assert {"numpy", "sympy", "openturns", "flint", "distributed"} <= imported  # the walk works
    missing = imported - set(libraries.DISTRIBUTIONS)
    assert not missing, f"imported but not in libraries.DISTRIBUTIONS: {sorted(missing)}"


def test_version_verbose_lists_each_library_in_use(cli):
    code, out, err = cli("--version", "--verbose")
    listed = dict(line.split(None, 1) for line in out.splitlines())
    assert code == 0 and err == ""
    assert listed["fovca-verify"] == fovca_verify.__version__
    assert set(libraries.DISTRIBUTIONS.values()) <= set(listed)
    assert listed["numpy"] == np.__version__
    code, out, _ = cli("--version")
    assert code == 0 and out == f"fovca-verify {fovca_verify.__version__}\n"


def test_a_counterexample_fingerprint_records_every_library():
    from fovca_verify.findings.fingerprint import changes, fingerprint

    now = fingerprint({"law": "paper"})
    assert set(libraries.DISTRIBUTIONS.values()) <= set(now["versions"])
    old = {**now, "versions": {k: now["versions"][k] for k in ("numpy", "scipy")}}
    assert changes(old, now) == []  # what an older file did not record is unknown, not changed
