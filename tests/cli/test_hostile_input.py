"""The hostile-input catalogue: every case ends in exit code 2 and one line, nothing written.

Then hypothesis fuzzes the command line's own parsing (junk arguments, junk files): whatever
it feeds in, ``fovca`` answers with an exit code in {0, 1, 2} and never a traceback.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

HERE = Path(__file__).parent
CORPUS = HERE.parent.parent / "fuzz" / "corpus"
CX = CORPUS / "printed-eq3.json"
SCENARIO = {
    "q0": [[-30, 0, 0], [30, 0, 0]], "theta0": [0, math.pi],
    "dest": [[90, 0, 0], [-90, 0, 0]], "steps": 100,
}  # fmt: skip


def _cx(**changes: object) -> str:
    data = json.loads(CX.read_text())
    for path, value in changes.items():
        *parents, last = path.split("__")
        node = data
        for key in parents:
            node = node[key]
        if value is _DELETE:
            del node[last]
        else:
            node[last] = value
    return json.dumps(data)


_DELETE = object()

FILES = {
    "cx-truncated.json": CX.read_text()[: len(CX.read_text()) // 2],
    "cx-empty.json": "",
    "cx-binary.json": b"\xff\xfe\x00\x01".decode("latin-1"),
    "cx-list.json": "[1, 2, 3]",
    "cx-wrong-schema.json": _cx(schema="something-else"),
    "cx-future-version.json": _cx(schema_version=99),
    "cx-no-controller.json": _cx(controller=_DELETE),
    "cx-margin-text.json": _cx(margin="low"),
    "cx-margin-nan.json": _cx(margin="NaN").replace('"NaN"', "NaN"),
    "cx-q0-shape.json": _cx(scenario__q0=[[1, 2]]),
    "cx-bad-param.json": _cx(params__dt=-1),
    "cx-law.json": CX.read_text(),
    "cx-wants-module.json": _cx(controller={"import": "fovca_never_imported:law"}),
    "cx-fingerprint-text.json": _cx(fingerprint="x"),
    "cx-fingerprint-cpu.json": _cx(fingerprint={"cpu": 3}),
    "sc-truncated.json": json.dumps(SCENARIO)[:40],
    "sc-list.json": "[[0, 0, 0]]",
    "sc-no-dest.json": json.dumps({k: v for k, v in SCENARIO.items() if k != "dest"}),
    "sc-steps-text.json": json.dumps({**SCENARIO, "steps": "many"}),
    "sc-steps-negative.json": json.dumps({**SCENARIO, "steps": -3}),
    "sc-param-type.json": json.dumps({**SCENARIO, "params": {"dt": "fast"}}),
    "sc-param-unknown.json": json.dumps({**SCENARIO, "params": {"speed": 1}}),
    "sc-param-inf.json": json.dumps({**SCENARIO, "params": {"dt": 1e999}}),
    "sc-q0-nan.json": json.dumps({**SCENARIO, "q0": [[float("nan"), 0, 0], [30, 0, 0]]}),
    "sc-theta-shape.json": json.dumps({**SCENARIO, "theta0": [0]}),
}

_WANTS = {"schema": "fovca-verify/checkpoint", "complete": False, "outcome": {},
          "config": {"controller": {"import": "fovca_never_imported:law"}}}  # fmt: skip
DIRS = {  # folders: their files by relative path
    "empty": {},
    "resume-fuzz": {"checkpoint.json": json.dumps(_WANTS)},
    "resume-verify": {"campaigns/pair-separation/checkpoint.json": json.dumps(_WANTS)},
}

CATALOGUE = [
    # malformed, truncated or wrong-schema counterexample files
    (["replay", "{cx-truncated.json}"], "not valid JSON"),
    (["replay", "{cx-empty.json}"], "not valid JSON"),
    (["replay", "{cx-binary.json}"], "counterexample file"),
    (["replay", "{cx-list.json}"], "counterexample file"),
    (["replay", "{cx-wrong-schema.json}"], "field 'schema'"),
    (["replay", "{cx-future-version.json}"], "schema_version"),
    (["replay", "{cx-no-controller.json}"], "missing field 'controller'"),
    (["replay", "{cx-margin-text.json}"], "field 'margin'"),
    (["replay", "{cx-margin-nan.json}"], "field 'margin'"),
    (["replay", "{cx-q0-shape.json}"], "'q0'"),
    (["replay", "{cx-bad-param.json}"], "dt"),
    (["replay", "{tmp}"], "counterexample file"),  # a folder of junk: the first bad file
    (["replay", "{out}"], "cannot be read"),
    (["replay", "{cx-fingerprint-text.json}"], "field 'fingerprint'"),
    (["replay", "{cx-fingerprint-cpu.json}"], "field 'fingerprint.cpu'"),
    (["replay", "{empty}"], "a folder without counterexample files"),
    (["replay", "{cx-law.json}", "--tolerance", "nan"], "--tolerance nan"),
    (["replay", "{cx-law.json}", "{cx-law.json}", "--plot", "{out}.png"], "draws one file's"),
    # a file naming a module the user did not allow: refused, nothing imported
    (["replay", "{cx-wants-module.json}"], "wants to import module 'fovca_never_imported'"),
    (["replay", "{cx-wants-module.json}", "--json"], "pass --allow-import fovca_never_imported"),
    (["replay", "{cx-law.json}", "{cx-wants-module.json}"], "cx-wants-module.json': wants"),
    (["replay", "{cx-wants-module.json}", "--allow-import", "broken_controllers:chaser"],
     "wants to import module"),
    (["replay", "{cx-law.json}", "--allow-import", "broken_controllers:chaser"],
     "the file's controller is"),
    (["replay", "{cx-wants-module.json}", "--trust-file"], "cannot import 'fovca_never_imp"),
    (["fuzz", "--resume", "{resume-fuzz}"], "checkpoint.json': wants to import module"),
    (["fuzz", "--resume", "{resume-fuzz}", "--trust-file"], "cannot import 'fovca_never_imp"),
    (["verify", "--resume", "{resume-verify}"], "pass --controller fovca_never_imported:law"),
    # malformed, truncated or wrong-schema scenario files
    (["simulate", "{sc-truncated.json}"], "not valid JSON"),
    (["simulate", "{sc-list.json}"], "expected a JSON object"),
    (["simulate", "{sc-no-dest.json}"], "dest"),
    (["simulate", "{sc-steps-text.json}"], "'steps'"),
    (["simulate", "{sc-steps-negative.json}"], "'steps'"),
    (["simulate", "{sc-param-type.json}"], "must be a real number"),
    (["simulate", "{sc-param-unknown.json}"], "speed"),
    (["simulate", "{sc-param-inf.json}"], "must be finite"),
    (["simulate", "{sc-q0-nan.json}"], "q0"),
    (["simulate", "{sc-theta-shape.json}"], "theta0"),
    # parameters: NaN, infinite, wrong type, out of range
    (["simulate", "--example", "head-on", "--param", "dt=nan"], "parameter dt=nan"),
    (["simulate", "--example", "head-on", "--param", "dt=inf"], "must be finite"),
    (["simulate", "--example", "head-on", "--param", "dt=-inf"], "must be finite"),
    (["simulate", "--example", "head-on", "--param", "dt=fast"], "is not a number"),
    (["simulate", "--example", "head-on", "--param", "dt"], "dt"),
    (["simulate", "--example", "head-on", "--param", "r=0"], "must be > 0"),
    (["prove", "--param", "rho=nan"], "must be finite"),
    (["verify", "--param", "alpha_s=1e999deg", "--out", "{out}"], "must be finite"),
    (["fuzz", "--budget", "nan", "--out", "{out}"], "invalid int value"),
    (["fuzz", "--budget", "-4", "--out", "{out}"], "must be >= 1"),
    (["fuzz", "--seed", "-1", "--out", "{out}"], "invalid seed -1"),
    (["fuzz", "--seed", "x", "--out", "{out}"], "invalid seed 'x'"),
    (["fuzz", "--min-gap", "nan", "--out", "{out}"], "--min-gap nan"),
    (["fuzz", "--max-gap", "inf", "--out", "{out}"], "finite"),
    (["fuzz", "--steps", "0", "--out", "{out}"], "--steps: 0: must be >= 1"),
    (["fuzz", "--budget", "10000000000000", "--out", "{out}"], "must be <= 1,000,000,000,000"),
    (["fuzz", "--steps", "2000000", "--out", "{out}"], "--steps: 2000000: must be <= 1,000,000"),
    (["verify", "--budget-per-campaign", "0", "--out", "{out}"],
     "--budget-per-campaign: 0: must be >= 1"),
    (["fuzz", "--space", "swarm", "--fleet", "100000", "--out", "{out}"], "--fleet 100000"),
    (["fuzz", "--search-param", "dt=nan:1", "--out", "{out}"], "dt"),
    (["fuzz", "--search-param", "dt=0.1:inf", "--out", "{out}"], "must be finite"),
    (["fuzz", "--workers", "0", "--out", "{out}"], "--workers 0"),
    (["fuzz", "--workers", "100000", "--out", "{out}"], "must be between 1 and 512"),
    (["fuzz", "--executor", "dask-local:9999", "--out", "{out}"], "1 <= K <= 512"),
    (["fuzz", "--executor", "dask-local:x", "--out", "{out}"], "dask-local:K"),
    (["fuzz", "--executor", "dask://nohost", "--out", "{out}"], "dask://HOST:PORT"),
    (["fuzz", "--executor", "ray://h:1", "--out", "{out}"], "--executor 'ray://h:1'"),
    (["fuzz", "--workers", "2", "--executor", "dask-local:2", "--out", "{out}"], "one or the"),
    (["fuzz"], "--out DIR is required"),
    (["envelope", "--x", "dt=nan:1", "--out", "{out}"], "must be finite"),
    (["envelope", "--x", "dt=0.1:1", "--grid", "0x0", "--out", "{out}"], "--grid"),
    (["reproduce", "fig6", "--encounters", "-1", "--out", "{out}"],
     "--encounters: -1: must be >= 1"),
    (["reproduce", "fig6", "--encounters", "10000000", "--out", "{out}"], "must be <= 1,000,000"),
    (["reproduce", "fig3", "--resume", "{tmp}"], "only envelopes and robustness resume"),
    (["envelope", "--x", "dt=0.1:1", "--resume", "{tmp}"], "no envelope.cells.json"),
    (["bench", "--repeats", "0"], "--repeats: 0: must be >= 1"),
    # an unknown --controller
    (["fuzz", "--controller", "no_such_module:law", "--out", "{out}"], "cannot import"),
    (["fuzz", "--controller", "broken_controllers:nothing", "--out", "{out}"], "no attribute"),
    (["fuzz", "--controller", "math:pi", "--out", "{out}"], "not callable"),
    (["fuzz", "--controller", "nonsense", "--out", "{out}"], "--controller 'nonsense'"),
    # a user controller that raises or returns the wrong shapes (a NaN/inf command is a
    # finding of kind numerical-fault instead: tests/engines/test_numerical_faults.py)
    (["fuzz", "--controller", "broken_controllers:raises", "--budget", "2", "--out", "{out}"],
     "sensor offline at q="),
    (["fuzz", "--controller", "broken_controllers:wrong_shape", "--budget", "2", "--out",
      "{out}"], "of shape (1,)"),
    (["fuzz", "--controller", "broken_controllers:raises", "--budget", "2", "--method",
      "hypothesis", "--out", "{out}"], "sensor offline at q="),
    # an output directory that cannot be written
    (["fuzz", "--out", "/proc/fovca"], "--out '/proc/fovca'"),
    (["fuzz", "--out", "{sc-list.json}/sub"], "cannot be created"),
    (["fuzz", "--out", "{sc-list.json}"], "cannot be created"),
    (["verify", "--out", "/proc/fovca"], "--out '/proc/fovca'"),
    (["simulate", "--example", "head-on", "--plot", "/proc/fovca/x.png"], "cannot be written"),
]  # fmt: skip


@pytest.fixture
def junk_files(tmp_path, monkeypatch):
    monkeypatch.chdir(HERE)  # broken_controllers is importable from here
    for name, text in FILES.items():
        (tmp_path / name).write_text(text, encoding="latin-1")
    for folder, files in DIRS.items():
        (tmp_path / folder).mkdir()
        for name, text in files.items():
            (tmp_path / folder / name).parent.mkdir(parents=True, exist_ok=True)
            (tmp_path / folder / name).write_text(text)
    return tmp_path


@pytest.mark.parametrize(
    ("argv", "message"), CATALOGUE, ids=[" ".join(argv)[:70] for argv, _ in CATALOGUE]
)
def test_hostile_input_is_one_line_and_exit_2(cli, junk_files, argv, message):
    out = junk_files / "out"
    names = {"tmp": junk_files, "out": out, **{name: junk_files / name for name in [*FILES, *DIRS]}}
    for name, path in names.items():
        argv = [a.replace(f"{{{name}}}", str(path)) for a in argv]
    before = {p: p.read_bytes() for p in junk_files.rglob("*") if p.is_file()}
    code, stdout, err = cli(*argv)
    assert code == 2, (code, stdout, err)
    assert message in err, err
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    assert {p: p.read_bytes() for p in junk_files.rglob("*") if p.is_file()} == before
    assert "fovca_never_imported" not in sys.modules
    if out.exists():  # created, but nothing written into it
        assert sorted(p.name for p in out.iterdir()) == [], sorted(out.iterdir())


# -- hypothesis: the CLI's own parsing -------------------------------------------------------


class _WorkStartedError(Exception):
    """Raised instead of the long work once the arguments have been accepted."""


HEAVY = [
    "fovca_verify.cli.fuzz.fuzz",
    "fovca_verify.cli.verify.run_verify",
    "fovca_verify.cli.bench.run_benchmarks",
    "fovca_verify.cli.mutants.mutant_table",
    "fovca_verify.cli.envelope.run_envelope",
    "fovca_verify.cli.reproduce.reproduce_fig3",
    "fovca_verify.cli.reproduce.reproduce_fig4",
    "fovca_verify.cli.reproduce.reproduce_fig6",
    "fovca_verify.cli.reproduce.reproduce_envelopes",
    "fovca_verify.symbolic.ledger",
]


def _started(*args: object, **kwargs: object) -> None:
    raise _WorkStartedError


COMMANDS = ["verify", "simulate", "prove", "fuzz", "replay", "mutants", "bench", "reproduce",
            "envelope"]  # fmt: skip
OPTIONS = ["--out", "--budget", "--seed", "--param", "--controller", "--mutant", "--space",
           "--property", "--method", "--steps", "--min-gap", "--max-gap", "--fleet",
           "--search-param", "--workers", "--executor", "--resume", "--x", "--y", "--grid",
           "--runs", "--repeats", "--example", "--plot", "--dt", "--json", "--quick", "-h",
           "--help", "--encounters", "--seeds-per-cell", "--budget-per-search",
           "--budget-per-campaign", "--budget-per-probe", "--allow-import"]  # fmt: skip
VALUES = ["nan", "inf", "-inf", "-1", "0", "1", "2.5", "1e999", "", " ", "dt=nan", "dt=",
          "=1", "r=-1", "alpha_s=100deg", "dt=0.1:inf", "dt=1:0.1", "K_avoid=1:2", "a:b:c",
          "paper", "baseline2d", "math:pi", "os:getcwd", "no.such:mod", "dask-local:0",
          "dask-local:99999999999999999999", "dask://:", "dask://h:99999", "pair", "swarm",
          "fig5", "head-on", "3x3", "0x0", "x", "printed-eq3", "/proc/fovca", "\x00",
          "--", "-", "é", "{junk}"]  # fmt: skip
TOKENS = st.one_of(
    st.sampled_from(OPTIONS),
    st.sampled_from(VALUES),
    st.text(max_size=12),
    st.integers(-(10**30), 10**30).map(str),
    st.floats().map(repr),
)


def _no_traceback(cli, argv: list[str]) -> None:
    try:
        code, _, err = cli(*argv)
    except _WorkStartedError:
        return
    assert code in (0, 1, 2), (argv, code, err)
    assert "Traceback" not in err, (argv, err)
    if code == 2:
        assert len(err.strip().splitlines()) == 1, (argv, err)


@pytest.fixture
def dry_cli(cli, tmp_path, monkeypatch):
    """``cli`` with the long work replaced by :class:`_WorkStartedError`, run in ``tmp_path``."""
    for target in HEAVY:
        monkeypatch.setattr(target, _started)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "junk").write_bytes(b"\x00{not json")
    return cli


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(
    command=st.one_of(st.sampled_from(COMMANDS), st.text(max_size=8)),
    tokens=st.lists(TOKENS, max_size=8),
)
def test_junk_arguments_never_raise_a_traceback(dry_cli, command, tokens):
    argv = [command, *tokens]
    if "\x00" in "".join(argv):  # an operating system refuses NUL in argv; so does the shell
        argv = [a.replace("\x00", "") for a in argv]
    _no_traceback(dry_cli, argv)


JSON = st.recursive(
    st.none() | st.booleans() | st.integers(-5, 5) | st.floats() | st.text(max_size=5),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner,
                                                                   max_size=4),
    max_leaves=12,
)  # fmt: skip
JUNK_VALUES = st.one_of(JSON, st.sampled_from([None, [], {}, "x", -1, 0, 1e300, True]))


@st.composite
def junk_documents(draw: st.DrawFn) -> bytes:
    """Bytes, text, JSON of any shape, or a real file with one field spoilt or cut short."""
    kind = draw(st.sampled_from(["bytes", "json", "mutated-cx", "mutated-scenario", "cut"]))
    if kind == "bytes":
        return draw(st.binary(max_size=60))
    if kind == "json":
        return json.dumps(draw(JSON)).encode()
    if kind == "cut":
        text = CX.read_bytes()
        return text[: draw(st.integers(0, len(text) - 1))]
    data = json.loads(CX.read_text()) if kind == "mutated-cx" else dict(SCENARIO)
    node = data
    while True:  # walk down to a random field and spoil it
        key = draw(st.sampled_from(sorted(node)))
        child = node[key]
        if not isinstance(child, dict) or not child or draw(st.booleans()):
            if draw(st.booleans()):
                del node[key]
            else:
                node[key] = draw(JUNK_VALUES)
            break
        node = child
    return json.dumps(data).encode()


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(content=junk_documents(), command=st.sampled_from(["replay", "simulate"]))
def test_junk_files_never_raise_a_traceback(dry_cli, tmp_path, content, command):
    path = tmp_path / "doc.json"
    path.write_bytes(content)
    _no_traceback(dry_cli, [command, str(path)])
