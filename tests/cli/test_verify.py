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
    code = main(["verify", "--budget", "200", "--out", str(out), "--json"])
    return code, out


def test_verify_passes_on_the_paper_law(report):
    code, out = report
    result = json.loads((out / "verify.json").read_text())
    assert code == 0 and result["verdict"] == "PASS"
    assert {e["id"] for e in result["ledger"]} >= {"P1", "P2-eq21", "E-eq3"}
    assert len(result["campaigns"]) == 12
    assert result["figures"]["fig6"]["runs"] == 1000
    assert {"proof ledger", "fuzz pair separation"} <= set(result["timings_s"])
    md = (out / "report.md").read_text()
    assert md.startswith("# fovca verify: PASS") and "## Proof ledger" in md


def test_report_html_is_self_contained(report):
    _, out = report
    page = (out / "report.html").read_text()
    assert 'id="verdict" class="PASS"' in page
    assert re.findall(r'<img[^>]+src="([^"]+)"', page)
    assert all(src.startswith("data:image/png;base64,")
               for src in re.findall(r'<img[^>]+src="([^"]+)"', page))  # fmt: skip


def test_verify_fails_on_a_broken_controller(cli, tmp_path, monkeypatch):
    monkeypatch.chdir(HERE)
    code, out, _ = cli("verify", "--controller", "broken_controllers:chaser",
                       "--budget", "12", "--space", "pair", "--property", "separation",
                       "--out", tmp_path, "--json")  # fmt: skip
    result = json.loads(out)
    assert code == 1 and result["verdict"] == "FAIL"
    assert result["campaigns_with_counterexamples"]
    page = (tmp_path / "report.html").read_text()
    assert 'class="FAIL"' in page and "fovca replay" in page


def test_verify_bad_input(cli, tmp_path):
    code, _, err = cli("verify", "--budget", "0", "--out", tmp_path)
    assert code == 2 and "--budget: 0" in err and len(err.splitlines()) == 1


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
    assert re.search(r'id="verdict"[^>]*>fovca verify: PASS<', dom)
    assert f"{total.group(1)} of {total.group(1)} figures loaded" in dom
    shot = tmp_path / "report.png"
    subprocess.run([*flags, f"--screenshot={shot}", "--window-size=1200,900", url],
                   capture_output=True, timeout=120, check=False)  # fmt: skip
    assert shot.exists() and shot.stat().st_size > 10_000
