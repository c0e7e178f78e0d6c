"""Encounter models: a probability distribution over the unit cube of a search space.

A search space maps ``[0, 1]^D`` onto encounters (:mod:`fovca_verify.search.spaces`); an
encounter model says how likely each point is, so that ``P(event)`` per encounter means
something (``fovca risk``). The distribution is an OpenTURNS one (a core dependency), built
from marginals on the unit coordinates and a copula:

* ``fig5`` — Sec. VI of the paper: ``e ~ 12(U - 0.5)``, ``psi ~ 1.6 pi (U - 0.5)``,
  ``h ~ 8 r (U - 0.5)``, independent. The ``fig5`` space maps its unit coordinates linearly
  onto exactly these ranges, so the model is the independent ``Uniform(0, 1)`` on each.
* ``pair`` — stated marginals, all independent ``Uniform(0, 1)`` on the ``pair`` space's unit
  coordinates: the surface gap uniform on ``[min_gap, max_gap]``, j's direction uniform on the
  sphere (uniform azimuth and sine of elevation), both headings, both destination azimuths
  and both climb slopes uniform over their ranges.
* a user's JSON spec (:func:`model_from_spec`): ``{"marginals": {LABEL: MARGINAL, ...},
  "copula": "independent" | {"normal": CORRELATION}}`` where a marginal is one of
  ``{"uniform": [LO, HI]}``, ``{"beta": [A, B]}``, ``{"triangular": [LO, MODE, HI]}``,
  ``{"truncated-normal": [MU, SIGMA]}`` on ``[0, 1]``; a label not given is ``Uniform(0, 1)``.
* any OpenTURNS distribution of the right dimension on ``[0, 1]^D``, from Python
  (:class:`EncounterModel` directly).

:meth:`EncounterModel.describe` is recorded in every result.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from ..errors import InputError, Ref
from ..files import JSONObject
from ..model.geometry import Array
from ..model.scenarios import rng_for
from .evaluate import Evaluator
from .spaces import SearchSpace
from .tasks import Task, margins_of

__all__ = [
    "MISSING_OPENTURNS",
    "MODEL",
    "EncounterModel",
    "EncounterModelError",
    "IndependentUniforms",
    "ModelDraw",
    "default_model",
    "load_model",
    "model_from_spec",
    "openturns",
    "to_standard",
    "to_unit",
]

MISSING_OPENTURNS = (
    "openturns is not installed: it is a dependency of fovca-verify, so the install is broken"
    " (pip install 'openturns>=1.27')"
)

MODEL = Ref("model")
"""The argument a model file comes from (``--model`` on the command line)."""


class EncounterModelError(InputError):
    """A bad encounter-model spec: one line naming the field, the value and the rule."""


def openturns() -> ModuleType:
    """The ``openturns`` module, or an :class:`InputError` of one line if it is missing."""
    try:
        import openturns as ot
    except ImportError:
        raise InputError(MISSING_OPENTURNS) from None
    return ot


@dataclass(frozen=True, eq=False)
class EncounterModel:
    """A distribution over the unit cube of ``space`` (one coordinate per ``space.labels``).

    Parameters
    ----------
    name : str
        How results name the model (``fig5``, ``pair``, a spec file's path, ...).
    space : SearchSpace
        The space whose unit cube the distribution lives on.
    distribution : openturns.Distribution
        Its dimension is ``space.dim``; its support must lie in ``[0, 1]^D``.
    spec : dict
        The marginals and copula as recorded in results.
    """

    name: str
    space: SearchSpace
    distribution: Any
    spec: JSONObject = field(default_factory=dict)

    def __post_init__(self) -> None:
        dim = int(self.distribution.getDimension())
        if dim != self.space.dim:
            raise EncounterModelError(
                f"encounter model {self.name!r}: distribution of dimension {dim}, the "
                f"{self.space.name!r} space has {self.space.dim} coordinates"
            )
        box = self.distribution.getRange()
        low, high = list(box.getLowerBound()), list(box.getUpperBound())
        if min(low) < 0.0 or max(high) > 1.0:
            raise EncounterModelError(
                f"encounter model {self.name!r}: support {low}..{high} leaves the unit cube"
            )

    def describe(self) -> JSONObject:
        """The model as recorded in results: name, space, marginals and copula."""
        return {"name": self.name, "space": self.space.describe(), **self.spec}


def _marginal(ot: ModuleType, label: str, given: Any) -> tuple[Any, dict[str, list[float]]]:
    """One marginal on ``[0, 1]`` from its spec ``{"kind": [numbers]}``."""
    where = f"encounter model field 'marginals.{label}'"
    if not isinstance(given, Mapping) or len(given) != 1:
        raise EncounterModelError(f"{where}: {given!r:.60} must be one {{KIND: [NUMBERS]}}")
    ((kind, values),) = given.items()
    arity = {"uniform": 2, "beta": 2, "triangular": 3, "truncated-normal": 2}
    if kind not in arity:
        raise EncounterModelError(f"{where}: kind {kind!r:.40}; choose from {', '.join(arity)}")
    if not (
        isinstance(values, list)
        and len(values) == arity[kind]
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
        and all(math.isfinite(v) for v in values)
    ):
        raise EncounterModelError(f"{where}: {kind} needs {arity[kind]} finite numbers")
    v = [float(x) for x in values]
    rules = {
        "uniform": ("0 <= LO < HI <= 1", lambda: 0.0 <= v[0] < v[1] <= 1.0),
        "beta": ("A > 0 and B > 0", lambda: v[0] > 0.0 and v[1] > 0.0),
        "triangular": (
            "0 <= LO <= MODE <= HI <= 1, LO < HI",
            lambda: 0.0 <= v[0] <= v[1] <= v[2] <= 1.0 and v[0] < v[2],
        ),
        "truncated-normal": ("SIGMA > 0", lambda: v[1] > 0.0),
    }
    rule, holds = rules[kind]
    if not holds():
        raise EncounterModelError(f"{where}: {kind} {v}: needs {rule}")
    dist = {
        "uniform": lambda: ot.Uniform(v[0], v[1]),
        "beta": lambda: ot.Beta(v[0], v[1], 0.0, 1.0),
        "triangular": lambda: ot.Triangular(v[0], v[1], v[2]),
        "truncated-normal": lambda: ot.TruncatedNormal(v[0], v[1], 0.0, 1.0),
    }[kind]()
    return dist, {kind: v}


def _copula(ot: ModuleType, given: Any, dim: int) -> tuple[Any, Any]:
    """The copula from ``"independent"`` or ``{"normal": CORRELATION}`` (``dim`` x ``dim``)."""
    if given == "independent":
        return ot.IndependentCopula(dim), "independent"
    where = "encounter model field 'copula'"
    if not isinstance(given, Mapping) or set(given) != {"normal"}:
        raise EncounterModelError(f"{where}: {given!r:.60} is not 'independent' or {{'normal'}}")
    rows = given["normal"]
    if not (
        isinstance(rows, list)
        and len(rows) == dim
        and all(isinstance(r, list) and len(r) == dim for r in rows)
        and all(isinstance(v, int | float) and not isinstance(v, bool) for r in rows for v in r)
    ):
        raise EncounterModelError(f"{where}: 'normal' must be a {dim}x{dim} matrix of numbers")
    matrix = ot.CorrelationMatrix(dim)
    for i in range(dim):
        for j in range(dim):
            if rows[i][j] != rows[j][i] or (i == j and rows[i][j] != 1):
                raise EncounterModelError(
                    f"{where}: 'normal' must be symmetric with a unit diagonal (entry {i},{j})"
                )
            matrix[i, j] = float(rows[i][j])
    if not matrix.isPositiveDefinite():
        raise EncounterModelError(f"{where}: 'normal' is not positive definite")
    return ot.NormalCopula(matrix), {"normal": [[float(v) for v in r] for r in rows]}


def model_from_spec(space: SearchSpace, spec: Any, name: str = "spec") -> EncounterModel:
    """An encounter model on ``space`` from a JSON spec of marginals and copula (module doc).

    Parameters
    ----------
    space : SearchSpace
        The space whose unit coordinates the marginals are named after (``space.labels``).
    spec : dict
        ``{"marginals": {LABEL: {KIND: [NUMBERS]}}, "copula": ...}``; both keys optional.
    name : str
        The model's name in results.
    """
    ot = openturns()
    if not isinstance(spec, Mapping):
        raise EncounterModelError(f"encounter model: expected a JSON object, got {spec!r:.40}")
    unknown = set(spec) - {"marginals", "copula", "space"}
    if unknown:
        raise EncounterModelError(f"encounter model field {sorted(unknown)[0]!r}: unknown")
    if "space" in spec and spec["space"] != space.name:
        raise EncounterModelError(
            f"encounter model field 'space': {spec['space']!r:.40} is not the space in use "
            f"({space.name!r}; choose it with ",
            Ref("space"),
            ")",
        )
    marginals = spec.get("marginals", {})
    if not isinstance(marginals, Mapping):
        raise EncounterModelError("encounter model field 'marginals': expected an object")
    for label in marginals:
        if label not in space.labels:
            raise EncounterModelError(
                f"encounter model field 'marginals.{label}': not a coordinate of the "
                f"{space.name!r} space ({', '.join(space.labels)})"
            )
    dists, stated = [], {}
    for label in space.labels:
        dist, recorded = _marginal(ot, label, marginals.get(label, {"uniform": [0, 1]}))
        dists.append(dist)
        stated[label] = recorded
    copula, copula_spec = _copula(ot, spec.get("copula", "independent"), space.dim)
    distribution = ot.JointDistribution(dists, copula)
    return EncounterModel(name, space, distribution, {"marginals": stated, "copula": copula_spec})


@dataclass(frozen=True)
class _Box:
    """The support of :class:`IndependentUniforms`, as OpenTURNS' ``getRange`` gives it."""

    dim: int

    def getLowerBound(self) -> list[float]:  # noqa: N802 (OpenTURNS' name)
        return [0.0] * self.dim

    def getUpperBound(self) -> list[float]:  # noqa: N802
        return [1.0] * self.dim


@dataclass(frozen=True)
class IndependentUniforms:
    """Independent ``Uniform(0, 1)`` coordinates without OpenTURNS: the stated model of a
    space as crude Monte Carlo uses it, through the two iso-probabilistic transformations
    (``x = Phi(z)`` and back, scipy's ``ndtr`` and ``ndtri``; OpenTURNS' ``Phi`` may differ
    from scipy's in a coordinate's last bit). The adaptive estimators need OpenTURNS itself.
    """

    dim: int

    def getDimension(self) -> int:  # noqa: N802 (OpenTURNS' name)
        return self.dim

    def getRange(self) -> _Box:  # noqa: N802
        return _Box(self.dim)

    def hasIndependentCopula(self) -> bool:  # noqa: N802
        return True

    def getInverseIsoProbabilisticTransformation(self) -> Any:  # noqa: N802
        from scipy.special import ndtr

        return lambda z: ndtr(np.asarray(z, dtype=np.float64))

    def getIsoProbabilisticTransformation(self) -> Any:  # noqa: N802
        from scipy.special import ndtri

        tiny = np.finfo(np.float64).tiny  # OpenTURNS' finite ends: Phi^-1 of tiny and 1 - eps/2
        return lambda x: ndtri(np.clip(np.asarray(x, dtype=np.float64), tiny, 1.0 - 2.0**-53))


def default_model(space: SearchSpace) -> EncounterModel:
    """The stated model of a space: Sec. VI's for ``fig5``, independent uniforms otherwise.

    For ``fig5`` this is the paper's law of the draws (the space is linear in ``e, psi, h``);
    for ``pair`` and ``swarm`` it is our statement, recorded as such in ``describe()``.
    Without OpenTURNS the same model is :class:`IndependentUniforms` (enough for crude Monte
    Carlo, recorded alike).
    """
    try:
        model = model_from_spec(space, {}, space.name)
    except InputError:  # openturns missing (a spec of {} is valid)
        spec = {"marginals": {label: {"uniform": [0.0, 1.0]} for label in space.labels},
                "copula": "independent"}  # fmt: skip
        model = EncounterModel(space.name, space, IndependentUniforms(space.dim), spec)
    source = (
        "Sec. VI: e ~ 12(U-0.5), psi ~ 1.6 pi (U-0.5), h ~ 8r(U-0.5)"
        if space.name == "fig5"
        else "stated: independent uniforms on the space's unit coordinates"
    )
    return EncounterModel(model.name, space, model.distribution, {**model.spec, "source": source})


def load_model(space: SearchSpace, path: str | Path) -> EncounterModel:
    """The model of a JSON spec file (see :func:`model_from_spec`)."""
    try:
        data = json.loads(Path(path).read_text())
    except OSError as exc:
        raise EncounterModelError(MODEL, f" {str(path)!r}: cannot read ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise EncounterModelError(MODEL, f" {str(path)!r}: not JSON ({exc.msg})") from None
    return model_from_spec(space, data, str(path))


@dataclass(frozen=True, eq=False)
class ModelDraw:
    """Point ``k`` drawn from ``model``: ``z ~ N(0, I)`` from ``rng_for(seed, k)``, mapped by
    the model's inverse iso-probabilistic transformation (a pure function of ``(seed, k)``,
    so a crude run is the same on any executor). A task's point source (picklable)."""

    model: EncounterModel

    def evaluate(self, evaluator: Evaluator, task: Task) -> tuple[Array, Array]:
        dim = evaluator.space.dim
        z = np.array(
            [rng_for(task.seed, k).standard_normal(dim) for k in range(task.start, task.stop)]
        )
        x = to_unit(self.model, z.reshape(-1, dim))
        return x, margins_of(evaluator, x)


def to_unit(model: EncounterModel, z: Array) -> Array:
    """Standard-normal points ``z`` (B, D) mapped onto the model's unit cube (B, D)."""
    if not len(z):
        return np.zeros((0, model.space.dim))
    inverse = model.distribution.getInverseIsoProbabilisticTransformation()
    return np.clip(np.asarray(inverse(z), dtype=np.float64), 0.0, 1.0)


def to_standard(model: EncounterModel, x: Array) -> Array:
    """Unit-cube points ``x`` (B, D) mapped into the model's standard-normal space."""
    if not len(x):
        return np.zeros((0, model.space.dim))
    return np.asarray(model.distribution.getIsoProbabilisticTransformation()(x), dtype=np.float64)
