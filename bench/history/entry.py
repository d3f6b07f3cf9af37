"""A history row, and how one is made from a campaign's record directory alone."""

from __future__ import annotations

import datetime as dt
import socket
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bench.checked_toml import ConfigError
from bench.outcome import CAMPAIGN_VERDICTS, Outcome
from bench.records.record import SNAPSHOT, read_json
from bench.records.summary import key_figures

UNFINISHED = Outcome.UNFINISHED
VERDICTS = CAMPAIGN_VERDICTS
TIME_FORMAT = "%Y%m%dT%H%M%SZ"
"""The campaign id's format (bench.records.record.campaign_id): UTC, to the second."""


@dataclass(frozen=True)
class Entry:
    record_path: str
    unit_serial: str
    procedure: str
    started: str
    """UTC, as a campaign id (YYYYmmddTHHMMSSZ)."""
    ended: str
    """UTC, as a campaign id; empty while a campaign runs."""
    verdict: str
    """PASS, FAIL or UNFINISHED."""
    key_figures: dict[str, Any]
    station: str = ""
    """The station file's [station] name."""
    unit_model: str = ""
    host: str = ""
    """The machine the record is on: with record_path, the record's location (and the row's key)."""


def entry_from_record(directory: Path, results: dict[str, Any] | None = None, *, ended: str = "") -> Entry:
    """The row of the campaign in ``directory``, from its snapshot (station, unit, procedure, start) and its
    results (verdict, key figures; None while it runs or once it ended unfinished)."""
    snapshot = read_json(directory / SNAPSHOT)
    try:
        unit = snapshot["unit"]
        return Entry(record_path=str(Path(directory).absolute()), unit_serial=str(unit["serial_number"]),
                     procedure=str(snapshot["procedure"]), started=str(snapshot["started"]), ended=ended,
                     verdict=str(results["verdict"]) if results else UNFINISHED,
                     key_figures=key_figures(results), station=_station_name(snapshot),
                     unit_model=str(unit.get("model", "")), host=socket.gethostname())
    except (KeyError, TypeError) as exc:
        raise ConfigError(directory / SNAPSHOT, str(exc).strip("'"),
                          "a campaign snapshot (procedure, started, unit.serial_number)") from None


def parse_time(text: str) -> dt.datetime:
    """A campaign id (or an ISO date or date-time, taken as UTC) as an aware UTC datetime."""
    try:
        moment = dt.datetime.strptime(text, TIME_FORMAT)
    except ValueError:
        moment = dt.datetime.fromisoformat(text)  # ValueError for anything else
    return moment.replace(tzinfo=dt.timezone.utc) if moment.tzinfo is None else moment.astimezone(dt.timezone.utc)


def format_time(moment: dt.datetime | None) -> str:
    if moment is None:
        return ""
    if moment.tzinfo is None:  # SQLite keeps no zone: every stored time is UTC
        moment = moment.replace(tzinfo=dt.timezone.utc)
    return moment.astimezone(dt.timezone.utc).strftime(TIME_FORMAT)


def _station_name(snapshot: dict[str, Any]) -> str:
    text = snapshot.get("station_text")
    if isinstance(text, str):
        try:
            name = tomllib.loads(text).get("station", {}).get("name")
        except tomllib.TOMLDecodeError:
            name = None
        if isinstance(name, str) and name:
            return name
    return Path(str(snapshot.get("station_file", ""))).stem
