"""Rows a database could not take: one small durable file a row, written later by the next write that gets
through (or ``bench history --flush``). The record itself is the last resort: ``--rebuild`` reads it."""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict
from pathlib import Path

from bench.history.entry import Entry

BEGIN, FINISH = "begin", "finish"


class Queue:
    """Pending rows for one database (``database``: how it is named, without password) in ``directory``."""

    def __init__(self, directory: Path, database: str) -> None:
        self.directory = directory
        self.database = database

    def put(self, entry: Entry, kind: str) -> Path:
        """Durable before it returns; a later row of the same campaign replaces an earlier one."""
        self.directory.mkdir(parents=True, exist_ok=True)
        path = self._path(entry)
        temporary = path.with_suffix(".tmp")
        with temporary.open("w") as handle:
            json.dump({"database": self.database, "kind": kind, "entry": asdict(entry)}, handle, sort_keys=True)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
        return path

    def pending(self) -> list[tuple[str, Entry]]:
        """(kind, entry) of every row queued for this database, oldest first; unreadable files are left alone."""
        try:
            paths = sorted(self.directory.glob("*.json"), key=lambda p: p.stat().st_mtime)
        except OSError:  # no queue yet, or one that cannot be read: nothing to deliver from it
            return []
        rows = []
        for path in paths:
            try:
                data = json.loads(path.read_text())
                if data["database"] == self.database:
                    rows.append((data["kind"], Entry(**data["entry"])))
            except (OSError, ValueError, KeyError, TypeError):
                continue
        return rows

    def remove(self, entry: Entry) -> None:
        self._path(entry).unlink(missing_ok=True)

    def _path(self, entry: Entry) -> Path:
        key = hashlib.sha256(f"{self.database}\n{entry.host}\n{entry.record_path}".encode()).hexdigest()[:20]
        return self.directory / f"{key}.json"
