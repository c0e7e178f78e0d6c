"""Sobol' indices of the minimum gap over an encounter model's inputs (``fovca risk --sobol N``).

Saltelli's estimators (``ot.SaltelliSensitivityAlgorithm``) on the pick-freeze design of
``ot.SobolIndicesExperiment``: ``N (D + 2)`` simulations for ``D`` inputs, one kernel batch.
The first-order index of an input is the share of the minimum gap's variance it explains
alone, the total index the share it has a hand in; both with OpenTURNS' bootstrap 95%
intervals. The indices are defined for independent inputs only, so a model with another copula
is refused. The inputs are the model's coordinates (the space's state and any searched
parameters it has) and the parameters chosen with ``--sobol-param NAME=LO:HI``, each uniform
on its range (:func:`with_params`); every index is labelled by its input's name.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...errors import InputError, Ref
from ...files import JSONObject
from ...libraries import LibraryFailure, calling
from ...model.law import Controller
from ...search.encounters import EncounterModel, openturns
from ...search.evaluate import Evaluator
from ...search.spaces import ParamRange

__all__ = [
    "check_inputs",
    "sobol_indices",
    "sobol_lines",
    "with_params",
]


def with_params(model: EncounterModel, ranges: tuple[ParamRange, ...]) -> EncounterModel:
    """``model`` with each parameter of ``ranges`` as one more input, uniform on its range.

    The parameters become searched coordinates of the space (its last ones, labelled by
    name); the model's own inputs keep their marginals. Independent inputs only (as Sobol'
    indices need), else :class:`InputError`.
    """
    if not ranges:
        return model
    ot = openturns()
    check_inputs(model, 2)
    space = replace(model.space, search_params=model.space.search_params + tuple(ranges))
    marginals = [model.distribution.getMarginal(k) for k in range(model.space.dim)]
    uniform = [ot.Uniform(0.0, 1.0) for _ in ranges]
    distribution = ot.JointDistribution(marginals + uniform, ot.IndependentCopula(space.dim))
    stated = {r.name: {"uniform on": [r.low, r.high]} for r in ranges}
    spec = {**model.spec, "parameters": stated}
    return EncounterModel(model.name, space, distribution, spec)


def check_inputs(model: EncounterModel, size: int) -> None:
    """:class:`InputError` unless ``model``'s inputs are independent and ``size >= 2``
    (checked before a study's long work, and again by :func:`sobol_indices`)."""
    if not model.distribution.hasIndependentCopula():
        raise InputError(
            Ref("sobol"),
            f": model {model.name!r} has a dependent copula; Sobol' indices need "
            "independent inputs",
        )
    if size < 2:
        raise InputError(Ref("sobol"), f" {size}: needs a base sample of at least 2")


def sobol_indices(
    model: EncounterModel, controller: Controller, size: int, seed: int
) -> JSONObject:
    """First-order and total Sobol' indices of the minimum gap, with their 95% intervals.

    Parameters
    ----------
    model : EncounterModel
        Independent inputs (an independent copula), else :class:`InputError`.
    controller : Controller
        The law under study.
    size, seed : int
        The base sample size ``N`` (``N (D + 2)`` simulations) and the OpenTURNS seed.
    """
    ot = openturns()
    check_inputs(model, size)
    try:
        with calling("openturns", "SobolIndicesExperiment"):
            ot.RandomGenerator.SetSeed(int(seed))
            x = np.asarray(ot.SobolIndicesExperiment(model.distribution, size).generate())
    except LibraryFailure as failure:
        return {"simulations": 0, "note": f"not computed: {failure.line}"}
    gap = Evaluator(model.space, controller, "separation")(x)
    if not np.all(np.isfinite(gap)):
        bad = int(np.sum(~np.isfinite(gap)))
        return {"simulations": len(x), "note": f"not computed: {bad} runs went non-finite"}
    try:
        with calling("openturns", "SaltelliSensitivityAlgorithm"):
            algorithm = ot.SaltelliSensitivityAlgorithm(ot.Sample(x), ot.Sample(gap[:, None]), size)
            first, total = algorithm.getFirstOrderIndices(), algorithm.getTotalOrderIndices()
            first_ci = algorithm.getFirstOrderIndicesInterval()
            total_ci = algorithm.getTotalOrderIndicesInterval()
    except LibraryFailure as failure:
        return {"simulations": len(x), "note": f"not computed: {failure.line}"}
    return {
        "output": "minimum surface gap (separation margin)",
        "estimator": "Saltelli",
        "base_size": size,
        "simulations": len(x),
        "parameters": {p.name: [p.low, p.high] for p in model.space.search_params},
        "inputs": {
            label: {
                "first_order": float(first[k]),
                "first_order_95": [
                    float(first_ci.getLowerBound()[k]),
                    float(first_ci.getUpperBound()[k]),
                ],
                "total": float(total[k]),
                "total_95": [
                    float(total_ci.getLowerBound()[k]),
                    float(total_ci.getUpperBound()[k]),
                ],
            }
            for k, label in enumerate(model.space.labels)
        },
    }


def sobol_lines(sobol: JSONObject) -> list[str]:
    """The indices as markdown lines (for risk.md)."""
    if "inputs" not in sobol:
        return [f"- Sobol' indices: {sobol['note']}"]
    lines = [f"- Sobol' indices of the minimum gap ({sobol['simulations']} simulations, "
             "Saltelli; 95% bootstrap intervals):"]  # fmt: skip
    ranges = sobol.get("parameters") or {}
    if ranges:
        shown = [f"`{name}` on [{low:g}, {high:g}]" for name, (low, high) in ranges.items()]
        lines.append("  - parameters as inputs, uniform: " + ", ".join(shown))
    for label, s in sobol["inputs"].items():
        lines.append(
            f"  - `{label}`: first order {s['first_order']:.2f} "
            f"[{s['first_order_95'][0]:.2f}, {s['first_order_95'][1]:.2f}], total "
            f"{s['total']:.2f} [{s['total_95'][0]:.2f}, {s['total_95'][1]:.2f}]"
        )
    return lines
