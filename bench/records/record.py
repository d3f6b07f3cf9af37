"""A campaign's record directory, and the one definition of its file layout.

``reports/<unit serial>/<campaign id>/`` holds ``snapshot.json`` (what the campaign ran with),
``results.jsonl`` (one line per finished step with the measurements taken in it, flushed and
fsynced before the campaign goes on), ``events.jsonl`` (the engine's event stream), the raw
serial bytes, the CAN log, and at the end ``results.json`` (a view of the results and the
measurements) and the report. A campaign killed at any moment loses at most the step it was
taking: ``Record.open`` on the same directory lists what is finished, and the engine skips it.

``results.jsonl`` is only ever appended to: a torn last line (a write a crash interrupted) is
left in place and skipped, a missing final newline is repaired by appending one, a key recorded
twice keeps its first value; each is listed in :attr:`Record.problems`. Every append is one whole line or
nothing (a write the disk cuts short is truncated back and raised as :class:`~bench.records.space.DiskFull`),
and the event and fault logs' torn tails are named too. ``manifest.json`` (:mod:`bench.records.manifest`)
holds every file's digest, brought up to date at each fsynced step and when the campaign ends. A campaign holds the
record's lock (:mod:`bench.records.lock`, on LOCK) from before the station opens to its end, so a
second run or resume on it is refused. A damaged record is a :class:`RecordError` naming the file.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import enum
import json
import os
import re
import subprocess
import threading
from pathlib import Path
from typing import Any

from bench import __version__
from bench.checked_toml import ConfigError
from bench.engine.events import Event, StepFinished, StepStarted
from bench.records.manifest import Manifest
from bench.records.space import DiskFull, LowWater, free_bytes, is_disk_full

RESULTS = "results.jsonl"
"""The append-only log of finished steps (the record of the results)."""
SUMMARY = "results.json"
"""The campaign's results at its end: a view of RESULTS and the measurements."""
SNAPSHOT = "snapshot.json"
EVENTS = "events.jsonl"
FAULTS = "faults.jsonl"
SERIAL_LOG = "unit.sgraw"
CAN_LOG = "can.asc"
APPEND_ONLY = (RESULTS, EVENTS, FAULTS)
"""The record's own logs: appended a whole line at a time, never rewritten."""
LOCK = ".lock"
"""Held (flock) by the campaign running on the record; holds its pid."""
REPORT_HTML, REPORT_PDF = "report.html", "report.pdf"
REPORTS = (REPORT_HTML, REPORT_PDF)
APPROVALS = "approvals.jsonl"
"""Append-only: one line per approval (who, role, when, the digest of the revision approved)."""
NOT_DIGESTED = (LOCK, *REPORTS, APPROVALS)
"""Files of a record that its report does not digest (the report and its revisions, approvals, the lock)."""


def report_revision(number: int) -> tuple[str, str]:
    """The (HTML, PDF) file names of revision ``number`` of the report (1: report.html, then report-r2.html, …)."""
    return REPORTS if number == 1 else (f"report-r{number}.html", f"report-r{number}.pdf")


def is_report_revision(name: str) -> bool:
    return name in NOT_DIGESTED or re.fullmatch(r"report-r[0-9]+\.(html|pdf)", name) is not None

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


class RecordError(ConfigError):
    """A record on disk that cannot be used as it is: held by another campaign, or damaged."""


def read_json(path: Path) -> dict[str, Any]:
    """The JSON object in ``path``; missing, empty, truncated or garbage is a RecordError naming the file."""
    try:
        data = json.loads(path.read_bytes().decode("utf-8"))
    except FileNotFoundError:
        raise RecordError(path, "", "an existing JSON file") from None
    except UnicodeDecodeError:
        raise RecordError(path, "", "UTF-8 JSON text (the file holds other bytes: damaged?)") from None
    except json.JSONDecodeError as exc:
        raise RecordError(path, "", f"a complete JSON object ({exc.msg} at line {exc.lineno}: "
                                    "truncated or damaged?)") from None
    except OSError as exc:
        raise RecordError(path, "", f"a readable file ({exc.strerror})") from None
    if not isinstance(data, dict):
        raise RecordError(path, "", "a JSON object", type(data).__name__)
    return data


class Record:
    """One campaign's directory; ``finished`` holds the steps already recorded, by key."""

    def __init__(self, directory: Path) -> None:
        self.directory = directory
        self.finished: dict[str, dict[str, Any]] = {}
        self.problems: list[str] = []
        """What opening the results log found and skipped (torn lines, duplicated keys)."""
        self._snapshot: dict[str, Any] | None = None
        self._unterminated: set[str] = set()
        """The logs whose last line has no newline (torn, or cut): the next append starts a new line."""
        self._appending = threading.Lock()
        self.manifest = Manifest(directory)
        self.damage: list[str] = []
        """What :meth:`open` found changed against the manifest (files missing, cut or changed)."""
        self.space = LowWater(directory)
        self.disk_full: DiskFull | None = None
        """A write the disk refused (latched: the next :meth:`check_space` raises it)."""

    @classmethod
    def create(cls, directory: Path, snapshot: dict[str, Any]) -> Record:
        if (directory / RESULTS).exists():
            raise ConfigError(directory, "", "a new record directory (this one holds a campaign: use --resume)")
        directory.mkdir(parents=True, exist_ok=True)
        record = cls(directory)
        record._write_json(SNAPSHOT, snapshot)
        (directory / RESULTS).touch()
        record._snapshot = snapshot
        record.manifest.update()
        return record

    @classmethod
    def open(cls, directory: Path) -> Record:
        """An existing record, to resume or to report: its snapshot checked, its finished steps read back."""
        directory = Path(directory)
        if not (directory / SNAPSHOT).is_file() or not (directory / RESULTS).is_file():
            raise ConfigError(directory, "", f"a campaign record ({SNAPSHOT} and {RESULTS})")
        record = cls(directory)
        record.manifest = Manifest.load(directory)
        record.damage = record.manifest.verify()
        record._snapshot = read_json(directory / SNAPSHOT)
        record._read_results()
        record._find_torn_tails()
        return record

    @property
    def snapshot(self) -> dict[str, Any]:
        if self._snapshot is None:
            self._snapshot = read_json(self.directory / SNAPSHOT)
        return self._snapshot

    def add(self, key: str, result: dict[str, Any]) -> None:
        """Append one finished step; durable before this returns."""
        if key in self.finished:
            raise ValueError(f"{key!r} is recorded already: nothing is measured twice")
        entry = {"key": key, **result}
        self._append(RESULTS, entry)
        self.finished[key] = entry
        self._commit()

    def log_event(self, event: Event) -> None:
        """An engine subscriber: every event as one line of events.jsonl. A full disk is latched for the
        campaign's next :meth:`check_space`, never raised into the publisher's thread."""
        try:
            self._append(EVENTS, {"type": type(event).__name__, **_plain(dataclasses.asdict(event))},
                         durable=isinstance(event, (StepStarted, StepFinished)))
        except DiskFull as full:
            self.disk_full = self.disk_full or full

    def log_fault(self, fault: dict[str, Any]) -> None:
        """The fault that ended one attempt (source, cause, times), appended to faults.jsonl (on a full disk the
        cause is still the campaign's outcome: the disk is latched, not raised over it)."""
        try:
            self._append(FAULTS, fault)
        except DiskFull as full:
            self.disk_full = self.disk_full or full
        self._commit()

    def seal(self) -> None:
        """The manifest brought up to the record as its campaign leaves it (once the station has closed)."""
        self._commit()

    def check_space(self) -> None:
        """Raise DiskFull if a write was refused for space or the free space is below the low-water mark."""
        if self.disk_full is not None:
            raise self.disk_full
        self.space.check()

    def write_json(self, name: str, data: dict[str, Any]) -> None:
        self._write_json(name, data)
        self._commit()

    def write_text(self, name: str, text: str) -> None:
        """A derived file beside the results (e.g. a station file with a measured installation)."""
        self._replace(name, text)

    def _read_results(self) -> None:
        path = self.directory / RESULTS
        try:
            text = path.read_bytes().decode("utf-8", errors="replace")
        except OSError as exc:
            raise RecordError(path, "", f"a readable file ({exc.strerror})") from None
        unterminated = bool(text) and not text.endswith("\n")
        if unterminated:
            self._unterminated.add(RESULTS)
        lines = text.split("\n")
        if not unterminated:
            lines = lines[:-1]
        for number, line in enumerate(lines, 1):
            try:
                entry = json.loads(line)
                if not isinstance(entry, dict) or not isinstance(entry.get("key"), str):
                    raise ValueError(line)
            except ValueError:
                # a write a crash interrupted (the writer's lines all begin so); kept in place, measured again
                if number == len(lines) or line.startswith('{"'):
                    self.problems.append(f"{path.name} line {number}: a torn write, skipped")
                    continue
                raise RecordError(path, f"line {number}", "one JSON object with a \"key\" a line "
                                                          "(the file is damaged)", line[:60]) from None
            if entry["key"] in self.finished:
                self.problems.append(f"{path.name} line {number}: {entry['key']!r} recorded again, "
                                     "the first value kept")
                continue
            self.finished[entry["key"]] = entry

    def _find_torn_tails(self) -> None:
        """The event and fault logs' torn last lines (a crash or a full disk inside a write), named; kept."""
        for name in (EVENTS, FAULTS):
            path = self.directory / name
            if path.is_file() and path.stat().st_size:
                with path.open("rb") as handle:
                    handle.seek(-1, os.SEEK_END)
                    if handle.read(1) != b"\n":
                        self._unterminated.add(name)
                        self.problems.append(f"{name}: a torn last line (a write cut short), left in place")

    def _append(self, name: str, entry: dict[str, Any], durable: bool = True) -> None:
        """One whole line or nothing: a write the disk cuts short is taken back (the file truncated to where
        it was) and raised as DiskFull; never glued onto a torn or unterminated line."""
        line = (json.dumps(entry, sort_keys=True) + "\n").encode()
        with self._appending:
            if name in self._unterminated:
                line = b"\n" + line
            fd = os.open(self.directory / name, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
            try:
                end = os.fstat(fd).st_size
                try:
                    view = memoryview(line)
                    while view:
                        view = view[os.write(fd, view):]
                    if durable:
                        os.fsync(fd)
                except OSError as exc:
                    os.ftruncate(fd, end)
                    if is_disk_full(exc):
                        raise DiskFull(self.directory, free_bytes(self.directory),
                                       f"writing {name}: {exc.strerror}") from exc
                    raise
            finally:
                os.close(fd)
            self._unterminated.discard(name)

    def _commit(self) -> None:
        """The manifest brought up to what the record holds now (after each fsynced step)."""
        try:
            self.manifest.update()
        except OSError as exc:
            if not is_disk_full(exc):
                raise
            self.disk_full = self.disk_full or DiskFull(self.directory, free_bytes(self.directory),
                                                        f"writing the manifest: {exc.strerror}")

    def _write_json(self, name: str, data: dict[str, Any]) -> None:
        self._replace(name, json.dumps(data, indent=2, sort_keys=True))  # never a half-written file

    def _replace(self, name: str, text: str) -> None:
        temporary = self.directory / (name + ".tmp")
        try:
            temporary.write_text(text)
        except OSError:
            temporary.unlink(missing_ok=True)  # a full disk leaves no half-written copy beside the record
            raise
        os.replace(temporary, self.directory / name)


def _plain(value: Any) -> Any:
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value
