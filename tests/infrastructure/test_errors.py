"""The error family: library messages name arguments; the CLI names its flags."""

from __future__ import annotations

import ast
import pickle
import re
from pathlib import Path

import pytest

import fovca_verify
from fovca_verify.campaigns.runner import ExecutorChoice
from fovca_verify.cli.common import flag
from fovca_verify.errors import FovcaError, InputError, Ref
from fovca_verify.model.mutants import mutant
from fovca_verify.model.params import Params, parse_assignment
from fovca_verify.search.protocol import get_falsifier
from fovca_verify.search.spaces import PairSpace, ParamRange, SwarmSpace, make_space

PACKAGE = Path(fovca_verify.__file__).parent


def test_an_error_renders_its_arguments_in_any_spelling_and_pickles_with_them():
    error = InputError(Ref("workers"), " and ", Ref("executor"), ": give one or the other")
    assert str(error) == "workers and executor: give one or the other"
    assert error.render(flag) == "--workers and --executor: give one or the other"
    again = pickle.loads(pickle.dumps(error))
    assert type(again) is InputError and again.parts == error.parts
    plain = FovcaError("no argument here")
    assert str(plain) == plain.render(flag) == "no argument here"


@pytest.mark.parametrize(
    ("raise_it", "argument", "rest"),
    [
        (lambda: parse_assignment("alpha_s"), "param", " 'alpha_s': expected NAME=VALUE"),
        (lambda: parse_assignment("nope=1"), "param", " 'nope=1': unknown parameter 'nope'"),
        (lambda: ParamRange.parse("K_avoid=a:2", Params()), "search_param",
         " 'K_avoid=a': 'a' is not a number"),
        (lambda: ParamRange.parse("K_avoid=2:1", Params()), "search_param", " K_avoid=2.0:1.0"),
        (lambda: PairSpace(min_gap=3.0, max_gap=1.0), "min_gap", " 3.0 / max_gap 1.0: need"),
        (lambda: SwarmSpace(fleet=1), "fleet", " 1: must be between 2"),
        (lambda: make_space("ring"), "space", " 'ring': unknown"),
        (lambda: make_space("pair", fleet=3), "fleet", " 3: the 'pair' space has no such option"),
        (lambda: mutant("nope"), "mutant", " 'nope': unknown"),
        (lambda: get_falsifier("nope"), "method", " 'nope': choose from"),
        (lambda: ExecutorChoice.parse(None, 0), "workers", " 0: must be between 1"),
        (lambda: ExecutorChoice.parse("ray://h:1", None), "executor", " 'ray://h:1': expected"),
    ],
)  # fmt: skip
def test_a_library_error_names_the_argument_and_the_cli_names_the_flag(raise_it, argument, rest):
    with pytest.raises(FovcaError) as caught:
        raise_it()
    message = str(caught.value)
    assert message.startswith(argument + rest), message
    shown = caught.value.render(flag)
    assert shown.startswith(flag(argument) + rest.replace("max_gap", "--max-gap")), shown
    assert flag(argument).startswith("--")  # every argument an error names has a flag
    assert not re.search(r"(^|\s)--[a-z]", message), message  # the library never says a flag


def test_no_library_module_raises_a_message_that_names_a_flag():
    """Below the interfaces (cli/, suite/), a raise never spells a flag: it names the argument
    with a Ref, and each interface renders it (the rule the test above shows case by case)."""
    offenders = []
    for path in sorted(PACKAGE.rglob("*.py")):
        layer = path.relative_to(PACKAGE).parts[0]
        if layer in ("cli", "suite"):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.Raise) or node.exc is None:
                continue
            texts = [leaf.value for leaf in ast.walk(node.exc)
                     if isinstance(leaf, ast.Constant) and isinstance(leaf.value, str)]  # fmt: skip
            if any(re.search(r"(^|\s)--[a-z]", text) for text in texts):
                offenders.append(f"{path.relative_to(PACKAGE)}:{node.lineno}")
    assert offenders == []
