"""The fingerprint of a finding, and the consent rule of the one loader every reader uses."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import sys
from pathlib import Path

import pytest

from fovca_verify.findings.counterexample import Counterexample
from fovca_verify.findings.fingerprint import (
    changes,
    controller_changed,
    controller_identity,
    fingerprint,
)
from fovca_verify.model.loading import (
    Consent,
    ConsentError,
    ControllerLoadError,
    controller_from_spec,
    controller_spec,
    load_controller,
)
from fovca_verify.model.mutants import MUTANTS

CORPUS = Path(__file__).parents[2] / "fuzz" / "corpus"
LAW = "from fovca_verify import paper_law\n\n\ndef law(q, theta, dest, params):\n" \
      "    return paper_law(q, theta, dest, params)\n"  # fmt: skip


def test_an_import_path_is_its_source_file_hash_and_path_in_its_package(tmp_path, monkeypatch):
    package = tmp_path / "fp_pkg" / "sub"
    package.mkdir(parents=True)
    (tmp_path / "fp_pkg" / "__init__.py").write_text(LAW)
    (package / "__init__.py").write_text("")
    (package / "mod.py").write_text(LAW)
    monkeypatch.syspath_prepend(str(tmp_path))
    for spec, path in [("fp_pkg.sub.mod:law", "fp_pkg/sub/mod.py"),
                       ("fp_pkg:law", "fp_pkg/__init__.py")]:  # fmt: skip
        load_controller(spec)
        identity = controller_identity({"import": spec})
        assert identity["path"] == path
        assert identity["sha256"] == hashlib.sha256((tmp_path / path).read_bytes()).hexdigest()


def test_a_built_in_law_is_its_fields_and_the_environment_is_recorded():
    spec = controller_spec(MUTANTS["printed-eq3"].law)
    found = fingerprint(spec)
    assert found["controller"] == spec
    assert found["versions"]["python"].startswith(f"{sys.version_info[0]}.")
    assert found["cpu"]["machine"] and isinstance(found["cpu"]["numpy_dispatch"], list)
    assert changes(found, fingerprint(spec)) == []


def test_changes_name_each_item_and_whether_the_controller_changed():
    now = fingerprint(controller_spec(MUTANTS["printed-eq3"].law))
    law = {**now["controller"]["law"], "bearing": "faithful"}
    stored = {**now, "controller": {"law": law}, "cpu": {**now["cpu"], "numba_cpu": "old"}}
    items = changes(stored, now)
    assert [c.item for c in items] == ["controller.law", "cpu.numba_cpu"]
    assert controller_changed(stored, items)
    assert not controller_changed(stored, items[1:])


def test_old_files_load_without_a_fingerprint_and_new_ones_round_trip(tmp_path):
    data = json.loads((CORPUS / "printed-eq3.json").read_text())
    del data["fingerprint"]  # as written before fingerprints
    old = Counterexample.from_dict(data)
    assert old.fingerprint is None
    new = dataclasses.replace(old, fingerprint=fingerprint(old.controller))
    new.save(tmp_path / "cx.json", plot=False)
    assert Counterexample.load(tmp_path / "cx.json").fingerprint == new.fingerprint


EVIL = "from pathlib import Path\nPath({marker!r}).write_text('ran')\nlaw = print\n"


def test_a_spec_naming_a_module_is_refused_without_consent_and_nothing_runs(tmp_path, monkeypatch):
    marker = tmp_path / "ran.txt"
    (tmp_path / "fp_evil.py").write_text(EVIL.format(marker=str(marker)))
    monkeypatch.syspath_prepend(str(tmp_path))
    for consent in (None, Consent(), Consent(controller="fp_evil:other")):
        with pytest.raises(ConsentError, match="wants to import module 'fp_evil'"):
            controller_from_spec({"import": "fp_evil:law"}, consent, "a file")
    assert not marker.exists() and "fp_evil" not in sys.modules
    assert controller_from_spec({"law": {"bearing": "printed"}}) == MUTANTS["printed-eq3"].law


def test_trusting_a_file_never_imports_from_the_current_directory(tmp_path, monkeypatch):
    marker = tmp_path / "ran.txt"
    (tmp_path / "fp_here.py").write_text(EVIL.format(marker=str(marker)))
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend("")  # as python -m and python -c do
    before = list(sys.path)
    with pytest.raises(ControllerLoadError, match="cannot import 'fp_here'"):
        controller_from_spec({"import": "fp_here:law"}, Consent(trust_file=True))
    assert sys.path == before and not marker.exists()
    assert controller_from_spec({"import": "fp_here:law"}, Consent("fp_here:law")) is print
    assert marker.exists() and os.getcwd() in sys.path  # named by the user: from here
    sys.modules.pop("fp_here")
