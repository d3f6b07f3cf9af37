"""Rendering the acceptance report (HTML and PDF) from a campaign record directory alone.

Everything the report states is read from the record (``results.json``, ``snapshot.json`` and
the raw files it digests), so ``bench report DIR`` gives the same report on any machine, offline.
"""

from __future__ import annotations

import re
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import jinja2
import weasyprint

import bench
from bench.config import ConfigError
from bench.reports import figures, offline
from bench.reports.sections import SECTIONS
from bench.reports.record import (
    NOT_RECORDED, RESULTS, SNAPSHOT, digests, event_log, load_results, load_snapshot, lookup,
    reference_uncertainty_deg, utc_text,
)

TEMPLATE = "acceptance.html.j2"
KINDS = {"calibration": ("CAL", "Calibration"), "noise": ("NOI", "Noise characterisation")}
"""Report id prefix and title word per procedure; any other procedure is an acceptance test."""
ACCEPTANCE = ("ACC", "Acceptance test")
RECOMMENDED_TUR = 4.0
"""The usual minimum test uncertainty ratio; below it the report says so beside the verdict."""


def render_report(record_dir: Path) -> tuple[Path, Path]:
    """Write ``report.html`` and ``report.pdf`` into ``record_dir``; return their paths."""
    record_dir = Path(record_dir)
    if not record_dir.is_dir():
        raise ConfigError(record_dir, "", "a campaign record directory")
    results = load_results(record_dir / RESULTS)
    snapshot = load_snapshot(record_dir / SNAPSHOT)
    html = _environment().get_template(TEMPLATE).render(**context(record_dir, results, snapshot))
    html_path, pdf_path = record_dir / "report.html", record_dir / "report.pdf"
    html_path.write_text(html, encoding="utf-8")
    document = weasyprint.HTML(string=html, base_url=record_dir.as_uri() + "/", url_fetcher=offline.offline_fetcher())
    document.write_pdf(pdf_path)
    return html_path, pdf_path


def context(record_dir: Path, results: dict[str, Any], snapshot: dict[str, Any]) -> dict[str, Any]:
    """The template's variables: identity, conditions, verdicts with uncertainty, figures, digests."""
    u_ref = reference_uncertainty_deg(results, snapshot)
    campaign = str(lookup(snapshot, "started", record_dir.name))  # the campaign id is its start, UTC
    ended, logged_deviations = event_log(record_dir)
    static, runs = results.get("static_characteristic"), results.get("run_to_run")
    return {
        "report_id": report_id(results["unit_serial"], campaign, results["procedure"]),
        "report_kind": KINDS.get(results["procedure"], ACCEPTANCE)[1],
        "campaign_id": campaign,
        "results": results,
        "get": lambda dotted, default=NOT_RECORDED: lookup(snapshot, dotted, default),
        "started": utc_text(results["started"] or lookup(snapshot, "started")),
        "finished": utc_text(results["finished"] or ended or NOT_RECORDED),
        "deviations": results["deviations"] + [d for d in logged_deviations if d not in results["deviations"]],
        "issued": utc_text(datetime.now(UTC)),
        "parameters": parameters(snapshot),
        "u_ref": u_ref,
        "static_decision": _decision(static["limit_deg"], u_ref) if static else None,
        "static_figure": figures.static_figure(static) if static else None,
        "run_figure": figures.run_to_run_figure(runs) if runs else None,
        "sections": [{"title": s.title, "template": s.template, "section": results[s.key],
                      "figures": s.figures(results[s.key])} for s in SECTIONS if s.key in results],
        "conformity_rows": [row for s in SECTIONS if s.key in results for row in s.conformity(results[s.key])],
        "digests": digests(record_dir),
        "renderer": bench.__version__,
        "recommended_tur": RECOMMENDED_TUR,
        "font_faces": offline.font_faces_css(),
    }


def parameters(snapshot: dict[str, Any]) -> list[tuple[str, str]]:
    """(name, value with unit) rows from ``{name: value}`` or ``[{"name", "value", "unit"}, …]``."""
    given = snapshot.get("parameters") or {}
    if isinstance(given, dict):
        return [(str(name), str(value)) for name, value in sorted(given.items())]
    if isinstance(given, list) and all(isinstance(p, dict) and "name" in p for p in given):
        return [(str(p["name"]), f"{p.get('value', NOT_RECORDED)} {p.get('unit', '')}".strip()) for p in given]
    raise ConfigError(SNAPSHOT, "parameters", "an object of name: value or a list of {name, value, unit}", given)


def report_id(serial: str, campaign: str, procedure: str = "acceptance") -> str:
    """A unique, CSS-safe id: the kind of report, the unit and its campaign (one record directory per campaign)."""
    prefix = KINDS.get(procedure, ACCEPTANCE)[0]
    return re.sub(r"[^A-Za-z0-9._-]+", "_", f"{prefix}-{serial}-{campaign}")


def _decision(limit: float, u_ref: float | None) -> dict[str, Any]:
    """TUR and the guarded limit a w = U rule would use, for the conformity statement."""
    if not u_ref:
        return {"tur": None, "guarded_limit": None}
    return {"tur": limit / u_ref, "guarded_limit": max(limit - u_ref, 0.0)}


def _environment() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.PackageLoader("bench.reports", "templates"),
        autoescape=True, undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
    )
