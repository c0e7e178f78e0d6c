"""Shared test configuration: hypothesis profiles, chosen explicitly.

``dev`` (default locally), ``ci`` (with ``CI`` set: derandomised, no example database, so a
CI run is reproducible) and ``nightly`` (many more examples). ``FOVCA_HYPOTHESIS_PROFILE``
overrides the choice.
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile("dev", max_examples=60, deadline=None)
settings.register_profile(
    "ci",
    max_examples=60,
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
