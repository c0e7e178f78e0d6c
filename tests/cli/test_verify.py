"""``fovca verify``: the main job's verdict, report files, and the report in a real browser."""

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from fovca_verify.cli import main

HERE = Path(__file__).parent


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("verify")
    code = main(["verify", "--budget-per-campaign", "200", "--out", str(out), "--json"])
    return code, out


def test_verify_on_the_paper_law_says_what_was_shown(report):
    code, out = report
    result = json.loads((out / "verify.json").read_text())
    assert code == 0 and result["verdict"] == "PASS"  # exit-code verdict: nothing refuted
    assert {e["id"] for e in result["ledger"]} >= {"P1", "P2-eq21", "E-eq3"}
    assert len(result["campaigns"]) == 16  # 4 properties x 4 spaces
    assert result["figures"]["fig6"]["runs"] == 1000
    assert {"proof ledger", "fuzz pair separation"} <= set(result["timings_s"])
    claims = {c["claim"].split(":")[0]: c for c in result["claims"]}
    assert claims["Proposition 2"]["verdict"].startswith("proof incomplete: ")
    assert claims["Fig. 6"]["verdict"].startswith("not reproduced: 1.10 vs about 3")
    assert claims["no run comes closer than 2r (separation, Sec. II; Fig. 6)"]["tone"] == "open"
    assert result["headline"].startswith(f"no counterexample found in {result['simulations']} ")
    assert "Prop. 2 proof incomplete" in result["headline"] and "PASS" not in result["headline"]
    assert result["headline_tone"] == "open"  # not green: Prop. 2 rests on informal steps


def test_report_md_opens_with_the_claims(report):
    _, out = report
    md = (out / "report.md").read_text()
    result = json.loads((out / "verify.json").read_text())
    assert md.startswith(f"# fovca verify: {result['headline']}\n")
    sections = re.findall(r"^## (.*)$", md, flags=re.M)
    assert sections[0] == "The paper's claims" and "Proof ledger" in sections[1]
    table = md.split("## The paper's claims")[1].split("\n\n")[1].splitlines()
    assert table[0] == "| claim | verdict | evidence |"
    assert [row.split(" | ")[0] for row in table[2:]] == [
        "| " + c["claim"] for c in result["claims"]
    ]
    assert "[ledger P1](#ledger-P1)" in table[2] and '<a id="ledger-P1"></a>' in md
    assert "(figures/fig6/claims.md)" in md and (out / "figures/fig6/claims.md").exists()


def test_report_html_opens_with_the_claims(report):
    _, out = report
    page = (out / "report.html").read_text()
    result = json.loads((out / "verify.json").read_text())
    assert 'id="verdict" class="open"' in page and "PASS" not in page.split("</h2>")[0]
    assert page.index('id="claims"') < page.index('id="ledger"') < page.index('id="campaigns"')
    claims_table = page.split('<table id="claims">')[1].split("</table>")[0]
    assert claims_table.count("<tr>") == len(result["claims"]) + 1
    assert "Proposition 2" in claims_table and "proof incomplete" in claims_table
    assert "<a href='#ledger-P1'>" in claims_table and "id='ledger-P1'" in page
    assert "class='status holds'>certified<" in claims_table


def test_report_lists_sub_obligations_under_their_entry(report, tmp_path):
    from fovca_verify.studies.verify_records import VerifyResult
    from fovca_verify.studies.verify_report import write_reports

    _, out = report
    copy = tmp_path / "report"
    shutil.copytree(out, copy)
    result = json.loads((copy / "verify.json").read_text())
    entry = next(e for e in result["ledger"] if e["id"] == "P2-limit")
    entry["steps"] = [
        {"id": "P2-limit/substitution", "status": "informal", "text": "a length = an angle"},
        {"id": "P2-limit/code", "status": "checked", "text": "sampled", "rests": False},
    ]
    write_reports(VerifyResult.from_dict(result), copy)
    md = (copy / "report.md").read_text()
    assert (
        '| <a id="ledger-P2-limit/substitution"></a>P2-limit/substitution |  | **informal** ' in md
    )
    assert "**checked (cross-check)** | sampled |" in md
    assert md.index('ledger-P2-limit"') < md.index("ledger-P2-limit/substitution")
    page = (copy / "report.html").read_text()
    assert "<tr id='ledger-P2-limit/code'><td>P2-limit/code</td>" in page


def test_report_html_is_self_contained(report):
    _, out = report
    page = (out / "report.html").read_text()
    assert re.findall(r'<img[^>]+src="([^"]+)"', page)
    assert all(src.startswith("data:image/png;base64,")
               for src in re.findall(r'<img[^>]+src="([^"]+)"', page))  # fmt: skip


def test_verify_fails_on_a_broken_controller(cli, tmp_path, monkeypatch):
    monkeypatch.chdir(HERE)
    code, out, err = cli("verify", "--controller", "broken_controllers:chaser",
                         "--budget", "12", "--space", "pair", "--property", "separation",
                         "--out", tmp_path, "--json")  # fmt: skip
    result = json.loads(out)
    assert re.search(r"fovca verify: a [\d.]+ s probe ran broken_controllers:chaser at "
                     r"[\d.e+]+ simulations/s: 1 campaigns \(12 simulations\) will take about",
                     err), err  # fmt: skip
    assert code == 1 and result["verdict"] == "FAIL"
    assert result["campaigns_with_counterexamples"] == ["pair/separation"]
    assert result["headline"].startswith("broken_controllers:chaser: separation refuted: ")
    assert " | the paper's law (not your controller): Prop. 1 " in result["headline"]
    separation = next(c for c in result["claims"] if c["claim"].startswith("separation of"))
    assert separation["tone"] == "refuted" and "witness campaigns/" in separation["verdict"]
    assert "broken_controllers:chaser" in separation["claim"]  # its runs, not the paper's
    assert separation["evidence"].startswith("campaigns/pair-separation/")
    assert (tmp_path / separation["evidence"]).exists()
    page = (tmp_path / "report.html").read_text()
    assert 'id="verdict" class="refuted"' in page and "fovca replay" in page


def _entry(ident, status):
    from fovca_verify.symbolic import LedgerEntry, Status

    return LedgerEntry(ident, "eq. (0)", f"title of {ident}", Status(status), "evidence", (), (),
                       "statement", {})  # fmt: skip


@pytest.mark.parametrize(
    ("p1", "code", "tone", "lead"),
    [("refuted", 1, "refuted", "refuted: P1"),
     ("inconclusive", 0, "open", "no counterexample found in 10 ")],
)  # fmt: skip
def test_verify_headline_follows_the_ledger(cli, tmp_path, monkeypatch, p1, code, tone, lead):
    import fovca_verify.symbolic as symbolic

    rows = [_entry("P1", p1), _entry("P2-a", "proved"), _entry("P2-b", "informal")]
    monkeypatch.setattr(symbolic, "ledger", lambda params=None: rows)
    got, out, _ = cli("verify", "--budget-per-campaign", "10", "--space", "pair", "--property",
                      "separation", "--no-figures", "--out", tmp_path, "--json")  # fmt: skip
    result = json.loads(out)
    assert got == code and result["headline"].startswith(lead)
    assert result["headline_tone"] == tone
    assert "Prop. 2 proof incomplete (1 informal step)" in result["headline"]
    p1_row = result["claims"][0]
    assert p1_row["verdict"].startswith(p1) and p1_row["tone"] == tone
    assert f'id="verdict" class="{tone}"' in (tmp_path / "report.html").read_text()


def test_verify_json_reads_back_into_the_typed_result(report):
    from fovca_verify.studies.verify import VerifyResult

    _, out = report
    text = (out / "verify.json").read_text()
    data = json.loads(text)
    result = VerifyResult.from_dict(data)
    assert result.to_dict() == data and list(result.to_dict()) == list(data)
    assert json.dumps(result.to_dict(), indent=2) + "\n" == text  # bit for bit
    assert all(c.summary.property_name == d["property"]
               for c, d in zip(result.campaigns, data["campaigns"], strict=True))  # fmt: skip


def test_terminal_prints_the_headline_then_the_claims(report, capsys):
    from fovca_verify.cli.verify import print_claims
    from fovca_verify.studies.verify import VerifyResult

    _, out = report
    result = json.loads((out / "verify.json").read_text())
    print_claims(VerifyResult.from_dict(result))
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == f"verdict    {result['headline']}" and lines[1] == "claims"
    assert lines[2].split()[0] == "shown" and "Proposition 1" in lines[2]
    assert lines[3].strip() == result["claims"][0]["verdict"]
    assert len(lines) == 2 + 2 * len(result["claims"])


def test_verify_bad_input(cli, tmp_path):
    code, _, err = cli("verify", "--budget-per-campaign", "0", "--out", tmp_path)
    assert code == 2 and "--budget-per-campaign: 0" in err and len(err.splitlines()) == 1


def _chromium():
    return shutil.which("chromium") or shutil.which("chromium-browser")


def test_report_opens_in_headless_chromium(report, tmp_path):
    browser = _chromium()
    if browser is None:
        if os.environ.get("FOVCA_REQUIRE_BROWSER"):
            pytest.fail("FOVCA_REQUIRE_BROWSER is set but no chromium is installed")
        pytest.skip("Debian's chromium is not installed (.ci/run installs it)")
    _, out = report
    flags = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
             "--no-first-run", "--disable-background-networking", "--disable-component-update",
             "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}",
             "--virtual-time-budget=10000"]  # fmt: skip
    url = (out / "report.html").resolve().as_uri()
    dom = subprocess.run([*flags, "--dump-dom", url], capture_output=True, text=True,
                         timeout=120, check=False).stdout  # fmt: skip
    loaded = re.search(r'data-images-loaded="(\d+)"', dom)
    total = re.search(r'data-images-total="(\d+)"', dom)
    assert loaded and total, dom[:500]
    assert int(total.group(1)) >= 1 and loaded.group(1) == total.group(1)
    assert re.search(r'id="verdict"[^>]*>fovca verify: no counterexample found in \d+ ', dom)
    assert re.search(r'<table id="claims">.*Proposition 1.*</table>', dom, flags=re.S)
    assert f"{total.group(1)} of {total.group(1)} figures loaded" in dom
    shot = tmp_path / "report.png"
    subprocess.run([*flags, f"--screenshot={shot}", "--window-size=1200,900", url],
                   capture_output=True, timeout=120, check=False)  # fmt: skip
    assert shot.exists() and shot.stat().st_size > 10_000


def test_report_has_the_robustness_table(report):
    _, out = report
    result = json.loads((out / "verify.json").read_text())
    section = result["figures"]["robustness"]
    knobs = {row["knob"] for row in section["rows"]}
    assert {"bearing", "wind", "u_max", "latency", "p_miss", "detection_range"} <= knobs
    assert section["simulations"] == sum(r["simulations"] for r in section["rows"]) > 0
    assert "robustness sweeps" in result["timings_s"]
    md = (out / "report.md").read_text()
    assert "Where the guarantee ends beyond the ideal world" in md
    assert "T-umax = 0.8113" in md and "| u_max | turn-bound |" in md
    assert f"{section['simulations']} simulations in" in md
    assert "T-wind" in (out / "report.html").read_text()
    assert (out / section["md"]).exists()


def test_robustness_budget_0_skips_the_sweeps(cli, tmp_path):
    code, _, _ = cli("verify", "--budget-per-campaign", "10", "--space", "pair", "--property",
                     "separation", "--no-figures", "--budget-per-probe", "0",
                     "--out", tmp_path, "--json")  # fmt: skip
    assert code == 0
    result = json.loads((tmp_path / "verify.json").read_text())
    assert "robustness" not in result["figures"] and "robustness sweeps" not in result["timings_s"]
    assert (
        "Not run (a user's controller, or --budget-per-probe 0)."
        in (tmp_path / "report.md").read_text()
    )
    code, _, err = cli("verify", "--budget-per-probe", "-1", "--out", tmp_path / "x")
    assert code == 2 and "--budget-per-probe" in err and len(err.splitlines()) == 1
