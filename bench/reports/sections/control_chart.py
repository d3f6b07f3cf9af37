"""The report's control-chart section: the unit's key figures on this station over its campaigns, and the state
of the station's check standards ([control_chart] of the station file), from the history as it stood when this
campaign ended (the runner writes them into results.json: the report is redrawn
from the record alone), with limits from their baseline and the out-of-control alarm (docs/history.md)."""

from __future__ import annotations

from typing import Any

import matplotlib
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bench.checked_toml import Table
from bench.history.chart_plot import draw
from bench.history.control_chart import METHODS, from_json
from bench.reports.figures import STYLE, svg
from bench.reports.section import Section, register

POINT_KEYS = ("started", "record", "value", "statistic", "lower", "upper", "out", "reason")


def _number(table: Table, key: str, value: object, nullable: bool = False) -> float | None:
    if value is None and nullable:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise table.error(key, "a number or null (no limits yet)" if nullable else "a number", value)
    return float(value)


def _text(table: Table, key: str, value: object) -> str:
    if not isinstance(value, str):
        raise table.error(key, "a string", value)
    return value


def _point(table: Table, key: str, point: object) -> dict[str, Any]:
    if not isinstance(point, dict) or set(point) != set(POINT_KEYS):
        raise table.error(key, f"a point with the keys {', '.join(POINT_KEYS)}", point)
    if not isinstance(point["out"], bool):
        raise table.error(f"{key}.out", "true or false", point["out"])
    return {"started": _text(table, f"{key}.started", point["started"]),
            "record": _text(table, f"{key}.record", point["record"]),
            "value": _number(table, f"{key}.value", point["value"]),
            "statistic": _number(table, f"{key}.statistic", point["statistic"]),
            "lower": _number(table, f"{key}.lower", point["lower"], nullable=True),
            "upper": _number(table, f"{key}.upper", point["upper"], nullable=True),
            "out": point["out"], "reason": _text(table, f"{key}.reason", point["reason"])}


def _chart(table: Table, key: str, data: object) -> dict[str, Any]:
    if not isinstance(data, dict) or not isinstance(data.get("points"), list) or len(data["points"]) < 2:
        raise table.error(key, "a chart with at least two points", data)
    if data.get("method") not in METHODS:
        raise table.error(f"{key}.method", f"one of {', '.join(METHODS)}", data.get("method"))
    baseline = data.get("baseline")
    if isinstance(baseline, bool) or not isinstance(baseline, int) or baseline < 2:
        raise table.error(f"{key}.baseline", "an integer >= 2", baseline)
    return {"figure": _text(table, f"{key}.figure", data.get("figure")),
            "summary": _text(table, f"{key}.summary", data.get("summary")), "method": data["method"],
            "baseline": baseline, "center": _number(table, f"{key}.center", data.get("center"), nullable=True),
            "sigma": _number(table, f"{key}.sigma", data.get("sigma"), nullable=True),
            "points": [_point(table, f"{key}.points[{j}]", p) for j, p in enumerate(data["points"])]}


def _charts(table: Table, key: str, charts: object, *, at_least: int) -> list[dict[str, Any]]:
    if not isinstance(charts, list) or len(charts) < at_least:
        raise table.error(key, f"a list of at least {at_least} chart(s)", charts)
    return [_chart(table, f"{key}[{i}]", c) for i, c in enumerate(charts)]


def _standard(table: Table, key: str, data: object) -> dict[str, Any]:
    if not isinstance(data, dict) or set(data) != {"unit", "charts"}:
        raise table.error(key, "a check standard with the keys unit, charts", data)
    charts = _charts(table, f"{key}.charts", data["charts"], at_least=0)
    return {"unit": _text(table, f"{key}.unit", data["unit"]), "charts": charts,
            "alarm": any(c["points"][-1]["out"] for c in charts)}


def load(table: Table) -> dict[str, Any]:
    standards = table.data.get("check_standards", [])  # absent in the records of before [control_chart]
    if not isinstance(standards, list):
        raise table.error("check_standards", "a list of the station's check standards", standards)
    return {"station": table.str("station"), "unit": table.str("unit"),
            "method": table.str("method", choices=METHODS), "baseline": table.int("baseline", minimum=2),
            "alarm": table.bool("alarm"), "check_standard": table.bool("check_standard", False),
            "charts": _charts(table, "charts", table.data.get("charts"), at_least=0 if standards else 1),
            "check_standards": [_standard(table, f"check_standards[{i}]", s) for i, s in enumerate(standards)]}


def figures(section: dict[str, Any]) -> dict[str, str]:
    """One chart per key figure of the unit, and each check standard's charts that are out of control at their
    latest campaign, drawn as ``bench history --chart --plot`` draws them."""
    drawn = {}
    wanted = [(f"chart{i}", data, section["unit"]) for i, data in enumerate(section["charts"])]
    wanted += [(f"standard{k}-{i}", data, standard["unit"]) for k, standard in enumerate(section["check_standards"])
               for i, data in enumerate(standard["charts"]) if data["points"][-1]["out"]]
    for name, data, unit in wanted:
        chart = from_json(data, station=section["station"], unit=unit)
        with matplotlib.rc_context({**STYLE, "svg.hashsalt": f"control-chart-{name}"}):
            fig = Figure(figsize=(6.6, 2.6))
            FigureCanvasAgg(fig)
            draw(fig.add_subplot(1, 1, 1), chart)
            drawn[name] = svg(fig)
    return drawn


SECTION = register(Section("control_chart", "Control charts: this unit and the station's check standards", load, figures))
