"""Shared test configuration: hypothesis profiles, chosen explicitly.

``dev`` (default locally), ``ci`` (with ``CI`` set: derandomised, no example database, so a
CI run is reproducible) and ``nightly`` (many more examples). ``FOVCA_HYPOTHESIS_PROFILE``
overrides the choice. ``tests/support`` (helpers shared by the test folders of several layers)
goes on the import path here.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

sys.path.insert(0, str(Path(__file__).parent / "support"))

settings.register_profile("dev", max_examples=30, deadline=None)
settings.register_profile(
    "ci",
    max_examples=30,
    deadline=None,
    derandomize=True,
    database=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("nightly", max_examples=2000, deadline=None)
settings.load_profile(
    os.environ.get("FOVCA_HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "dev")
)


@pytest.fixture
def cli(capsys):
    """``cli(*argv) -> (exit code, stdout, stderr)`` of ``fovca ARGV``, argparse exits included."""
    from fovca_verify.cli import main

    def run(*argv: object) -> tuple[int, str, str]:
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exc:  # argparse's exits and main's own: always a number
            assert isinstance(exc.code, int), exc.code
            code = exc.code
        out, err = capsys.readouterr()
        return code, out, err

    return run
