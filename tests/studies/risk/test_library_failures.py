"""Issue 21: every failure OpenTURNS documents is "no estimate" with its own line, never a
traceback; a controller's fault inside OpenTURNS' callback stays the controller's."""

from __future__ import annotations

import json

import pytest

from fovca_verify.libraries import errors_of


def documented(library: str) -> list[type[BaseException]]:
    return list(errors_of(library))


def an(error_type: type[BaseException], text: str) -> BaseException:
    return error_type(text)


class RaisingAlgorithm:
    """Stands for an OpenTURNS algorithm whose ``run`` raises ``error``."""

    error: BaseException = RuntimeError("unset")

    def __init__(self, *args, **kwargs) -> None:
        pass

    def __getattr__(self, name):
        if name.startswith("set"):
            return lambda *a, **k: None
        if name.startswith("get"):  # a failed run has no steps
            raise self.error
        raise AttributeError(name)

    def run(self) -> None:
        raise self.error


@pytest.fixture
def raising_openturns(monkeypatch):
    ot = pytest.importorskip("openturns")

    def install(name: str, error: BaseException) -> None:
        fake = type(f"Raising{name}", (RaisingAlgorithm,), {"error": error})
        monkeypatch.setattr(ot, name, fake)

    return install


@pytest.mark.parametrize("error_type", documented("openturns"), ids=lambda t: t.__name__)
def test_form_failing_in_any_documented_way_is_no_estimate(risk_config, raising_openturns,
                                                           error_type):  # fmt: skip
    from fovca_verify.studies.risk import study as risk

    raising_openturns("FORM", an(error_type, "No feasible point found during optimization"))
    e = risk.estimate(risk_config("closest-gap<0.5", "form", 50)).estimate
    assert e.probability is None and e.note.startswith("FORM failed: openturns FORM.run")
    assert "No feasible point found during optimization" in e.note


@pytest.mark.parametrize("estimator", ["subset", "nais", "ce-is"])
@pytest.mark.parametrize("error_type", documented("openturns"), ids=lambda t: t.__name__)
def test_adaptive_estimators_failing_are_no_estimate(risk_config, raising_openturns, estimator,
                                                     error_type):  # fmt: skip
    from fovca_verify.studies.risk import study as risk

    name = {"subset": "SubsetSampling", "nais": "NAIS",
            "ce-is": "StandardSpaceCrossEntropyImportanceSampling"}[estimator]  # fmt: skip
    raising_openturns(name, an(error_type, "Error: the event is not reachable"))
    e = risk.estimate(risk_config("closest-gap<0.5", estimator, 100)).estimate
    assert e.probability is None and e.levels == []
    assert "the event is not reachable" in e.note and "openturns" in e.note


def test_a_controller_fault_inside_an_openturns_callback_is_the_controllers(risk_config):
    """OpenTURNS raises the callback's exception again: it must not become 'no estimate'."""
    from fovca_verify.errors import ControllerError
    from fovca_verify.studies.risk.estimators import form
    from fovca_verify.studies.risk.events import LimitState

    config = risk_config("closest-gap<0.5", "form", 50)
    g = LimitState(config.model, config.controller, config.event)

    def broken(z):
        raise ControllerError("controller broken returned NaN")

    g.__class__ = type("Broken", (LimitState,), {"__call__": lambda self, z: broken(z)})
    with pytest.raises(ControllerError, match="returned NaN"):
        form(g, 50, 0)


@pytest.mark.parametrize("error_type", documented("openturns"), ids=lambda t: t.__name__)
def test_sobol_failing_is_not_computed(monkeypatch, raising_openturns, error_type):
    from fovca_verify.model.law import PaperLaw
    from fovca_verify.search.encounters import default_model
    from fovca_verify.search.spaces import make_space
    from fovca_verify.studies.risk.sobol import sobol_indices

    raising_openturns("SaltelliSensitivityAlgorithm", an(error_type, "sample too small"))
    result = sobol_indices(default_model(make_space("fig5")), PaperLaw(), 4, 0)
    assert "inputs" not in result and "sample too small" in result["note"]


def test_risk_form_is_one_line_exit_0_and_recorded(cli, tmp_path):
    """The issue's command on the installed OpenTURNS (1.28 raises where 1.27 returned)."""
    code, out, err = cli("risk", "--event", "closest-gap<0.5", "--estimator", "form",
                         "--budget", 600, "--out", tmp_path)  # fmt: skip
    assert code == 0 and err == "" and "Traceback" not in out
    estimate = json.loads((tmp_path / "risk.json").read_text())["estimate"]
    if estimate["probability"] is None:  # the releases that find no feasible point
        line = [s for s in out.splitlines() if "form: no estimate" in s]
        assert len(line) == 1 and "FORM failed" in line[0]
        assert estimate["note"].startswith("FORM failed")
