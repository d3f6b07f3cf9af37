"""A record that knows itself: ``manifest.json`` holds each file's size and SHA-256, updated at every fsynced step.

A resume and ``bench report`` compare the record with it and name each file that is missing, cut (shorter than
recorded) or changed (its recorded bytes differ). The append-only files (the results, events and faults logs,
the raw serial and CAN logs) only grow: each is covered by the digest of its first ``size`` bytes, extended at
each step from a running hash by the bytes that step added, so the cost of a step is the bytes it wrote, not the
record's size. The files the campaign replaces whole (the snapshot, the results view) are hashed whole.

What a check found is kept in the manifest's ``problems`` (a resume goes on after a lost events log, but the
record says so for ever after).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from pathlib import Path
from typing import Any

MANIFEST = "manifest.json"
WHOLE = ("snapshot.json", "results.json")
"""Replaced whole by the campaign: digested whole at each update."""
APPENDED = re.compile(r"(results|events|faults)\.jsonl|unit(-[0-9]+)?\.sgraw|can(-[0-9]+)?\.asc")
"""Only ever appended to: digested by prefix."""
CHUNK = 1 << 20


class Manifest:
    """The digests of one record directory's files, as last committed."""

    def __init__(self, directory: Path) -> None:
        self.directory = Path(directory)
        self.files: dict[str, dict[str, Any]] = {}
        self.problems: list[str] = []
        self.present = False
        """Whether the record has a manifest (records from before it have none: nothing to check)."""
        self._hashes: dict[str, tuple[int, Any]] = {}
        """name -> (bytes hashed, running sha256) of the append-only files."""

    @classmethod
    def load(cls, directory: Path) -> Manifest:
        manifest = cls(directory)
        try:
            data = json.loads((manifest.directory / MANIFEST).read_text())
        except (OSError, ValueError):
            return manifest  # none (an older record), or torn: the check below says so through the files
        manifest.present = True
        manifest.files = dict(data.get("files", {}))
        manifest.problems = list(data.get("problems", []))
        return manifest

    def verify(self) -> list[str]:
        """One line per file that is missing, cut or changed since the manifest was written."""
        found = []
        for name, entry in sorted(self.files.items()):
            path = self.directory / name
            if not path.is_file():
                found.append(f"{name}: missing (the record had {entry['size']} bytes of it)")
                continue
            size = path.stat().st_size
            if size < entry["size"] or (name in WHOLE and size != entry["size"]):
                found.append(f"{name}: cut to {size} bytes (the record had {entry['size']})")
                continue
            digest = self._prefix(name, entry["size"])
            if digest.hexdigest() != entry["sha256"]:
                found.append(f"{name}: changed (its first {entry['size']} bytes are not those recorded)")
                self._hashes.pop(name, None)
        return found

    def note(self, problems: list[str]) -> None:
        """Keep what a check found (it stays in the manifest after the files are covered again)."""
        self.problems += [p for p in problems if p not in self.problems]

    def update(self) -> None:
        """Cover every record file as it is now, and write the manifest durably (atomically replaced)."""
        for path in sorted(self.directory.iterdir()):
            name = path.name
            if not path.is_file() or not (name in WHOLE or APPENDED.fullmatch(name)):
                continue
            size = path.stat().st_size
            digest = self._whole(name) if name in WHOLE else self._prefix(name, size)
            self.files[name] = {"size": size, "sha256": digest.hexdigest()}
        self.present = True
        temporary = self.directory / (MANIFEST + ".tmp")
        with temporary.open("w") as handle:
            json.dump({"files": self.files, "problems": self.problems}, handle, indent=1, sort_keys=True)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, self.directory / MANIFEST)

    def _whole(self, name: str) -> Any:
        return hashlib.sha256((self.directory / name).read_bytes())

    def _prefix(self, name: str, size: int) -> Any:
        """The running digest of the first ``size`` bytes of ``name`` (extended from what was hashed before)."""
        done, digest = self._hashes.get(name, (0, None))
        if digest is None or done > size:
            done, digest = 0, hashlib.sha256()
        with (self.directory / name).open("rb") as handle:
            handle.seek(done)
            while done < size:
                chunk = handle.read(min(CHUNK, size - done))
                if not chunk:
                    break
                digest.update(chunk)
                done += len(chunk)
        self._hashes[name] = (done, digest)
        return digest.copy()
