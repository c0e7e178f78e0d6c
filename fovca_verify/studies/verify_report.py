"""The written report of ``fovca verify``: ``report.md``, a self-contained ``report.html`` (its
images embedded as data URIs, so the one file can be mailed or archived), and the margin
overview figure, rendered from the typed :class:`~.verify_records.VerifyResult`."""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Sequence
from pathlib import Path

from ..files import JSONObject, atomic_write_text
from ..findings.counterexample import Counterexample, replay_command
from ..findings.triage import fmt_best_margin, fmt_margin
from .risk.verify import RiskSection
from .verify_records import RobustnessSection, VerifyCampaign, VerifyResult

__all__ = [
    "load_findings",
    "margin_overview",
    "risk_html",
    "risk_lines",
    "robustness_rows",
    "write_reports",
]


def margin_overview(campaigns: Sequence[VerifyCampaign], path: Path) -> None:
    """One cell per (space, property): its best margin, red where a counterexample was found,
    blue where none was (not green: a campaign that found nothing proves nothing)."""
    import matplotlib.pyplot as plt
    import numpy as np

    from ..findings.plots import save_figure

    spaces = list(dict.fromkeys(c.space_name for c in campaigns))
    props = list(dict.fromkeys(c.summary.property_name for c in campaigns))
    state = np.zeros((len(spaces), len(props)))
    fig, ax = plt.subplots(
        figsize=(2.2 * len(props) + 1.5, 0.9 * len(spaces) + 1.4), constrained_layout=True
    )
    for c in campaigns:
        i, j = spaces.index(c.space_name), props.index(c.summary.property_name)
        best = c.summary.best_margin
        state[i, j] = -1 if c.summary.counterexamples else (0 if best is None else 1)
        label = "never applied" if best is None else f"{best:+.3g}"
        ax.text(j, i, f"{label}\n{c.summary.simulations} sims", ha="center", va="center",
                fontsize=9)  # fmt: skip
    cmap = plt.matplotlib.colors.ListedColormap(["#f4a6a6", "#dddddd", "#bcd6ee"])
    ax.imshow(state, cmap=cmap, vmin=-1, vmax=1, aspect="auto")
    ax.set_xticks(range(len(props)), props)
    ax.set_yticks(range(len(spaces)), spaces)
    ax.set_title("best margin found per campaign (red: counterexample; blue: none found)")
    save_figure(fig, path)


def load_findings(campaigns: Sequence[VerifyCampaign], out: Path) -> list[JSONObject]:
    """Every counterexample the campaigns wrote into ``out``, as one row each.

    ``kind`` is the finding's (``violation`` or ``numerical-fault``; records from before
    kinds are violations), ``triage`` its triage record as stored, with or without tiers.
    """
    rows = []
    for c in campaigns:
        for name in c.summary.counterexamples:
            path = out / c.folder / name
            cx = Counterexample.load(path)
            triage = cx.triage or {}
            stored = json.loads(path.read_text())  # fields this version may not model
            rows.append(
                {
                    "where": f"{c.space_name} / {c.summary.property_name}",
                    "property": c.summary.property_name,
                    "kind": stored.get("kind") or triage.get("kind") or "violation",
                    "file": str(path.relative_to(out)),
                    "png": str(path.with_suffix(".png").relative_to(out)),
                    "margin": cx.margin,
                    "time": cx.worst_time,
                    "aircraft": cx.worst_where,
                    "triage": triage,
                    "verdict": triage.get("verdict", "not triaged"),
                    "inside": triage.get("inside_hypotheses"),
                    "replay": replay_command(path, cx.controller),
                }
            )
    return rows


def _exit_line(result: VerifyResult) -> str:
    """What the exit code stands for; the claims table says what was shown."""
    if result.verdict == "FAIL":
        return f"Exit code 1: {result.headline.split('; ')[0]}."
    return (
        "Exit code 0: no obligation refuted and no counterexample found in "
        f"{result.simulations} campaign simulations. That is not a proof: the claims below "
        "say what was shown."
    )


def _ledger_rows(result: VerifyResult) -> list[tuple[str, str, str, str]]:
    """(id, equations, status, evidence) per entry, each followed by its sub-obligations
    (``steps``, when the ledger has them; a cross-check the status does not rest on says so)."""
    rows = []
    for e in result.ledger:
        rows.append((e.id, e.equations, str(e.status), e.evidence))
        for st in e.steps:
            link = "" if st.rests else " (cross-check)"
            rows.append((f"{e.id}/{st.name}", "", f"{st.status}{link}", st.text))
    return rows


def _claims_markdown(result: VerifyResult) -> list[str]:
    rows = [
        f"| {c.claim} | **{c.verdict.replace('|', '/')}** | [{c.evidence_label}]({c.evidence}) |"
        for c in result.claims
    ]
    return ["## The paper's claims", "", "| claim | verdict | evidence |", "|---|---|---|", *rows]


def _markdown(result: VerifyResult, findings: list[JSONObject]) -> str:
    lines = [
        f"# fovca verify: {result.headline}",
        "",
        _exit_line(result),
        "",
        *_claims_markdown(result),
        "",
        f"- controller: `{result.controller}`; seed {result.seed}, falsifier `{result.method}`",
        f"- hypotheses of the paper violated by the parameters: "
        f"{', '.join(result.hypotheses_violated) or 'none'}",
        f"- {result.simulations} simulations; {result.total_s:.0f} s in all",
        "",
        "![best margin per campaign](margins.png)",
        "",
        '## <a id="ledger"></a>Proof ledger (Propositions 1 and 2)',
        "",
        "| id | equations | status | evidence |",
        "|---|---|---|---|",
    ]
    lines += [
        f'| <a id="ledger-{ident}"></a>{ident} | {eqs} | **{status}** | '
        f"{evidence.replace('|', '/')} |"
        for ident, eqs, status, evidence in _ledger_rows(result)
    ]
    lines += [
        "",
        '## <a id="campaigns"></a>Campaigns',
        "",
        "| space | property | simulations | best margin | found |",
        "|---|---|---|---|---|",
    ]
    lines += [
        f"| {c.space_name} | {c.summary.property_name} | {c.summary.simulations} | "
        f"{fmt_best_margin(c.summary.best_margin, c.summary.property_name)} | "
        f"{len(c.summary.counterexamples)} |"
        for c in result.campaigns
    ]
    lines += ["", "## Findings", ""]
    if not findings:
        lines.append("None.")
    for f in findings:
        lines += [
            f"### {f['where']}: `{f['file']}`",
            "",
            f"margin {fmt_margin(f['margin'])} at t = {f['time'] or 0:.4g} s, aircraft "
            f"{f['aircraft']}; triage: {f['verdict']}; inside the paper's hypotheses: "
            f"{f['inside']}",
            "",
            f"![{f['file']}]({f['png']})",
            "",
            f"Replay: `{f['replay']}`",
            "",
        ]
    lines += ["", '## <a id="figures"></a>The paper\'s figures, reproduced', ""]
    fig6 = result.figures.fig6
    if fig6 is None:
        lines.append("Not run (a user's controller, or figures turned off).")
    else:
        lines += [
            f"![Fig. 6]({fig6.png})",
            "",
            "| claim | paper claims | we measured |",
            "|---|---|---|",
        ]
        lines += [f"| {c.claim} | {c.paper} | {c.measured} |" for c in fig6.study.claims]
        lines += ["", f"Notes and our reading of the paper: `{fig6.claims_md}`."]
    lines += risk_lines(result.figures.risk)
    lines += _robustness_lines(result)
    lines += ["", "## Timings", "", "| part | seconds |", "|---|---|"]
    lines += [f"| {part} | {seconds:.1f} |" for part, seconds in result.timings_s.items()]
    return "\n".join(lines) + "\n"


def risk_lines(section: RiskSection | None) -> list[str]:
    """The risk section of ``report.md`` (its summary lines were written by the study).

    Parameters
    ----------
    section : RiskSection or None
        The section (None: it did not run).

    Returns
    -------
    list of str
        The markdown lines, its title first.
    """
    lines = ["", '## <a id="risk"></a>Collision risk per encounter (Fig. 5 model)', ""]
    if section is None:
        return [*lines, "Not run (a user's controller, or figures turned off)."]
    if section.skipped is not None:
        return [*lines, f"Skipped: {section.skipped}."]
    lines += [line for line in section.summary if line]
    if "curve" in section.files:
        lines += ["", f"![risk curve]({section.files['curve']})"]
    return lines


_ROBUSTNESS_TITLE = "Where the guarantee ends beyond the ideal world"


def robustness_rows(section: RobustnessSection) -> list[tuple[str, str, str, str, str]]:
    """Per knob and property: knob, property, verdict, its evidence in words (written by the
    study), the ledger's tolerance."""
    out = []
    for row in section.rows:
        t = row.tolerance
        tol = "—" if t is None else f"{t.name} = {t.value:.4g} (ledger)"
        out.append((row.knob, row.property_name, row.verdict, row.found, tol))
    return out


_ROBUSTNESS_HEAD = ("knob", "property", "verdict", "evidence", "ledger tolerance")


def _robustness_intro(section: RobustnessSection, seconds: float) -> str:
    return (
        "A verdict per world knob and property: vacuous and derived (tight) rows cost no "
        f"simulation; the others a short boundary search ({section.probes} halvings after "
        f"its two ends, {section.budget_per_probe} simulations per probe), "
        f"{section.simulations} simulations in {seconds:.1f} s. No violation found is not a "
        "proof; a violation's tier is its triage in the world. The table is in "
        f"`{section.md}`; a longer search: `{section.command}`."
    )


def _robustness_lines(result: VerifyResult) -> list[str]:
    """The robustness section (``figures.robustness``,
    :mod:`fovca_verify.studies.robustness.study`)."""
    lines = ["", f'## <a id="robustness"></a>{_ROBUSTNESS_TITLE}', ""]
    section = result.figures.robustness
    if section is None:
        return [*lines, "Not run (a user's controller, or --budget-per-probe 0)."]
    lines += [_robustness_intro(section, result.timings_s["robustness sweeps"]), "",
              f"| {' | '.join(_ROBUSTNESS_HEAD)} |", "|---|---|---|---|---|"]  # fmt: skip
    lines += [f"| {' | '.join(row)} |" for row in robustness_rows(section)]
    return lines


def _robustness_html(result: VerifyResult) -> str:
    section = result.figures.robustness
    if section is None:
        return "<p>Not run (a user's controller, or --budget-per-probe 0).</p>"
    rows = "".join(
        "<tr>" + "".join(f"<td>{html.escape(cell)}</td>" for cell in row) + "</tr>"
        for row in robustness_rows(section)
    )
    head = "".join(f"<th>{h}</th>" for h in _ROBUSTNESS_HEAD)
    return (
        f"<p>{html.escape(_robustness_intro(section, result.timings_s['robustness sweeps']))}"
        f"</p><table><tr>{head}</tr>{rows}</table>"
    )


def risk_html(section: RiskSection | None, out: Path) -> str:
    """The risk section of ``report.html``, its curve embedded.

    Parameters
    ----------
    section : RiskSection or None
        The section (None: it did not run).
    out : Path
        The report's directory (the section's files are relative to it).

    Returns
    -------
    str
        The HTML of the section's body.
    """
    if section is None or section.skipped is not None:
        text = "Not run." if section is None else f"Skipped: {section.skipped}."
        return f"<p>{html.escape(text)}</p>"
    items = "".join(f"<li>{html.escape(line.removeprefix('- '))}</li>"
                    for line in section.summary if line)  # fmt: skip
    curve = section.files.get("curve")
    return f"<ul>{items}</ul>" + (_img(out, curve, "risk curve") if curve else "")


def _img(out: Path, rel: str, alt: str) -> str:
    data = base64.b64encode((out / rel).read_bytes()).decode("ascii")
    return f'<img class="figure" alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'


_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em;
       color: #222; }
#verdict { font-size: 1.5em; padding: .4em .8em; border-radius: .3em; color: white; }
#verdict.holds { background: #2e7d32; } #verdict.refuted { background: #c62828; }
#verdict.open { background: #8d5a00; } td.holds { color: #2e7d32; } td.open { color: #8d5a00; }
td.refuted { color: #c62828; } td.erratum { color: #6a1b9a; } td.not-run { color: #666; }
table { border-collapse: collapse; margin: 1em 0; font-size: .9em; }
td, th { border: 1px solid #ccc; padding: .25em .5em; vertical-align: top; text-align: left; }
td.status { font-weight: bold; white-space: nowrap; } #claims td.status { white-space: normal; }
img.figure { max-width: 100%; border: 1px solid #eee; margin: .5em 0; }
code { background: #f4f4f4; padding: 0 .2em; }
"""

# Counts the figures that really loaded (complete, with a size) and says so on the page.
_IMAGE_CHECK = """
<script>
window.addEventListener("load", function () {
  var images = Array.from(document.images);
  var loaded = images.filter(function (i) { return i.complete && i.naturalWidth > 0; });
  document.body.dataset.imagesTotal = images.length;
  document.body.dataset.imagesLoaded = loaded.length;
  document.getElementById("image-check").textContent =
    loaded.length + " of " + images.length + " figures loaded";
});
</script>
"""


def _html(result: VerifyResult, findings: list[JSONObject], out: Path) -> str:
    esc = html.escape
    paper_rows = "".join(
        f"<tr><td>{esc(c.claim)}</td><td class='status {esc(c.tone)}'>"
        f"{esc(c.verdict)}</td><td><a href='{esc(c.evidence)}'>"
        f"{esc(c.evidence_label)}</a></td></tr>"
        for c in result.claims
    )
    ledger_rows = "".join(
        f"<tr id='ledger-{esc(ident)}'><td>{esc(ident)}</td><td>{esc(eqs)}</td>"
        f"<td class='status'>{esc(status)}</td><td>{esc(evidence)}</td></tr>"
        for ident, eqs, status, evidence in _ledger_rows(result)
    )
    campaign_rows = "".join(
        f"<tr><td>{esc(c.space_name)}</td><td>{esc(c.summary.property_name)}</td>"
        f"<td>{c.summary.simulations}</td>"
        f"<td>{esc(fmt_best_margin(c.summary.best_margin, c.summary.property_name))}</td>"
        f"<td>{len(c.summary.counterexamples)}</td></tr>"
        for c in result.campaigns
    )
    finding_html = (
        "".join(
            f"<h3>{esc(f['where'])}: <code>{esc(f['file'])}</code></h3>"
            f"<p>margin {esc(fmt_margin(f['margin']))} at t = {f['time'] or 0:.4g} s, aircraft "
            f"{esc(str(f['aircraft']))}; triage: <b>{esc(f['verdict'])}</b>; inside the paper's "
            f"hypotheses: {esc(str(f['inside']))}</p>{_img(out, f['png'], f['file'])}"
            f"<p>Replay: <code>{esc(f['replay'])}</code></p>"
            for f in findings
        )
        or "<p>None.</p>"
    )
    fig6 = result.figures.fig6
    figures_html = "<p>Not run (a user's controller, or figures turned off).</p>"
    if fig6 is not None:
        claim_rows = "".join(
            f"<tr><td>{esc(c.claim)}</td><td>{esc(c.paper)}</td><td>{esc(c.measured)}</td></tr>"
            for c in fig6.study.claims
        )
        notes = "".join(f"<li>{esc(n)}</li>" for n in fig6.study.notes)
        figures_html = (
            f"{_img(out, fig6.png, 'Fig. 6 reproduced')}<table><tr><th>claim</th>"
            f"<th>paper claims</th><th>we measured</th></tr>{claim_rows}</table>"
            f"<details><summary>our reading of the paper</summary><ul>{notes}</ul></details>"
        )
    timing_rows = "".join(
        f"<tr><td>{esc(part)}</td><td>{seconds:.1f}</td></tr>"
        for part, seconds in result.timings_s.items()
    )
    hyp = ", ".join(result.hypotheses_violated) or "none"
    title = esc(result.headline)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>fovca verify: {title}</title>
<style>{_STYLE}</style></head>
<body>
<div id="verdict" class="{esc(result.headline_tone)}">fovca verify: {title}</div>
<p>{esc(_exit_line(result))}</p>
<h2 id="claims-title">The paper's claims</h2>
<table id="claims"><tr><th>claim</th><th>verdict</th><th>evidence</th></tr>{paper_rows}</table>
<ul><li>controller: <code>{esc(json.dumps(result.controller))}</code>; seed {result.seed},
falsifier <code>{esc(result.method)}</code></li>
<li>hypotheses of the paper violated by the parameters: {esc(hyp)}</li>
<li>{result.simulations} simulations; {result.total_s:.0f} s in all</li>
<li id="image-check">figures not checked (scripts disabled)</li></ul>
{_img(out, "margins.png", "best margin per campaign")}
<h2 id="ledger">Proof ledger (Propositions 1 and 2)</h2>
<table><tr><th>id</th><th>equations</th><th>status</th><th>evidence</th></tr>{ledger_rows}</table>
<h2 id="campaigns">Campaigns</h2>
<table><tr><th>space</th><th>property</th><th>simulations</th><th>best margin</th>
<th>found</th></tr>{campaign_rows}</table>
<h2>Findings</h2>{finding_html}
<h2 id="figures">The paper's figures, reproduced</h2>{figures_html}
<h2 id="risk">Collision risk per encounter (Fig. 5 model)</h2>{risk_html(result.figures.risk, out)}
<h2 id="robustness">{_ROBUSTNESS_TITLE}</h2>{_robustness_html(result)}
<h2>Timings</h2><table><tr><th>part</th><th>seconds</th></tr>{timing_rows}</table>
{_IMAGE_CHECK}
</body></html>
"""


def write_reports(result: VerifyResult, out: Path) -> None:
    """Write ``report.md`` (images beside it) and the self-contained ``report.html``."""
    findings = load_findings(result.campaigns, out)
    atomic_write_text(out / "report.md", _markdown(result, findings))
    atomic_write_text(out / "report.html", _html(result, findings, out))
