"""The robustness table (``robustness.md``) and one plot per searched row.

A row's plot draws its probes (worst margin against the knob's value; violated probes in red)
with the ledger's values as vertical lines: the sufficient tolerance (``T-bearing``,
``T-wind``, ``T-umax``), the derived exact boundary where there is one (``T-wind-tight``) and
the start-set value, so the searched boundary and the derived one are read side by side.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from ...files import JSONObject, writing
from ..tables import requirement_words

__all__ = [
    "robustness_markdown",
    "robustness_table",
    "write_row_plot",
]


def _value(x: float | None) -> str:
    return "—" if x is None else f"{x:.4g}"


def robustness_table(rows: Sequence[JSONObject]) -> list[str]:
    """Markdown: knob, property, verdict, last clean, first violation, simulations, tier,
    witness file and what the row shows."""
    lines = ["| knob | property | verdict | last clean | first violation | simulations | tier "
             "| witness | evidence |", "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for row in rows:
        witness = row.get("witness")
        file = "—" if not witness else f"`{Path(witness['file']).name}`"
        tier = "—" if row["tier"] is None else f"{row['tier']} ({row['triaged']} triaged)"
        lines.append(f"| {row['knob']} | {row['property']} | {row['verdict']} | "
                     f"{_value(row['last_clean'])} | {_value(row['first_violation'])} | "
                     f"{row['simulations']} | {tier} | {file} | {row['found']} |")  # fmt: skip
    return lines


def robustness_markdown(data: JSONObject) -> str:
    """``robustness.md``: the setting, the verdicts' meaning and the table."""
    s = data["settings"]
    own = s.get("requirement")
    triaged = (
        "a requirement's violations are not triaged here (fovca fuzz --spec triages them) "
        "and its witness keeps the whole run (its margin has no worst moment)"
        if own is not None
        else f"up to {s['triage_k']} violations triaged per row"
    )
    lines = [
        "# Where the guarantee ends: one verdict per knob and property",
        "",
        *(
            []
            if own is None
            else [
                f"Judged by the {requirement_words(own)}, searched on its "
                "margin (negative: violated) under every knob.",
                "",
            ]
        ),
        f"Pair space, {s['method']}, boundary search: the harshest value, the ideal one, then "
        f"{s['probes']} halvings, each probe {s['budget_per_probe']} simulations after the "
        f"witnesses of harsher values; {s['control_points']} control points per adversarial "
        f"signal; {triaged}; {data['seconds']:.1f} s.",
        "",
        "Verdicts: `tight` (the ledger derives the boundary: certified below, a witness "
        "beyond), `boundary` (first violation found, last value clean in N simulations), "
        "`vacuous` (the property cannot depend on the knob: derived, no simulation), "
        "`start-set` (the start states violate it at t = 0 below the value), `no violation "
        "found` (in N simulations, at the harshest value). A clean probe is only as strong as "
        "its search.",
        "",
        *robustness_table(data["rows"]),
        "",
    ]
    return "\n".join(lines)


def write_row_plot(path: Path, row: JSONObject) -> Path:
    """A row's probes and the ledger's lines, as a PNG at ``path``."""
    import matplotlib.pyplot as plt

    from ...findings import plots  # noqa: F401  (selects the Agg backend)

    probes = row["search"]["probes"]
    fig, ax = plt.subplots(figsize=(6.0, 3.2))
    for p in probes:
        if p["margin"] is None:
            continue
        ax.plot(p["value"], p["margin"], "o", color="red" if p["violated"] else "tab:blue",
                ms=5)  # fmt: skip
    ax.axhline(0.0, color="grey", lw=0.8)
    lines = []
    if row["tolerance"] is not None:
        lines.append((row["tolerance"]["value"], f"{row['tolerance']['name']} (sufficient)",
                      "purple"))  # fmt: skip
    if row["derived"] is not None:
        lines.append((row["derived"]["value"], f"{row['derived']['name']} (exact)", "green"))
    if row["start_set"] is not None:
        lines.append((row["start_set"]["value"], "start-set value", "orange"))
    for x, label, color in lines:
        if row["low"] <= x <= row["high"]:
            ax.axvline(x, color=color, ls="--", lw=1.2, label=f"{label} = {x:.4g}")
    ax.set_xlabel(row["knob"])
    ax.set_ylabel(f"worst {row['property']} margin")
    ax.set_title(f"{row['knob']}: {row['property']} ({row['verdict']})", fontsize=10)
    if lines:
        ax.legend(loc="best", fontsize=7)
    fig.tight_layout()
    with writing(path):
        fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
