"""History rows as CSV (one column per key figure) or JSON, for a spreadsheet or another tool."""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Sequence
from dataclasses import asdict

from bench.history.entry import Entry
from bench.records.text import csv_cell

COLUMNS = ("started", "ended", "station", "unit_serial", "unit_model", "procedure", "verdict", "host", "record_path")


def to_json(entries: Sequence[Entry]) -> str:
    return json.dumps([asdict(e) for e in entries], indent=2)


def to_csv(entries: Sequence[Entry]) -> str:
    """One row per campaign; a text cell a spreadsheet would run as a formula is quoted (OWASP CSV injection)."""
    figures = sorted({k for e in entries for k in e.key_figures})
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow([*COLUMNS, *figures])
    for e in entries:
        writer.writerow([csv_cell(getattr(e, c)) for c in COLUMNS] + [e.key_figures.get(f, "") for f in figures])
    return out.getvalue()
