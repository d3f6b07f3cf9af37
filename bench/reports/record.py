"""Reading a campaign record directory: the results, the snapshot, and digests of the raw records.

The report is regenerated from the record alone, so everything it states comes from here.
``results.json`` is validated strictly (a wrong key is a :class:`ConfigError` naming the file and
key): the campaign's identity and verdict, its measurements, and the sections a procedure wrote
(the acceptance sections here, any other with its section plug-in); ``snapshot.json`` (written by
:mod:`bench.records`) is descriptive, so an absent field reads as "not recorded". From the snapshot the report reads ``unit.{model,serial_number,firmware,
calibration_version}``, ``procedure_doc``, ``parameters``, ``station_file`` and ``station_text``
(the station file itself, parsed by the station loader: the station's name, its reference's
uncertainty and certificate), ``software.{version,commit}`` and ``started``; and, where a lab adds them,
``lab.{name,location}`` and ``authorised_by``.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import json
import math
import tempfile
import tomllib
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from bench.checked_toml import ConfigError, Table
from bench.engine.events import FAIL, INFO, PASS
from bench.records.record import EVENTS, is_report_revision, read_json
from bench.reports import metrology
from bench.station import load_station

NOT_RECORDED = "not recorded"
VERDICTS = (PASS, FAIL)


def load_results(path: Path, sections: list | None = None) -> dict[str, Any]:
    """``results.json`` checked against the campaign schema (degrees); absent sections stay absent;
    ``sections``: the plug-ins (:class:`bench.reports.section.Section`) that read the others (default the
    built-in ones)."""
    if sections is None:
        from bench.reports.sections import SECTIONS as sections  # they import this module's helpers
    root = Table(read_json(path), path)
    results: dict[str, Any] = {
        "procedure": root.str("procedure"),
        "unit_serial": root.str("unit_serial"),
        "latitude_deg": root.float("latitude_deg", minimum=-90.0, maximum=90.0),
        "verdict": root.str("verdict", choices=VERDICTS),
        "measurements": _measurements(root),
        "reference_uncertainty_deg": root.float("reference_uncertainty_deg", minimum=0.0)
        if root.data.get("reference_uncertainty_deg") is not None else None,
        "deviations": root.strings("deviations", []),
        "started": root.str("started", ""),
        "finished": root.str("finished", ""),
    }
    if root.has("static_characteristic"):
        results["static_characteristic"] = _static(root.table("static_characteristic"))
    if root.has("run_to_run"):
        results["run_to_run"] = _run_to_run(root.table("run_to_run"))
    for section in sections:
        if root.has(section.key):
            results[section.key] = section.load(root.table(section.key))
    return results


def _measurements(root: Table) -> list[dict[str, Any]]:
    """The measurements, each checked: name, value and unit, its limits, and a verdict they agree with."""
    given = root.data.get("measurements", [])
    if not isinstance(given, list):
        raise root.error("measurements", "a list of measurements", given)
    rows = []
    for i, item in enumerate(given):
        if not isinstance(item, dict):
            raise root.error(f"measurements[{i}]", "an object", item)
        m = Table(item, root.source, root.key_path(f"measurements[{i}]"))
        row = {"name": m.str("name"), "value": m.float("value"), "unit": m.str("unit", ""),
               "verdict": m.str("verdict", choices=(*VERDICTS, INFO)), "step": item.get("step"),
               "rule": m.str("rule", ""), "section": item.get("section"), "figure": item.get("figure")}
        for key in ("low", "high", "uncertainty", "acceptance_low", "acceptance_high", "risk", "expanded_uncertainty"):
            row[key] = m.float(key) if item.get(key) is not None else None
        for key in ("risk_kind", "statement", "distribution"):
            row[key] = m.str(key) if item.get(key) is not None else None
        row["interval"] = [float(x) for x in m.vector("interval", 2)] if item.get("interval") is not None else None
        rows.append(row)
    return rows


def _static(table: Table) -> dict[str, Any]:
    positions = table.data.get("positions")
    if not isinstance(positions, list) or not positions:
        raise table.error("positions", "a non-empty list of positions", positions)
    keys = ("outer_deg", "middle_deg", "inner_deg", "heading_error_deg", "pitch_error_deg", "roll_error_deg")
    rows = []
    for i, position in enumerate(positions):
        if not isinstance(position, dict):
            raise table.error(f"positions[{i}]", "an object", position)
        row = Table(position, table.source, table.key_path(f"positions[{i}]"))
        rows.append({key: row.float(key) for key in keys})
        passes = position.get("heading_passes_deg")
        rows[-1]["heading_passes_deg"] = [float(x) for x in row.vector("heading_passes_deg", len(passes))] \
            if isinstance(passes, list) else None
    return {
        "max_abs_heading_error_deg": table.float("max_abs_heading_error_deg", minimum=0.0),
        "limit_deg": table.float("limit_deg", minimum=0.0, exclusive_minimum=True),
        "verdict": table.str("verdict", choices=VERDICTS),
        "positions": rows,
        "budget": metrology.load_budget(table),
        "method_deviations": table.strings("method_deviations", []),
    }


def _run_to_run(table: Table) -> dict[str, Any]:
    headings = table.data.get("headings_deg")
    if not isinstance(headings, list) or not headings:
        raise table.error("headings_deg", "a non-empty list of headings", headings)
    return {
        "n_runs": table.int("n_runs", minimum=2),
        "sigma_heading_deg": table.float("sigma_heading_deg", minimum=0.0),
        "spread_heading_deg": table.float("spread_heading_deg", minimum=0.0),
        "sigma_ci95_deg": [float(x) for x in table.vector("sigma_ci95_deg", 2, minimum=0.0)],
        "limit_sigma_deg": table.float("limit_sigma_deg", minimum=0.0, exclusive_minimum=True),
        "limit_spread_deg": table.float("limit_spread_deg", minimum=0.0, exclusive_minimum=True),
        "verdict": table.str("verdict", choices=VERDICTS),
        "headings_deg": [float(x) for x in table.vector("headings_deg", len(headings))],
        "budget": metrology.load_budget(table),
        "spread_budget": metrology.load_budget(table, "spread_budget"),
        "method_deviations": table.strings("method_deviations", []),
    }


def load_snapshot(path: Path) -> dict[str, Any]:
    """``snapshot.json`` with its station file parsed by the station loader into ``station`` (a
    :class:`~bench.station.Station`, None when no station was recorded) and the station's own
    description (which the station model does not keep) into ``station_description``."""
    snapshot = read_json(path)
    text = snapshot.get("station_text")
    snapshot["station"], snapshot["station_description"] = None, ""
    if not text:
        return snapshot
    if not isinstance(text, str):
        raise ConfigError(path, "station_text", "the station file's text", type(text).__name__)
    name = Path(str(snapshot.get("station_file") or "station.toml")).name
    with tempfile.TemporaryDirectory() as folder:
        copy = Path(folder) / name
        copy.write_text(text, encoding="utf-8")
        try:
            snapshot["station"] = load_station(copy)
        except ConfigError as exc:
            raise ConfigError(path, "station_text", f"a station file the bench reads ({exc})") from None
    description = tomllib.loads(text).get("station", {}).get("description", "")
    snapshot["station_description"] = description if isinstance(description, str) else ""
    return snapshot


def event_log(record_dir: Path) -> tuple[str | None, list[str]]:
    """From ``events.jsonl``: when the campaign ended (UTC) and the steps repeated or left unfinished.

    A step started twice was measured again after an interruption; one started and never finished
    was aborted. Both are deviations from the method that the report must state. A torn line is
    skipped: the log is best-effort, results.json is the record of the results.
    """
    path = record_dir / EVENTS
    if not path.is_file():
        return None, []
    started: Counter[str] = Counter()
    finished: Counter[str] = Counter()
    ended = None
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            event = json.loads(line)
        except json.JSONDecodeError:
            continue
        kind = event.get("type")
        if kind == "StepStarted":
            started[event.get("name")] += 1
        elif kind == "StepFinished":
            finished[event.get("name")] += 1
        elif kind == "StateChanged" and event.get("state") in ("finished", "failed") and "wall_time" in event:
            ended = utc_text(dt.datetime.fromtimestamp(event["wall_time"], dt.UTC))
    deviations = [f"step \"{name}\" started {count} times (repeated after an interruption)"
                  for name, count in started.items() if count > 1]
    deviations += [f"step \"{name}\" was aborted" for name in started if finished[name] == 0]
    return ended, deviations


def utc_text(moment: dt.datetime | str) -> str:
    """A moment as "YYYY-MM-DD HH:MM:SS UTC", from a datetime, a campaign id or ISO 8601 text."""
    if isinstance(moment, str):
        try:
            moment = dt.datetime.strptime(moment, "%Y%m%dT%H%M%SZ")
        except ValueError:
            try:
                moment = dt.datetime.fromisoformat(moment)
            except ValueError:
                return moment  # "not recorded", or a form a person wrote: shown as given
    if moment.tzinfo is None:
        moment = moment.replace(tzinfo=dt.UTC)
    return moment.astimezone(dt.UTC).strftime("%Y-%m-%d %H:%M:%S UTC")


def lookup(data: dict[str, Any], dotted: str, default: Any = NOT_RECORDED) -> Any:
    """``data["a"]["b"]`` for ``"a.b"``, or ``default`` when any level is missing or empty."""
    value: Any = data
    for part in dotted.split("."):
        if not isinstance(value, dict) or value.get(part) in (None, ""):
            return default
        value = value[part]
    return value


def reference_uncertainty_deg(results: dict[str, Any], snapshot: dict[str, Any]) -> float | None:
    """Expanded uncertainty U (k = 2) of the reference heading, degrees, or None if nowhere stated.

    An explicit figure in the results wins; then the largest over the positions of what the static budget's
    reference components give (every input with its sensitivity there: table angles' resolution included);
    otherwise twice the station's standard uncertainty of its north alignment, as the station loader converted
    it from the certificate's statement.
    """
    if results["reference_uncertainty_deg"] is not None:
        return results["reference_uncertainty_deg"]
    budget = (results.get("static_characteristic") or {}).get("budget") or {}
    components = budget.get("reference_components") or []
    if components:  # what the static budget used: the largest over the positions, every component with its geometry
        u = np.sqrt(sum((c["u"] * np.asarray(c["sensitivities"], dtype=float)) ** 2 for c in components))
        return 2.0 * float(np.max(u))
    station = snapshot.get("station")
    if station is None or station.installation.u_azimuth <= 0.0:
        return None
    return 2.0 * math.degrees(station.installation.u_azimuth)


def digests(record_dir: Path) -> list[tuple[str, str]]:
    """(relative path, SHA-256) of every file in the record but the report itself, sorted."""
    rows = []
    for path in sorted(record_dir.rglob("*")):
        relative = path.relative_to(record_dir).as_posix()
        if path.is_file() and not is_report_revision(relative):
            rows.append((relative, _sha256(path)))
    return rows


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()
