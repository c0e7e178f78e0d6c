"""The vectorised STL evaluator against rtamt's discrete-time offline monitor (issue 25).

Random formulas (every operator of rtamt's discrete-time STL that has offline semantics,
bounded and unbounded, nested) on random traces of random lengths: the robustness at every
sample equals rtamt's to 1e-9, for a run alone and for runs of different lengths sharing one
batch.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from fovca_verify.requirements.robustness import robustness, robustness_signal
from fovca_verify.requirements.signals import Signals
from fovca_verify.requirements.stl import parse_spec, rtamt_spec

DT = 0.05
NAMES = ("gap", "u", "blind")

bound = st.integers(0, 12).map(lambda k: k / 20)  # whole samples of DT, in seconds


@st.composite
def interval(draw: st.DrawFn) -> str:
    if draw(st.booleans()):
        return ""
    a, b = sorted((draw(bound), draw(bound)))
    return f"[{a}:{b}]"


expression = st.one_of(
    st.sampled_from(NAMES),
    st.tuples(st.sampled_from(NAMES), st.sampled_from(["+", "-", "*"]), st.sampled_from(NAMES)).map(
        lambda t: f"({t[0]} {t[1]} {t[2]})"
    ),
    st.sampled_from(NAMES).map(lambda n: f"abs({n} - 0.5)"),
)
predicate = st.tuples(
    expression,
    st.sampled_from([">=", ">", "<=", "<", "==", "!=="]),
    st.sampled_from(["0", "0.5", "-0.25", "1", "u"]),
).map(lambda t: f"({t[0]} {t[1]} {t[2]})")


def compound(inner: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
    unary = st.tuples(
        st.sampled_from(["always", "eventually", "once", "historically"]), interval(), inner
    ).map(lambda t: f"{t[0]}{t[1]}({t[2]})")
    plain = st.tuples(st.sampled_from(["not", "rise", "fall", "prev", "next"]), inner).map(
        lambda t: f"{t[0]}({t[1]})"
    )
    binary = st.tuples(inner, st.sampled_from(["and", "or", "implies", "iff", "xor"]), inner).map(
        lambda t: f"({t[0]} {t[1]} {t[2]})"
    )
    temporal = st.tuples(inner, st.sampled_from(["until", "since"]), interval(), inner).map(
        lambda t: f"({t[0]} {t[1]}{t[2]} {t[3]})"
    )
    return st.one_of(unary, plain, binary, temporal)


formula = st.recursive(predicate, compound, max_leaves=6)


def rtamt_values(text: str, values: dict[str, np.ndarray]) -> np.ndarray:
    spec = rtamt_spec(text, DT)
    length = len(next(iter(values.values())))
    data = {"time": [k * DT for k in range(length)]}
    data |= {n: [float(x) for x in v] for n, v in values.items()}
    return np.array([value for _, value in spec.evaluate(data)])


def random_values(seed: int, length: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    # on a grid of quarters, so that ties (== and the min/max of equal values) happen
    return {n: rng.integers(-6, 7, length) / 4.0 for n in NAMES}


@given(formula, st.integers(0, 2**32 - 1), st.integers(2, 40))
def test_one_run_matches_rtamt(text: str, seed: int, length: int) -> None:
    spec = parse_spec(text)
    values = random_values(seed, length)
    ours = robustness_signal(spec.formula, {n: v[None] for n, v in values.items()},
                             np.array([length]), DT, text)  # fmt: skip
    np.testing.assert_allclose(ours[0], rtamt_values(text, values), rtol=0, atol=1e-9)


@given(formula, st.integers(0, 2**32 - 1), st.lists(st.integers(2, 30), min_size=2, max_size=4))
def test_runs_of_different_lengths_share_a_batch(text: str, seed: int, lengths: list[int]) -> None:
    spec = parse_spec(text)
    width = max(lengths)
    values = random_values(seed, width * len(lengths))
    batch = {n: v.reshape(len(lengths), width) for n, v in values.items()}
    ours = robustness_signal(spec.formula, batch, np.array(lengths), DT, text)
    for b, length in enumerate(lengths):
        alone = {n: v[b, :length] for n, v in batch.items()}
        np.testing.assert_allclose(ours[b, :length], rtamt_values(text, alone), rtol=0, atol=1e-9)


@given(
    formula, st.integers(0, 2**32 - 1), st.lists(st.integers(2, 30), min_size=1, max_size=5),
    st.integers(1, 3),
)  # fmt: skip
def test_the_search_path_gives_rtamt_at_time_0(
    text: str, seed: int, lengths: list[int], rows: int
) -> None:
    """:func:`robustness` (the root at time 0 only, runs in blocks of ``rows``), as rtamt."""
    spec = parse_spec(text)
    width = max(lengths)
    values = random_values(seed, width * len(lengths))
    batch = {n: v.reshape(len(lengths), width) for n, v in values.items()}
    signals = Signals(DT, 2, np.array(lengths), batch)
    ours = robustness(spec, signals, rows=rows)
    np.testing.assert_array_equal(ours, robustness(spec, signals))
    for b, length in enumerate(lengths):
        alone = {n: v[b, :length] for n, v in batch.items()}
        np.testing.assert_allclose(ours[b], rtamt_values(text, alone)[0], rtol=0, atol=1e-9)


def test_the_issue_formula_on_a_known_trace() -> None:
    text = "always((gap >= 0.5) and (blind >= 0.5 implies eventually[0:2] (blind < 0.5)))"
    spec = parse_spec(text)
    gap = np.full(100, 3.0)
    blind = np.zeros(100)
    blind[10:60] = 1.0  # blind for 2.5 s: longer than the 2 s the spec allows
    ours = robustness_signal(spec.formula, {"gap": gap[None], "blind": blind[None]},
                             np.array([100]), DT, text)  # fmt: skip
    assert ours[0, 0] == -0.5  # blind at 1.0 throughout [t, t+2] at t = 0.5 s: 0.5 - 1
    blind[50:60] = 0.0  # now at most 2 s blind in a row
    ours = robustness_signal(spec.formula, {"gap": gap[None], "blind": blind[None]},
                             np.array([100]), DT, text)  # fmt: skip
    assert ours[0, 0] == 0.5
