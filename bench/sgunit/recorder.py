"""Raw-byte recorder and replay: what came over the line, exactly, with when it came.

Record format (little-endian), documented in docs/sg-protocol.md section "Recording":
an 8-byte magic ``SGRAW1\\r\\n``, then records of ``int64`` receive time (ns since
the Unix epoch), ``uint8`` direction (0 from the unit, 1 to the unit), ``uint32``
length and that many bytes.

The file is that stream compressed as gzip (RFC 1952, ``zcat unit.sgraw`` reads it). Each record
is sync-flushed (``Z_SYNC_FLUSH``) and written to the file as it comes, so a crash or a vanished
port leaves every byte received up to that moment readable, as before compression; the readers
stop quietly at a stream cut short (no gzip trailer). An acceptance campaign's 31 MB of raw serial
bytes become 17 MB: the sensors' noisy 64-bit increments barely compress, the frames around them do;
level 1 compresses within 2 % of level 6 at a third of the CPU time, and flushing each record costs
about 5 %. Uncompressed recordings (the format before compression) are still read.
"""

from __future__ import annotations

import contextlib
import os
import struct
import threading
import time
import zlib
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO, NamedTuple

from bench.checked_toml import ConfigError
from bench.disk import write_failure
from bench.sgunit.errors import UnitRecordingFailed
from bench.sgunit.messages import Message
from bench.sgunit.parser import FrameParser, ParserStats

MAGIC = b"SGRAW1\r\n"
GZIP_MAGIC = b"\x1f\x8b"
_RECORD = struct.Struct("<qBI")
FROM_UNIT = 0
TO_UNIT = 1
LEVEL = 1
_GZIP_WBITS = 31  # zlib: a gzip header and trailer
_CHUNK = 1 << 16


class RecordedChunk(NamedTuple):
    time_ns: int
    direction: int
    data: bytes


class Recorder:
    """Appends chunks to a gzip recording; safe to call from the reader and the command thread."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._file: BinaryIO = self.path.open("wb")
        self._zip = zlib.compressobj(LEVEL, zlib.DEFLATED, _GZIP_WBITS)
        self._lock = threading.Lock()
        self._failed = False
        self._append(MAGIC)

    def current_path(self) -> Path:
        """Where the open file is now: a campaign's record directory is renamed once the unit's serial is
        known, and the file follows the rename (Linux: through /proc; elsewhere the path it was opened at)."""
        with self._lock:
            if not self._file.closed:
                with contextlib.suppress(OSError):
                    return Path(os.readlink(f"/proc/self/fd/{self._file.fileno()}"))
        return self.path

    def write(self, data: bytes, direction: int = FROM_UNIT, time_ns: int | None = None) -> None:
        stamp = time.time_ns() if time_ns is None else time_ns
        with self._lock:
            if self._file.closed:
                return
            try:
                self._append(_RECORD.pack(stamp, direction, len(data)) + data)
            except OSError as exc:  # a full disk, not a lost port: named as such
                self._failed = True
                raise UnitRecordingFailed(f"the unit's raw recording failed: {write_failure(self.path, exc)}") from None

    def close(self) -> None:
        """The gzip trailer, then close; after a failed write (already the link's failure) only the close."""
        with self._lock:
            if self._file.closed:
                return
            try:
                if not self._failed:
                    self._file.write(self._zip.flush(zlib.Z_FINISH))
            finally:
                with contextlib.suppress(OSError) if self._failed else contextlib.nullcontext():
                    self._file.close()

    def _append(self, data: bytes) -> None:
        self._file.write(self._zip.compress(data) + self._zip.flush(zlib.Z_SYNC_FLUSH))
        self._file.flush()


def _stream(path: str | Path) -> Iterator[bytes]:
    """The recording's bytes, decompressed if it is gzip; a compressed stream cut short ends quietly."""
    with Path(path).open("rb") as handle:
        head = handle.read(2)
        if head != GZIP_MAGIC:
            yield head
            while chunk := handle.read(_CHUNK):
                yield chunk
            return
        unzip = zlib.decompressobj(_GZIP_WBITS)
        data = head
        while data:
            try:
                out = unzip.decompress(data)
            except zlib.error as exc:
                raise ConfigError(path, "", "an SG raw recording (gzip)", str(exc)) from None
            if out:
                yield out
            if unzip.eof:
                return
            data = handle.read(_CHUNK)


class _Reader:
    """Exact reads from a stream of chunks."""

    def __init__(self, chunks: Iterator[bytes]) -> None:
        self._chunks, self._buffer = chunks, bytearray()

    def read(self, size: int) -> bytes:
        while len(self._buffer) < size:
            chunk = next(self._chunks, None)
            if chunk is None:
                break
            self._buffer += chunk
        out = bytes(self._buffer[:size])
        del self._buffer[:size]
        return out


def read_records(path: str | Path) -> Iterator[RecordedChunk]:
    """Every complete record; a record cut short by a crash ends the iteration quietly."""
    reader = _Reader(_stream(path))
    if reader.read(len(MAGIC)) != MAGIC:
        raise ConfigError(path, "", "an SG raw recording (starting with SGRAW1, plain or gzip)")
    while True:
        head = reader.read(_RECORD.size)
        if len(head) < _RECORD.size:
            return
        stamp, direction, length = _RECORD.unpack(head)
        data = reader.read(length)
        if len(data) < length:
            return
        yield RecordedChunk(stamp, direction, data)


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
