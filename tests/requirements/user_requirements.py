"""Python requirements for the tests: a user's module, named by import path."""

from __future__ import annotations

import numpy as np

import fovca_verify


@fovca_verify.requirement
def keeps_apart(signals):
    return float(np.min(signals["gap"]) - 1.25)


@fovca_verify.requirement(batched=True)
def keeps_apart_batch(signals):
    return signals["gap"].min(axis=1) - 1.25


@fovca_verify.requirement
def raises(signals):
    raise ZeroDivisionError("no margin here")


@fovca_verify.requirement
def says_yes(signals):
    return "yes"


@fovca_verify.requirement(batched=True)
def too_few(signals):
    return np.zeros(len(signals) + 1)


def unmarked(signals):
    return 0.0
