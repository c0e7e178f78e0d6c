"""The lowest versions ``pyproject.toml`` allows: pinned from its bounds, and tested (issue 21).

The default run checks the constraints file itself; the ``slow`` test installs those versions
in a fresh virtual environment and runs the default tests there (``.ci/lowest-versions``).
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _constraints_module():
    spec = importlib.util.spec_from_file_location("lowest", ROOT / ".ci" / "lowest_constraints.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_direct_dependency_is_pinned_to_its_lower_bound():
    lowest = _constraints_module()
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    pins = lowest.constraints(ROOT / "pyproject.toml", ["risk"])
    names = [line.split("==")[0] for line in pins]
    wanted = [r.split(">=")[0].split("[")[0] for r in project["dependencies"]]
    assert "openturns" in wanted  # a core dependency; the `risk` extra is an empty alias
    assert names == wanted
    assert "numpy==1.26" in pins and "openturns==1.27" in pins


@pytest.mark.parametrize("requirement", ["numpy", "numpy<3", "numpy>=1,>=2", "numpy==1.26"])
def test_a_requirement_without_one_lower_bound_is_refused(requirement):
    lowest = _constraints_module()
    with pytest.raises(ValueError, match="needs exactly one '>=' lower bound"):
        lowest.lower_bound(requirement)


def test_extras_and_upper_bounds_are_read():
    lowest = _constraints_module()
    assert lowest.lower_bound("dask[distributed]>=2024.1") == ("dask", "2024.1")
    assert lowest.lower_bound("foo>=1.2,<3") == ("foo", "1.2")


@pytest.mark.slow
def test_the_default_tests_pass_on_the_lowest_versions(tmp_path):
    """About 20 minutes on two cores: a fresh environment, then the default run."""
    env = {**os.environ, "LOWEST_VENV": str(tmp_path / "venv")}
    done = subprocess.run(
        ["bash", str(ROOT / ".ci" / "lowest-versions"), "-q", "-x", "-p", "no:cacheprovider"],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=3600,
    )  # fmt: skip
    tail = "\n".join((done.stdout + done.stderr).splitlines()[-30:])
    assert done.returncode == 0, tail
    assert " passed" in done.stdout and sys.version_info >= (3, 11)
