"""A campaign's record directory: snapshot, append-only results, raw logs, and resume.

``reports/<unit serial>/<campaign id>/`` holds ``snapshot.json`` (what the campaign ran with),
``results.jsonl`` (one line per finished position or run, flushed and fsynced before the
campaign goes on), ``events.jsonl`` (the engine's event stream), the raw serial bytes and the
CAN log. A campaign killed at any moment loses at most the position it was measuring:
``Record.open`` on the same directory lists what is finished, and the procedure skips it.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import enum
import json
import os
import subprocess
from pathlib import Path
from typing import Any

from bench import __version__
from bench.config import ConfigError
from bench.engine.events import Event, StepFinished, StepStarted

RESULTS = "results.jsonl"
SNAPSHOT = "snapshot.json"
EVENTS = "events.jsonl"
FAULTS = "faults.jsonl"
SERIAL_LOG = "unit.sgraw"
CAN_LOG = "can.asc"


def software_identity(repo: Path) -> dict[str, str]:
    """The bench's version and the git commit it runs from (``unknown`` outside a checkout)."""
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True, text=True,
                                timeout=5).stdout.strip() or "unknown"
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=repo,
                               capture_output=True, text=True, timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        commit, dirty = "unknown", ""
    return {"version": __version__, "commit": commit + ("+modified" if dirty else "")}


def campaign_id(now: dt.datetime | None = None) -> str:
    now = now or dt.datetime.now(dt.timezone.utc)
    return now.strftime("%Y%m%dT%H%M%SZ")


class Record:
    """One campaign's directory; ``finished`` holds the results already recorded, by key."""

    def __init__(self, directory: Path) -> None:
        self.directory = directory
        self.finished: dict[str, dict[str, Any]] = {}

    @classmethod
    def create(cls, directory: Path, snapshot: dict[str, Any]) -> Record:
        if (directory / RESULTS).exists():
            raise ConfigError(directory, "", "a new record directory (this one holds a campaign: use --resume)")
        directory.mkdir(parents=True, exist_ok=True)
        record = cls(directory)
        record._write_json(SNAPSHOT, snapshot)
        (directory / RESULTS).touch()
        return record

    @classmethod
    def open(cls, directory: Path) -> Record:
        """An existing record, to resume: its finished results are read back (a torn last line is dropped)."""
        if not (directory / SNAPSHOT).is_file() or not (directory / RESULTS).is_file():
            raise ConfigError(directory, "", f"a campaign record ({SNAPSHOT} and {RESULTS})")
        record = cls(directory)
        lines = (directory / RESULTS).read_text().splitlines()
        for number, line in enumerate(lines, 1):
            try:
                entry = json.loads(line)
            except json.JSONDecodeError:
                if number == len(lines):  # the write a crash interrupted: that position is measured again
                    break
                raise ConfigError(directory / RESULTS, f"line {number}", "one JSON object a line") from None
            record.finished[entry["key"]] = entry
        record._truncate_torn_tail(lines)
        return record

    @property
    def snapshot(self) -> dict[str, Any]:
        return json.loads((self.directory / SNAPSHOT).read_text())

    def path(self, name: str) -> Path:
        return self.directory / name

    def add(self, key: str, result: dict[str, Any]) -> None:
        """Append one finished position or run; durable before this returns."""
        if key in self.finished:
            raise ValueError(f"{key!r} is recorded already: nothing is measured twice")
        entry = {"key": key, **result}
        self._append(RESULTS, entry)
        self.finished[key] = entry

    def log_event(self, event: Event) -> None:
        """An engine subscriber: every event as one line of events.jsonl."""
        self._append(EVENTS, {"type": type(event).__name__, **_plain(dataclasses.asdict(event))},
                     durable=isinstance(event, (StepStarted, StepFinished)))

    def log_fault(self, fault: dict[str, Any]) -> None:
        """The fault that ended one attempt (source, cause, times), appended to faults.jsonl."""
        self._append(FAULTS, fault)

    def write_json(self, name: str, data: dict[str, Any]) -> None:
        self._write_json(name, data)

    def write_text(self, name: str, text: str) -> None:
        """A derived file beside the results (e.g. a station file with a measured installation)."""
        self._replace(name, text)

    def _append(self, name: str, entry: dict[str, Any], durable: bool = True) -> None:
        with (self.directory / name).open("a") as handle:
            handle.write(json.dumps(entry, sort_keys=True) + "\n")
            handle.flush()
            if durable:
                os.fsync(handle.fileno())

    def _write_json(self, name: str, data: dict[str, Any]) -> None:
        temporary = self.directory / (name + ".tmp")
        temporary.write_text(json.dumps(data, indent=2, sort_keys=True))
        os.replace(temporary, self.directory / name)  # never a half-written file under the real name

    def _truncate_torn_tail(self, lines: list[str]) -> None:
        """Rewrite results.jsonl without a torn last line, so the next append starts clean."""
        good = [json.dumps(entry, sort_keys=True) for entry in self.finished.values()]
        if len(good) != len(lines):
            self._replace(RESULTS, "".join(line + "\n" for line in good))

    def _replace(self, name: str, text: str) -> None:
        temporary = self.directory / (name + ".tmp")
        temporary.write_text(text)
        os.replace(temporary, self.directory / name)


def _plain(value: Any) -> Any:
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value
