"""The suite's own-requirement options: ``--fovca-spec``, ``--fovca-spec-file``,
``--fovca-requirement``.

Each names a user's requirement as ``fovca fuzz --spec``, ``--spec-file`` and
``--requirement`` do (:mod:`fovca_verify.requirements`); the suite then searches it as one
more property, one more fuzz campaign with the same falsifier, space and strength as the
built-in ones. The requirement is built and checked while pytest configures itself: a spec
that does not parse, a signal not in the pair space's fleet, a bound off its time grid, a
Python requirement that does not import, raises or returns something that is not a number
(tried on the space's centre, as ``fovca fuzz`` tries it) is one :class:`pytest.UsageError`
naming the option and the problem, before any simulation.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from ..errors import InputError
from ..model.law import PaperLaw
from ..requirements.property import RequirementProperty
from ..requirements.python import load_requirement
from ..requirements.stl import parse_spec
from ..search.spaces import make_space

__all__ = ["REQUIREMENT", "REQUIREMENT_OPTIONS", "add_requirement_options", "suite_requirement"]

REQUIREMENT_OPTIONS = ("--fovca-spec", "--fovca-spec-file", "--fovca-requirement")
"""The options that name a user's requirement (one at most)."""

REQUIREMENT = pytest.StashKey[RequirementProperty | None]()
"""The user's requirement, once configured (None: the built-in properties only)."""


def add_requirement_options(group: Any) -> None:
    """Add :data:`REQUIREMENT_OPTIONS` to the plugin's option group."""
    group.addoption(
        "--fovca-spec",
        default=None,
        metavar="FORMULA",
        help="also search an STL formula over the run's signals, as fovca fuzz --spec does "
        "(docs/requirements.md)",
    )
    group.addoption(
        "--fovca-spec-file", default=None, metavar="FILE", help="the same, read from FILE"
    )
    group.addoption(
        "--fovca-requirement",
        default=None,
        metavar="MOD:NAME",
        help="the same, for a Python requirement (@fovca_verify.requirement) by import path",
    )


def suite_requirement(config: Any) -> RequirementProperty | None:
    """The requirement the options name, checked on the pair space (``--fovca-steps``).

    Raises
    ------
    pytest.UsageError
        Two of the options given, or the requirement is faulty: one line naming it.
    """
    given = [(flag, config.getoption(flag)) for flag in REQUIREMENT_OPTIONS]
    given = [(flag, value) for flag, value in given if value is not None]
    if not given:
        return None
    if len(given) > 1:
        raise pytest.UsageError(
            f"{' and '.join(f'{flag} {value!r}' for flag, value in given)}: give one at most"
        )
    flag, value = given[0]
    try:
        if flag == "--fovca-requirement":
            prop = RequirementProperty(python=load_requirement(value))
        else:
            text = value if flag == "--fovca-spec" else _read(value)
            prop = RequirementProperty(spec=parse_spec(text))
        space = make_space("pair", steps=config.getoption("--fovca-steps"))
        centre = space.decode(np.full((1, space.dim), 0.5))
        prop.check(int(centre.q0.shape[1]), centre.params[0].dt)
        prop.batch_margins(centre, PaperLaw())  # a requirement that raises, before the suite
    except InputError as exc:  # its arguments named in the plugin's spelling
        message = exc.render(lambda argument: f"--fovca-{argument}")
        raise pytest.UsageError(
            message if message.startswith(flag) else f"{flag} {value!r:.80}: {message}"
        ) from None
    return prop


def _read(path: str) -> str:
    try:
        return Path(path).read_text(encoding="utf-8").strip()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot be read ({exc})") from None
