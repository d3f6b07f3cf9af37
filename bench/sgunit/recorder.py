"""Raw-byte recorder and replay: what came over the line, exactly, with when it came.

File format (little-endian), documented in docs/sg-protocol.md section "Recording":
an 8-byte magic ``SGRAW1\\r\\n``, then records of ``int64`` receive time (ns since
the Unix epoch), ``uint8`` direction (0 from the unit, 1 to the unit), ``uint32``
length and that many bytes. Each record is flushed as it is written, so a crash or a
vanished port leaves every byte received up to that moment readable.
"""

from __future__ import annotations

import struct
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO, NamedTuple

from bench.config import ConfigError
from bench.sgunit.messages import Message
from bench.sgunit.parser import FrameParser, ParserStats

MAGIC = b"SGRAW1\r\n"
_RECORD = struct.Struct("<qBI")
FROM_UNIT = 0
TO_UNIT = 1


class Record(NamedTuple):
    time_ns: int
    direction: int
    data: bytes


class Recorder:
    """Appends chunks to a recording; safe to call from the reader and the command thread."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._file: BinaryIO = self.path.open("wb")
        self._file.write(MAGIC)
        self._file.flush()
        self._lock = threading.Lock()

    def write(self, data: bytes, direction: int = FROM_UNIT, time_ns: int | None = None) -> None:
        stamp = time.time_ns() if time_ns is None else time_ns
        with self._lock:
            if self._file.closed:
                return
            self._file.write(_RECORD.pack(stamp, direction, len(data)) + data)
            self._file.flush()

    def close(self) -> None:
        with self._lock:
            self._file.close()


def read_records(path: str | Path) -> Iterator[Record]:
    """Every complete record; a record cut short by a crash ends the iteration quietly."""
    with Path(path).open("rb") as handle:
        if handle.read(len(MAGIC)) != MAGIC:
            raise ConfigError(path, "", "an SG raw recording (starting with SGRAW1)")
        while True:
            head = handle.read(_RECORD.size)
            if len(head) < _RECORD.size:
                return
            stamp, direction, length = _RECORD.unpack(head)
            data = handle.read(length)
            if len(data) < length:
                return
            yield Record(stamp, direction, data)


def received_bytes(path: str | Path) -> bytes:
    """All bytes that came from the unit, in order."""
    return b"".join(r.data for r in read_records(path) if r.direction == FROM_UNIT)


def replay(path: str | Path) -> tuple[list[Message], ParserStats]:
    """Run a recording's received chunks through a fresh parser, chunk by chunk as they came."""
    parser = FrameParser()
    messages: list[Message] = []
    for record in read_records(path):
        if record.direction == FROM_UNIT:
            messages.extend(parser.feed(record.data))
    return messages, parser.stats
