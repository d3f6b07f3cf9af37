"""The study report: ``study.html`` (Jinja2) and ``study.png`` / ``study.svg`` (matplotlib) in the study folder.

Built from the seeds' summaries alone, so it can be rebuilt at any time (``bench study --report-only``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import jinja2
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from bench.study.statistics import decision_rates, distributions, verdict_rates  # noqa: E402

TEMPLATES = Path(__file__).parent / "templates"


def figure(summaries: list[dict[str, Any]], path: Path) -> list[Path]:
    """Histograms of every measurement, and measured against true static error when truths are known."""
    dists = distributions(summaries)
    truths = [s for s in summaries if s["results"] and s.get("truth") and "static_characteristic" in s["results"]]
    panels = len(dists) + (1 if truths else 0)
    columns = min(3, max(1, panels))
    rows = max(1, math.ceil(panels / columns))
    fig, axes = plt.subplots(rows, columns, figsize=(4.2 * columns, 3.2 * rows), squeeze=False)
    for ax, d in zip(axes.flat, dists):
        ax.hist(d.values, bins=max(5, min(30, len(d.values) // 2)), color="#4a78a8", edgecolor="white")
        ax.set_title(d.name, fontsize=8)
        ax.tick_params(labelsize=7)
    if truths:
        ax = axes.flat[len(dists)]
        for verdict, colour in (("PASS", "#2a9d4a"), ("FAIL", "#c0392b")):
            chosen = [s for s in truths if s["verdict"] == verdict]
            ax.scatter([s["truth"]["static_max_abs_heading_error_deg"] for s in chosen],
                       [s["results"]["static_characteristic"]["max_abs_heading_error_deg"] for s in chosen],
                       s=14, color=colour, label=f"measured {verdict}")
        limit = truths[0]["results"]["static_characteristic"]["limit_deg"]
        ax.axvline(limit, color="grey", lw=0.8)
        ax.axhline(limit, color="grey", lw=0.8)
        ax.set_xlabel("true static max |heading error|, deg", fontsize=7)
        ax.set_ylabel("measured, deg", fontsize=7)
        ax.legend(fontsize=6)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[panels:]:
        ax.axis("off")
    fig.tight_layout()
    written = []
    for suffix in (".png", ".svg"):
        fig.savefig(path.with_suffix(suffix), dpi=110)
        written.append(path.with_suffix(suffix))
    plt.close(fig)
    return written


def write_report(directory: Path, summaries: list[dict[str, Any]]) -> Path:
    spec = json.loads((directory / "study.json").read_text())
    figure(summaries, directory / "study.png")
    environment = jinja2.Environment(loader=jinja2.FileSystemLoader(TEMPLATES), autoescape=True)
    html = environment.get_template("study.html.j2").render(
        spec=spec, summaries=summaries, distributions=distributions(summaries), verdicts=verdict_rates(summaries),
        decisions=decision_rates(summaries), unfinished=[s for s in summaries if not s["results"]])
    path = directory / "study.html"
    path.write_text(html)
    (directory / "statistics.json").write_text(json.dumps(statistics_document(summaries), indent=2))
    return path


def statistics_document(summaries: list[dict[str, Any]]) -> dict[str, Any]:
    """The report's numbers as JSON (what the tests and a second study compare)."""
    def as_dict(r):  # noqa: ANN001, ANN202
        return {"count": r.count, "total": r.total, "value": r.value, "ci95": [r.low, r.high]}

    decisions = decision_rates(summaries)
    return {"distributions": {d.name: d.summary for d in distributions(summaries)},
            "verdict_rates": {k: as_dict(r) for k, r in verdict_rates(summaries).items()},
            "decision_rates": None if decisions is None else {k: as_dict(r) for k, r in decisions.items()},
            "verdicts": {str(s["seed"]): s["verdict"] for s in summaries}}
