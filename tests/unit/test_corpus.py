"""The regression corpus: every kept counterexample still fails, with its stored margin."""

from pathlib import Path

import pytest

from fovca_verify.report import Counterexample, replay

CORPUS = sorted((Path(__file__).parents[2] / "fuzz" / "corpus").glob("*.json"))


def test_corpus_is_there():
    assert len(CORPUS) >= 5


@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_corpus_replays_exactly(path):
    cx = Counterexample.load(path)
    margin = replay(cx)
    assert margin.violated
    assert margin.value == cx.margin  # bit for bit on the same version
    assert cx.triage and cx.triage["verdict"]
