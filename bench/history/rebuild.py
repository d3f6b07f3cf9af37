"""History rows from record directories alone: nothing a database missed is lost while the records exist."""

from __future__ import annotations

import datetime as dt
from collections.abc import Iterable
from pathlib import Path

from bench.history.entry import TIME_FORMAT, Entry, entry_from_record
from bench.records.record import EVENTS, SNAPSHOT, SUMMARY as RESULTS_SUMMARY, read_json


def records_under(directories: Iterable[Path]) -> list[Path]:
    """Every record directory (one holding a snapshot) among ``directories`` and below them, sorted."""
    found: set[Path] = set()
    for directory in map(Path, directories):
        if (directory / SNAPSHOT).is_file():
            found.add(directory)
        found.update(p.parent for p in directory.rglob(SNAPSHOT) if "/.incoming/" not in p.as_posix())
    return sorted(found)


def entry_on_disk(directory: Path) -> Entry:
    """The row the runner would have written: the verdict and figures of results.json once the campaign finished,
    UNFINISHED (ended when its events stopped) otherwise. Raises ConfigError naming a damaged file."""
    summary = directory / RESULTS_SUMMARY
    if summary.is_file():
        return entry_from_record(directory, read_json(summary), ended=_mtime_id(summary))
    events = directory / EVENTS
    return entry_from_record(directory, None, ended=_mtime_id(events) if events.is_file() else "")


def _mtime_id(path: Path) -> str:
    return dt.datetime.fromtimestamp(path.stat().st_mtime, dt.timezone.utc).strftime(TIME_FORMAT)
