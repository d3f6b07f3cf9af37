"""Rendering the acceptance report (HTML and PDF) from a campaign record directory alone.

Everything the report states is read from the record (``results.json``, ``snapshot.json`` and
the raw files it digests), so ``bench report DIR`` gives the same report on any machine, offline.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from datetime import UTC, date, datetime
from pathlib import Path
from typing import Any

import jinja2
import weasyprint

import bench
from bench.checked_toml import ConfigError
from bench.parameters import Parameter
from bench.engine.procedure import PROCEDURES, load_procedure
from bench.records.record import APPROVALS, SNAPSHOT, SUMMARY, report_revision
from bench.metrology import paper
from bench.reports import figures, metrology, offline
from bench.reports.identity import identity
from bench.reports.sections import SECTIONS, Section
from bench.reports.record import (
    NOT_RECORDED, digests, event_log, load_results, load_snapshot, lookup, reference_uncertainty_deg, utc_text,
)

TEMPLATE = "acceptance.html.j2"
ACCEPTANCE = ("ACC", "Acceptance test")
"""Report id prefix and title word of a procedure that declares no REPORT_KIND."""
RECOMMENDED_TUR = 4.0
"""The usual minimum test uncertainty ratio; below it the report says so beside the verdict."""


def render_report(record_dir: Path, revision: dict[str, Any] | None = None) -> tuple[Path, Path]:
    """Write ``report.html`` and ``report.pdf`` into ``record_dir``; return their paths.

    ``revision`` (bench/reports/approval.py): a later revision, written to its own files and never over an
    existing one; once a record holds approvals, its first revision is not rendered again.
    """
    record_dir = Path(record_dir).resolve()  # a relative path has no file URI
    if not record_dir.is_dir():
        raise ConfigError(record_dir, "", "a campaign record directory")
    if revision is None and (record_dir / APPROVALS).exists():
        raise ConfigError(record_dir / APPROVALS, "", "no approval, to render revision 1 again (an approved report "
                          "changes only as a new revision: bench approve)")
    snapshot = load_snapshot(record_dir / SNAPSHOT)
    kind, sections = procedure_report(str(snapshot.get("procedure", "")), snapshot.get("report"))
    results = load_results(record_dir / SUMMARY, sections)
    html = _environment(sections).get_template(TEMPLATE).render(**context(record_dir, results, snapshot, kind,
                                                                          sections), revision=revision)
    names = report_revision(revision["number"] if revision else 1)
    html_path, pdf_path = record_dir / names[0], record_dir / names[1]
    mode = "x" if revision else "w"  # a later revision never replaces a file
    with html_path.open(mode, encoding="utf-8") as handle:
        handle.write(html)
    document = weasyprint.HTML(string=html, base_url=record_dir.as_uri() + "/", url_fetcher=offline.offline_fetcher())
    with pdf_path.open(mode + "b") as handle:
        document.write_pdf(handle)
    return html_path, pdf_path


def procedure_report(procedure: str, recorded: dict[str, Any] | None = None) -> tuple[tuple[str, str], list[Section]]:
    """The report kind and the sections of ``procedure``: the built-in sections, then those its script brings
    (``SECTIONS``). The kind is the record's own (``recorded``: the snapshot's ``report``), else, for a record
    from before the record kept it, the script's ``REPORT_KIND``; a procedure no longer in procedures/ gets
    the built-in sections."""
    kind = tuple(recorded["kind"]) if recorded and recorded.get("kind") else ACCEPTANCE
    if not (PROCEDURES / f"{procedure}.py").is_file():
        return kind, list(SECTIONS)
    module = load_procedure(procedure)
    if recorded is None:
        kind = getattr(module, "REPORT_KIND", ACCEPTANCE)
    return kind, [*SECTIONS, *getattr(module, "SECTIONS", ())]


def context(record_dir: Path, results: dict[str, Any], snapshot: dict[str, Any],
            kind: tuple[str, str] = ACCEPTANCE, sections: list[Section] = SECTIONS) -> dict[str, Any]:
    """The template's variables: identity, conditions, measurements and verdicts with uncertainty, figures,
    digests."""
    u_ref = reference_uncertainty_deg(results, snapshot)
    campaign = str(lookup(snapshot, "started", record_dir.name))  # the campaign id is its start, UTC
    ended, logged_deviations = event_log(record_dir)
    who = identity(snapshot, campaign_day(results["started"] or campaign))
    static, runs = results.get("static_characteristic"), results.get("run_to_run")
    method_deviations = [d for part in (static, runs) if part for d in part["method_deviations"]]
    judged = metrology.conformity(results, u_ref)
    return {
        "report_title": f"{kind[1]} report" + (" (reduced method)" if method_deviations else ""),
        "method_deviations": method_deviations,
        "judged": judged,
        "rules": metrology.rules(judged),
        "paper": paper,
        "report_id": report_id(results["unit_serial"], campaign, kind[0]),
        "report_kind": kind[1],
        "campaign_id": campaign,
        "results": results,
        "get": lambda dotted, default=NOT_RECORDED: lookup(snapshot, dotted, default),
        "station": snapshot["station"],
        "station_description": snapshot["station_description"],
        "started": utc_text(results["started"] or lookup(snapshot, "started")),
        "finished": utc_text(results["finished"] or ended or NOT_RECORDED),
        "deviations": results["deviations"] + [d for d in logged_deviations if d not in results["deviations"]],
        "issued": utc_text(datetime.now(UTC)),
        "parameters": parameters(snapshot, recorded_parameters(snapshot)),
        "who": who,
        "u_ref": u_ref,
        "static_figure": figures.static_figure(static) if static else None,
        "run_figure": figures.run_to_run_figure(runs) if runs else None,
        "sections": [{"title": s.title, "template": s.template, "section": results[s.key],
                      "figures": s.figures(results[s.key])} for s in sections if s.key in results],
        "conformity_rows": [row for s in sections if s.key in results for row in s.conformity(results[s.key])],
        "digests": digests(record_dir),
        "renderer": bench.__version__,
        "recommended_tur": RECOMMENDED_TUR,
        "font_faces": offline.font_faces_css(),
    }


def parameters(snapshot: dict[str, Any], declared: dict[str, Parameter] | None = None) -> list[dict[str, str]]:
    """Rows {name, value, unit, description} from the snapshot's ``{name: value}``, with the unit and description
    the procedure declares (a parameter it no longer declares: "not declared")."""
    given = snapshot.get("parameters") or {}
    if not isinstance(given, dict):
        raise ConfigError(SNAPSHOT, "parameters", "an object of name: value", given)
    declared = declared or {}
    rows = []
    for name, value in sorted(given.items()):
        spec = declared.get(str(name))
        rows.append({"name": str(name), "value": str(value), "unit": spec.unit if spec else "",
                     "description": (spec.doc or "no description") if spec else "not declared by the procedure now"})
    return rows


@dataclass(frozen=True)
class DeclaredParameter:
    """A parameter's unit and description as the record keeps them (the snapshot's ``report.parameters``)."""

    unit: str
    doc: str


def recorded_parameters(snapshot: dict[str, Any]) -> dict[str, DeclaredParameter | Parameter]:
    """The parameters' units and descriptions as the record kept them; for a record from before it kept them,
    as the procedure declares them today."""
    recorded = (snapshot.get("report") or {}).get("parameters")
    if not isinstance(recorded, dict):
        return declared_parameters(str(snapshot.get("procedure", "")))
    return {str(name): DeclaredParameter(str(spec.get("unit", "")), str(spec.get("doc", "")))
            for name, spec in recorded.items() if isinstance(spec, dict)}


def declared_parameters(procedure: str) -> dict[str, Parameter]:
    """The parameters ``procedure`` declares today (none when its script is no longer in procedures/)."""
    if not procedure or not (PROCEDURES / f"{procedure}.py").is_file():
        return {}
    return dict(load_procedure(procedure).PARAMETERS.declared)


def campaign_day(started: str) -> date | None:
    """The campaign's UTC day from its id (YYYYMMDDTHHMMSSZ) or ISO text; None when it cannot be read."""
    for parse in (lambda t: datetime.strptime(t, "%Y%m%dT%H%M%SZ"), datetime.fromisoformat):
        try:
            return parse(started).date()
        except (ValueError, TypeError):
            continue
    return None


def report_id(serial: str, campaign: str, prefix: str = ACCEPTANCE[0]) -> str:
    """A unique, CSS-safe id: the kind of report, the unit and its campaign (one record directory per campaign)."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", f"{prefix}-{serial}-{campaign}")


def measured(value: float, u: float, unit: str = "") -> str:
    """"value ± u unit" with u to two significant digits and the value to the same decimal place (GUM 7.2.6),
    never a negative zero: -0.0004′ ± 0.0001′ reads "-0.00040′ ± 0.00010′", not "-0.00′ ± 0.00′"."""
    if not math.isfinite(u) or u <= 0.0:
        decimals = 4
    else:
        decimals = max(0, 1 - math.floor(math.log10(u)))
    text_value = f"{value:.{decimals}f}"
    if float(text_value) == 0.0:
        text_value = text_value.lstrip("-")
    return f"{text_value}{unit} ± {u:.{decimals}f}{unit}"


def _environment(sections: list[Section] = SECTIONS) -> jinja2.Environment:
    """The report's templates, and those of the plug-in sections a procedure brings (``Section.html``)."""
    plugins = {s.template: s.html for s in sections if s.html is not None}
    environment = jinja2.Environment(
        loader=jinja2.ChoiceLoader([jinja2.DictLoader(plugins), jinja2.PackageLoader("bench.reports", "templates")]),
        autoescape=True, undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
    )
    environment.filters["degrees"] = math.degrees
    environment.filters["measured"] = measured
    return environment
