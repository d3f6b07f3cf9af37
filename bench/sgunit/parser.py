"""Streaming parser: bytes in any chunking -> checked messages, with link-quality counters.

A candidate frame is accepted only when its length is at most MAX_PAYLOAD and its
CRC-32 matches; anything else costs one byte and a search for the next sync. A valid
frame whose type is unknown (or whose length does not fit its type) is delivered as an
:class:`UnknownFrame`, so a receiver can NAK it. Because the search restarts one byte after a rejected start, a frame that
follows garbage or a truncated frame is never lost, only delayed by at most one
maximum frame length (MAX_FRAME bytes). NMEA 0183 lines in the same stream are
recognised and passed on.
"""

from __future__ import annotations

import re
import zlib
from dataclasses import dataclass

from bench.sgunit.codec import CRC_SIZE, HEADER_SIZE, MAX_PAYLOAD, SPECS, SYNC
from bench.sgunit.messages import Message, NmeaSentence, UnknownFrame

_SYNC0 = SYNC[0]
_SYNC1 = SYNC[1]
_DOLLAR = 0x24
_NMEA_BODY = re.compile(rb"\$[\x20-\x7e]{0,79}")
"""'$' and at most 79 printable characters: NMEA 0183's 82 minus '$' and CR LF."""
_NMEA_LINE = re.compile(rb"\$[A-Z][A-Z0-9]{4},[\x20-\x7e]*\*[0-9A-Fa-f]{2}")
"""A complete sentence: address field, data, checksum."""


@dataclass(slots=True)
class ParserStats:
    bytes_received: int = 0
    frames: int = 0
    nmea_sentences: int = 0
    unknown_frames: int = 0
    """CRC-valid frames of an unknown type or a length that does not fit their type."""
    crc_errors: int = 0
    resyncs: int = 0
    """Times alignment was lost: each run of discarded bytes counts once."""
    bytes_discarded: int = 0
    expired: int = 0
    """Incomplete frames or sentences given up because the line went idle (a header promising bytes
    that never came): each costs one byte, and the bytes after it are parsed again."""
    sequence_gaps: int = 0
    frames_lost: int = 0
    """Sum of the gaps in the 8-bit sequence counter (ambiguous beyond 255 in a row)."""


def nmea_checksum_ok(line: bytes) -> bool:
    """``line`` is '$' + address + data + '*' + two hex digits, and the XOR of the body matches."""
    if _NMEA_LINE.fullmatch(line) is None:
        return False
    star = len(line) - 3
    expected = int(line[star + 1:], 16)
    value = 0
    for byte in line[1:star]:
        value ^= byte
    return value == expected


class FrameParser:
    """Feed it chunks; it returns the complete, valid messages they finish."""

    def __init__(self) -> None:
        self.stats = ParserStats()
        self._tail = b""
        self._last_sequence: int | None = None
        self._in_garbage = False

    def reset_sequence(self) -> None:
        """Forget the last sequence number (after a reconnect the counter is not continuous)."""
        self._last_sequence = None

    def feed(self, data: bytes) -> list[Message]:
        return self._parse(data)[0]

    @property
    def pending(self) -> int:
        """Bytes held for a frame or sentence that has not completed yet."""
        return len(self._tail)

    def expire(self) -> list[Message]:
        """The line has gone idle with an incomplete candidate pending: it will never complete. Give up
        its first byte (as for a CRC error) and parse what follows it again; returns what that finds."""
        out: list[Message] = []
        while self._tail:
            tail, self._tail = self._tail, b""
            self.stats.expired += 1
            start = self._discard(tail, 0)
            out += self._parse(tail[start:])[0]
            self.stats.bytes_received -= len(tail) - start
        return out

    def feed_with_sequence(self, data: bytes) -> list[tuple[int | None, Message]]:
        """Like :meth:`feed`, each message with its frame's sequence number (None for NMEA)."""
        messages, sequences = self._parse(data)
        return list(zip(sequences, messages))

    def _parse(self, data: bytes) -> tuple[list[Message], list[int | None]]:
        stats = self.stats
        stats.bytes_received += len(data)
        buf = self._tail + data if self._tail else bytes(data)
        n = len(buf)
        out: list[Message] = []
        sequences: list[int | None] = []
        pos = 0
        while pos < n:
            first = buf[pos]
            if first == _SYNC0:
                if n - pos < HEADER_SIZE:
                    if n - pos >= 2 and buf[pos + 1] != _SYNC1:
                        pos = self._discard(buf, pos)
                        continue
                    break
                length = buf[pos + 2] | (buf[pos + 3] << 8)
                if buf[pos + 1] != _SYNC1 or length > MAX_PAYLOAD:
                    pos = self._discard(buf, pos)
                    continue
                end = pos + HEADER_SIZE + length + CRC_SIZE
                if end > n:
                    break
                if zlib.crc32(buf[pos + 2:end - CRC_SIZE]) != int.from_bytes(buf[end - CRC_SIZE:end], "little"):
                    stats.crc_errors += 1
                    pos = self._discard(buf, pos)
                    continue
                msg_type = buf[pos + 4]
                sequence = buf[pos + 5]
                spec = SPECS.get(msg_type)
                if spec is not None and spec.length == length:
                    out.append(spec.decode(buf, pos + HEADER_SIZE))
                else:
                    out.append(UnknownFrame(msg_type, sequence, buf[pos + HEADER_SIZE:end - CRC_SIZE]))
                    stats.unknown_frames += 1
                sequences.append(sequence)
                self._count_sequence(sequence)
                stats.frames += 1
                self._in_garbage = False
                pos = end
            elif first == _DOLLAR:
                stop = _NMEA_BODY.match(buf, pos).end()  # type: ignore[union-attr]
                if n - stop < 2 and buf[stop:] in (b"", b"\r"):
                    break  # a sentence may still be arriving
                if buf[stop:stop + 2] == b"\r\n" and nmea_checksum_ok(buf[pos:stop]):
                    out.append(NmeaSentence(buf[pos:stop].decode("ascii")))
                    sequences.append(None)
                    stats.nmea_sentences += 1
                    self._in_garbage = False
                    pos = stop + 2
                else:
                    pos = self._discard(buf, pos)
            else:
                pos = self._discard(buf, pos)
        self._tail = buf[pos:]
        return out, sequences

    def _discard(self, buf: bytes, pos: int) -> int:
        """Drop the byte at ``pos`` and everything up to the next possible start."""
        sync = buf.find(SYNC, pos + 1)
        limit = sync if sync >= 0 else len(buf)
        dollar = buf.find(b"$", pos + 1, limit)
        nxt = dollar if dollar >= 0 else limit
        if sync < 0 and dollar < 0 and buf[-1] == _SYNC0 and len(buf) - 1 > pos:
            nxt = len(buf) - 1  # a sync may be split across chunks
        self.stats.bytes_discarded += nxt - pos
        if not self._in_garbage:
            self.stats.resyncs += 1
            self._in_garbage = True
        return nxt

    def _count_sequence(self, sequence: int) -> None:
        last = self._last_sequence
        if last is not None:
            gap = (sequence - last - 1) & 0xFF
            if gap:
                self.stats.sequence_gaps += 1
                self.stats.frames_lost += gap
        self._last_sequence = sequence
