"""The history of campaigns: one SQLite table under reports/, one row per campaign that ended."""

from __future__ import annotations

import json
import sqlite3
from dataclasses import dataclass
from pathlib import Path
from typing import Any

SCHEMA = """CREATE TABLE IF NOT EXISTS campaigns (
    record_path TEXT PRIMARY KEY,
    unit_serial TEXT NOT NULL,
    procedure TEXT NOT NULL,
    started TEXT NOT NULL,
    ended TEXT NOT NULL,
    verdict TEXT NOT NULL,
    key_figures TEXT NOT NULL
)"""


@dataclass(frozen=True)
class Entry:
    record_path: str
    unit_serial: str
    procedure: str
    started: str
    ended: str
    verdict: str
    """PASS, FAIL or UNFINISHED."""
    key_figures: dict[str, Any]


def key_figures(results: dict[str, Any] | None) -> dict[str, Any]:
    """The numbers a history row shows: each section's headline figures against their limits."""
    if not results:
        return {}
    figures: dict[str, Any] = {}
    if "static_characteristic" in results:
        figures["max_abs_heading_error_deg"] = results["static_characteristic"]["max_abs_heading_error_deg"]
    if "run_to_run" in results:
        figures["sigma_heading_deg"] = results["run_to_run"]["sigma_heading_deg"]
        figures["spread_heading_deg"] = results["run_to_run"]["spread_heading_deg"]
    if "calibration" in results:
        calibration = results["calibration"]
        figures["max_abs_gyro_bias_dph"] = max(map(abs, calibration["gyro_bias_dph"]))
        figures["max_abs_accel_bias_ug"] = max(map(abs, calibration["accel_bias_ug"]))
    if "table" in results:
        figures["table_azimuth_offset_deg"] = results["table"]["azimuth_offset_deg"]
    if "noise" in results:
        figures["max_gyro_arw_deg_rth"] = max(results["noise"]["gyro_arw_deg_rth"])
        figures["max_gyro_bias_instability_dph"] = max(results["noise"]["gyro_bias_instability_dph"])
    return figures


class History:
    def __init__(self, path: Path) -> None:
        self.path = path
        path.parent.mkdir(parents=True, exist_ok=True)
        with self._connect() as db:
            db.execute(SCHEMA)

    def add(self, entry: Entry) -> None:
        """Record (or, for a resumed campaign, update) one campaign."""
        with self._connect() as db:
            db.execute("INSERT OR REPLACE INTO campaigns VALUES (?, ?, ?, ?, ?, ?, ?)",
                       (entry.record_path, entry.unit_serial, entry.procedure, entry.started, entry.ended,
                        entry.verdict, json.dumps(entry.key_figures, sort_keys=True)))

    def entries(self) -> list[Entry]:
        with self._connect() as db:
            rows = db.execute("SELECT * FROM campaigns ORDER BY started, record_path").fetchall()
        return [Entry(*row[:6], json.loads(row[6])) for row in rows]

    def _connect(self) -> sqlite3.Connection:
        return sqlite3.connect(self.path, timeout=10.0)
