"""Narrowing for the type checker in tests: a value the test knows is there."""

from __future__ import annotations

from typing import TypeVar

T = TypeVar("T")


def present(value: T | None) -> T:
    """``value``, asserted not None (a test's precondition, checked at run time too)."""
    assert value is not None
    return value
