"""Prop. 2's informal steps about runs, as STL specs attacked by the falsifiers.

The three informal steps of the proof are statements about runs, not formal consequences;
each is written as a spec over the run's signals (:mod:`fovca_verify.requirements.signals`)
and searched on the paper's law in the ``pair`` space at the paper's parameters
(:mod:`fovca_verify.campaigns.informal_steps` runs the campaigns and writes the records read
here). Constants: ``2R = R_a / 2 = 2`` (so ``d <= 2R`` keeps ``beta_d = 1``: ``beta_a beta_d =
1`` iff ``lambda_ij <= pi/2``, eqs. 7–9), ``Delta t = R / v_max = 1.936 s`` (eq. 20), on the
sampling grid of ``dt = 0.05`` rounded towards the weaker statement (``always[0:1.9]``,
``eventually[0:1.95]``), inside the pair space's 50 s horizon (``always[0:48]``: the window
stays inside the run); ``i`` is either aircraft (each spec is the conjunction of both).

* ``P2-integral/weight-throughout`` (eq. 23): once i has j at full weight at a gap ``<= 2R``
  while closing, it keeps j at full weight for ``Delta t`` as long as the pair still closes.
* ``P2-turn-away/half-turn`` (after eq. 23): from such a moment the range grows again
  (``range_rate >= 0``) within ``Delta t``, i.e. before the collision.
* ``P2-limit/substitution`` (eq. 25, which the substitution ``R = pi/2 - phi`` is meant to
  give): at a gap ``<= 0.5`` with ``beta_a beta_d > 0`` the climb command never drives i
  towards j (one value of the paper's "R small enough"), searched from starts near contact
  (pair space with gaps ``0.1 .. 2``).

A record never lifts a step: the step stays ``informal`` and says ``refuted by witness W``
(a counterexample file, re-simulated here with the law before it is believed: on the
recorded-run kernel the search used; ``fovca replay W`` re-runs it on the generic engine) or ``not
refuted in N simulations (spec S)``; without a record that matches the statement (spec,
space, method, seed, budget, law, parameters) it says ``not searched``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ...errors import InputError
from ...model.law import Controller, PaperLaw
from ...model.loading import controller_spec
from ...model.params import Params
from ...model.scenarios import Scenario
from ...requirements.property import RequirementProperty
from ...requirements.stl import parse_spec
from ..obligation import Status, Step

__all__ = [
    "RECORDS",
    "RECORD_COMMAND",
    "STATEMENTS",
    "SearchRecord",
    "SearchedStatement",
    "load_record",
    "searched_step",
    "statement",
]

RECORDS = Path(__file__).parent / "searched"
"""Where the records and their witnesses are kept (``<stem>.json``, ``<stem>.witness.json``)."""
RECORD_COMMAND = "python -m fovca_verify.campaigns.informal_steps"
"""The command that re-runs every campaign and rewrites :data:`RECORDS`."""

_HALF_PI = "1.5707963267948966"  # pi/2 as the spec's constant (17 digits: the float itself)


def _both(template: str) -> str:
    """``template`` for i, j = 0, 1 and 1, 0, joined by ``and`` (i is either aircraft)."""
    return " and ".join(f"({template.format(i=i, j=j)})" for i, j in ((0, 1), (1, 0)))


_SEES_CLOSING = "(gap_0_1 <= 2) and (range_rate_0_1 < 0) and (bearing_{i}_{j} <= " + _HALF_PI + ")"


@dataclass(frozen=True)
class SearchedStatement:
    """One informal step of Prop. 2 about runs, as a spec, and how it is searched."""

    step: str
    """``<obligation>/<step>``: the ledger row it belongs to."""
    claim: str
    """The paper's words, and what the spec makes of them."""
    spec: str
    reason: str
    """Why the step is not a formal consequence."""
    space: str = "pair"
    space_options: tuple[tuple[str, float], ...] = ()
    """Options of the space (``min_gap``, ``max_gap``), as ``fovca fuzz --min-gap`` sets."""
    method: str = "auto"
    seed: int = 0
    budget: int = 3000

    @property
    def stem(self) -> str:
        """The record's file stem: ``P2-integral-weight-throughout``."""
        return self.step.replace("/", "-")


STATEMENTS = (
    SearchedStatement(
        "P2-integral/weight-throughout",
        "eq. 23 takes beta_a beta_d = 1 throughout [t_c - Delta t, t_c]: once i has j at full "
        "weight at a gap <= 2R while closing, j stays in i's full-weight cone (lambda_ij <= "
        "pi/2) for Delta t while the pair still closes",
        "always[0:48](" + _both(
            "(" + _SEES_CLOSING + ") implies always[0:1.9]((range_rate_0_1 >= 0) or "
            "(bearing_{i}_{j} <= " + _HALF_PI + "))"
        ) + ")",
        "assumed, not shown: as i turns, j can leave its field of view and the bound of eq. 21 "
        "then no longer holds",
    ),
    SearchedStatement(
        "P2-turn-away/half-turn",
        "'more than half a turn, thus moving away from the collision point': from a moment "
        "where i has j at full weight at a gap <= 2R while closing, the range grows again "
        "within Delta t",
        "always[0:48](" + _both(
            "(" + _SEES_CLOSING + ") implies eventually[0:1.95](range_rate_0_1 >= 0)"
        ) + ")",
        "not a formal consequence: a turn of pi does not by itself increase the range",
    ),
    SearchedStatement(
        "P2-limit/substitution",
        "eq. 25 for R small enough, which the substitution R = pi/2 - phi is meant to give: at "
        "a gap <= 0.5 with beta_a beta_d > 0, i's climb command never points towards j "
        "(l_i sign(z_i - z_j) >= 0)",
        "always(" + _both("((gap_0_1 <= 0.5) and (weight_{i}_{j} > 0)) implies "
                          "(climb_away_{i}_{j} >= 0)") + ")",
        "R = pi/2 - phi sets a length (the gap) equal to an angle: not a formal step; along "
        "dz = g^3 the vertical avoidance term tends to 0",
        space_options=(("min_gap", 0.1), ("max_gap", 2.0)),  # started near contact
    ),
)  # fmt: skip
"""The searched statements, in the ledger's order."""


def statement(step: str) -> SearchedStatement:
    """The searched statement of ``step`` (KeyError names the known ones)."""
    for s in STATEMENTS:
        if s.step == step:
            return s
    raise KeyError(
        f"no searched statement {step!r}; known: {', '.join(s.step for s in STATEMENTS)}"
    )


@dataclass(frozen=True)
class SearchRecord:
    """What a campaign against a :class:`SearchedStatement` found, and how it was run."""

    step: str
    spec: str
    space: str
    space_options: dict[str, float]
    method: str
    seed: int
    budget: int
    controller: dict[str, Any]
    params: dict[str, float]
    simulations: int
    best_margin: float | None
    first_counterexample_at: int | None
    witness: str | None
    """The witness file's name beside the record, or None: nothing found."""
    command: str = RECORD_COMMAND

    def to_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}

    @classmethod
    def from_dict(cls, data: Any) -> SearchRecord:
        """A record from its JSON form; a missing or mistyped field is an :class:`InputError`."""
        if not isinstance(data, dict):
            raise InputError(f"search record: expected a JSON object, got {type(data).__name__}")
        missing = [k for k in cls.__dataclass_fields__ if k not in data]
        if missing:
            raise InputError(f"search record: missing field {missing[0]!r}")
        for key in ("seed", "budget", "simulations"):
            if not isinstance(data[key], int) or isinstance(data[key], bool):
                raise InputError(
                    f"search record field {key!r}: {data[key]!r:.40} is not a whole number"
                )
        return cls(**{k: data[k] for k in cls.__dataclass_fields__})

    def matches(self, s: SearchedStatement, law: Controller, params: Params) -> str | None:
        """Why this record is not the search of ``s`` on ``law`` at ``params`` (None: it is)."""
        wanted = {"step": s.step, "spec": s.spec, "space": s.space,
                  "space_options": dict(s.space_options), "method": s.method,
                  "seed": s.seed, "budget": s.budget, "controller": controller_spec(law),
                  "params": params.to_dict()}  # fmt: skip
        for key, value in wanted.items():
            if getattr(self, key) != value:
                return f"the record's {key} is not the statement's"
        return None


def load_record(s: SearchedStatement, directory: Path = RECORDS) -> SearchRecord | str:
    """The record of ``s`` in ``directory``, or why there is none (a missing or bad file)."""
    path = directory / f"{s.stem}.json"
    try:
        return SearchRecord.from_dict(json.loads(path.read_text(encoding="utf-8")))
    except FileNotFoundError:
        return f"no record {path.name}"
    except (OSError, ValueError, InputError) as exc:
        return f"record {path.name} unreadable: {str(exc)[:120]}"


def _recheck(path: Path, spec: str, law: Controller, params: Params) -> tuple[float, str]:
    """The witness's robustness re-simulated under ``law``, or NaN and why it cannot be."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        recorded = data["requirement"]["spec"]
        scenario = Scenario.from_dict({**data["scenario"], "params": data["params"]})
    except (OSError, ValueError, KeyError, TypeError, InputError) as exc:
        return math.nan, f"witness {path.name} unreadable: {str(exc)[:120]}"
    if recorded != spec:
        return math.nan, f"witness {path.name} records another spec"
    if scenario.params != params:
        return math.nan, f"witness {path.name} is not at the statement's parameters"
    prop = RequirementProperty(spec=parse_spec(spec))  # on the engine the search used
    return prop.scenario_margin(scenario, law).value, ""


def _number(value: float | None) -> str:
    """A margin for the text; None (no finite margin: every run non-finite) as ``none``."""
    return "none" if value is None else f"{value:.4g}"


def _shown(path: Path) -> str:
    """``path`` from the package's parent (``fovca_verify/symbolic/...``) when inside it."""
    root = Path(__file__).parents[3]
    try:
        return str(path.resolve().relative_to(root.resolve()))
    except ValueError:
        return str(path)


def searched_step(
    s: SearchedStatement,
    record: SearchRecord | str,
    directory: Path = RECORDS,
    law: Controller = PaperLaw(),
    params: Params = Params(),
) -> Step:
    """The ledger step of ``s`` from its search ``record``: always ``informal``.

    Parameters
    ----------
    s
        The statement.
    record
        Its record (:func:`load_record`), or why there is none.
    directory
        Where the record's witness file is.
    law, params
        What the statement is about (default: the paper's law at the paper's values); a
        record of another law, parameters or search does not count.

    Returns
    -------
    Step
        ``informal; refuted by witness W (...)`` when the witness re-simulates to a negative
        robustness, ``informal; not refuted in N simulations (spec S)`` when the search found
        nothing, else ``informal; not searched: <why> (spec S)``.
    """
    details: dict[str, Any] = {"spec": s.spec, "claim": s.claim, "reason": s.reason}
    name, tail = s.step.partition("/")[2], f"; {s.claim}; {s.reason}"
    why = record if isinstance(record, str) else record.matches(s, law, params)
    if why is None and isinstance(record, SearchRecord):
        details |= {"simulations": record.simulations, "seed": record.seed,
                    "method": record.method, "space": record.space, "command": record.command,
                    "best_margin": record.best_margin}  # fmt: skip
        if record.witness is None:
            text = (f"informal; not refuted in {record.simulations} simulations (spec {s.spec}; "
                    f"{record.method}, seed {record.seed}, {record.space} space, best margin "
                    f"{_number(record.best_margin)})")  # fmt: skip
            return Step(name, Status.INFORMAL, text + tail, details)
        path = directory / record.witness
        margin, problem = _recheck(path, s.spec, law, params)
        if margin < 0:
            details |= {"witness": _shown(path), "witness_margin": margin,
                        "first_counterexample_at": record.first_counterexample_at}  # fmt: skip
            text = (f"informal; refuted by witness {_shown(path)} (spec {s.spec}; robustness "
                    f"{margin:.4g}; first found at simulation {record.first_counterexample_at} of "
                    f"{record.simulations}, {record.method}, seed {record.seed})")  # fmt: skip
            return Step(name, Status.INFORMAL, text + tail, details)
        why = problem or (
            f"witness {path.name} does not re-check (robustness {margin:.4g}, not negative)"
        )
    text = f"informal; not searched: {why} (spec {s.spec})"
    return Step(name, Status.INFORMAL, text + tail, details)
