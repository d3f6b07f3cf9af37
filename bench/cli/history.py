"""``bench history``: the campaigns run on this bench, with their verdicts and key figures."""

from __future__ import annotations

import argparse
import datetime as dt
import json
import sqlite3
from dataclasses import asdict
from pathlib import Path

from bench.campaign.runner import HISTORY
from bench.config import ConfigError
from bench.records.history import Entry, History

# short names for the key figures of a history row (the database keeps the long ones)
SHORT_FIGURES = {"max_abs_heading_error_deg": "static max", "sigma_heading_deg": "σ", "spread_heading_deg": "spread",
                 "max_abs_gyro_bias_dph": "gyro bias", "max_abs_accel_bias_ug": "accel bias",
                 "table_azimuth_offset_deg": "table az", "max_gyro_arw_deg_rth": "ARW",
                 "max_gyro_bias_instability_dph": "bias inst."}
FIGURE_UNITS = {"deg": "°", "dph": "°/h", "ug": "µg", "deg_rth": "°/√h"}


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("history", help="list the campaigns from reports/history.sqlite")
    parser.add_argument("--json", action="store_true", help="one JSON list")
    parser.add_argument("--history", type=Path, default=HISTORY, help="campaign history database (SQLite)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    entries = read_history(args.history, must_exist=args.history != HISTORY)
    if args.json:
        print(json.dumps([asdict(e) for e in entries], indent=2))
        return 0
    for e in entries:
        print(f"{local_time(e.started)}  {e.unit_serial:<16} {e.procedure:<22} {e.verdict:<10} "
              f"{figures_text(e.key_figures):<48}  {e.record_path}")
    if not entries:
        print("no campaigns yet")
    return 0


def read_history(path: Path, *, must_exist: bool = True) -> list[Entry]:
    """The entries of a history database; a missing (misspelt) or non-database file is a ConfigError,
    never a new empty database (``bench run`` creates it)."""
    if not path.exists():
        if must_exist:
            raise ConfigError(path, "", "a campaign history database (no such file; `bench run` creates it)")
        return []
    try:
        with path.open("rb") as handle:
            if handle.read(16) != b"SQLite format 3\x00":
                raise sqlite3.DatabaseError("not an SQLite file")
        with sqlite3.connect(f"file:{path}?mode=ro", uri=True) as db:  # looked at, never changed
            tables = {row[0] for row in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        if "campaigns" not in tables:
            raise sqlite3.DatabaseError(f"no table campaigns (tables: {', '.join(sorted(tables)) or 'none'})")
        return History(path).entries()
    except (sqlite3.DatabaseError, ValueError, TypeError) as exc:
        raise ConfigError(path, "", "a campaign history database (SQLite, table campaigns)", str(exc)) from None


def local_time(stamp: str) -> str:
    """``20261215T152117Z`` (UTC, as records name themselves) as local time ``2026-12-15 16:21:17``."""
    try:
        utc = dt.datetime.strptime(stamp, "%Y%m%dT%H%M%SZ").replace(tzinfo=dt.timezone.utc)
    except ValueError:
        return stamp
    return utc.astimezone().strftime("%Y-%m-%d %H:%M:%S")


def figures_text(figures: dict) -> str:
    """Key figures short: ``static max 0.301°  σ 0.048°``."""
    parts = []
    for key, value in figures.items():
        name = SHORT_FIGURES.get(key, key)
        unit = next((u for suffix, u in sorted(FIGURE_UNITS.items(), key=lambda i: -len(i[0]))
                     if key.endswith("_" + suffix)), "")
        parts.append(f"{name} {value:.3g}{unit}" if isinstance(value, float) else f"{name} {value}")
    return "  ".join(parts)
