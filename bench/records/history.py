"""The history of campaigns: one SQLite table under reports/, one row per campaign that ended."""

from __future__ import annotations

import json
import sqlite3
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bench.records.summary import key_figures  # noqa: F401 - a view of the measurements, kept there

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
