"""A second decoder, written from docs/sg-protocol.md alone, reads a recorded session of the simulated unit.

Nothing here is imported from bench.sgunit: CRC, framing, payload layouts and the recording
format are re-implemented from the document's tables, so a mistake shared by the codec and
the document would have to be made twice.
"""

from __future__ import annotations

import math
import struct
import zlib
from pathlib import Path

from fake_core import heading_at

from bench.sim.unit.serial_server import SerialServer


def crc32_from_doc(data: bytes) -> int:
    c = 0xFFFFFFFF
    for byte in data:
        c ^= byte
        for _ in range(8):
            c = (c >> 1) ^ (0xEDB88320 if c & 1 else 0)
    return c ^ 0xFFFFFFFF


def recording_from_doc(path: Path) -> bytes:
    """Section 9: a gzip stream of magic, then (i64 time, u8 direction, u32 length, bytes) records;
    direction 0 = from unit."""
    data = zlib.decompressobj(wbits=31).decompress(path.read_bytes())  # gzip, trailer or not
    assert data[:8] == b"SGRAW1\r\n"
    pos, out = 8, bytearray()
    while pos + 13 <= len(data):
        _, direction, length = struct.unpack_from("<qBI", data, pos)
        if direction == 0:
            out += data[pos + 13:pos + 13 + length]
        pos += 13 + length
    return bytes(out)


LAYOUTS = {  # section 5 tables
    0x01: ("<QIiiiffffHBx", ("time_us", "heading", "pitch", "roll", "latitude", "q0", "q1", "q2", "q3",
                             "flags", "stage")),
    0x02: ("<QIddddddf", ("time_us", "period_us", "dax", "day", "daz", "dvx", "dvy", "dvz", "temperature")),
    0x03: ("<16s16s16sIfH", ("serial", "model", "firmware", "cal_version", "sample_rate", "protocol")),
    0x05: ("<BB", ("command", "sequence")),
}


def decode_from_doc(stream: bytes) -> tuple[list[tuple[int, int, dict]], list[str]]:
    """(type, sequence, fields) per frame and the NMEA sentences, in stream order."""
    frames, sentences, pos = [], [], 0
    while pos < len(stream):
        if stream[pos:pos + 2] == b"\xa5\x5a" and pos + 6 <= len(stream):
            n, kind, seq = struct.unpack_from("<HBB", stream, pos + 2)
            end = pos + 10 + n
            if n <= 256 and end <= len(stream) and \
                    crc32_from_doc(stream[pos + 2:end - 4]) == struct.unpack_from("<I", stream, end - 4)[0]:
                fmt, names = LAYOUTS.get(kind, ("", ()))
                assert not fmt or struct.calcsize(fmt) == n, f"type 0x{kind:02X}: length {n} is not the documented one"
                fields = dict(zip(names, struct.unpack_from(fmt, stream, pos + 6))) if fmt else {}
                frames.append((kind, seq, fields))
                pos = end
                continue
        if stream[pos:pos + 1] == b"$":
            eol = stream.find(b"\r\n", pos)
            if 0 < eol - pos <= 80:
                body, _, check = stream[pos + 1:eol].partition(b"*")
                if len(check) == 2 and int(check, 16) == _xor(body):
                    sentences.append(stream[pos:eol].decode())
                    pos = eol + 2
                    continue
        pos += 1
    return frames, sentences


def _xor(data: bytes) -> int:
    value = 0
    for byte in data:
        value ^= byte
    return value


def test_recorded_session_decodes_with_the_documented_layouts(server: SerialServer, tmp_path: Path) -> None:
    from bench.sgunit.driver import UnitDriver  # only to make the recording, as the bench does

    path = tmp_path / "doc-decoder.sgraw"
    with UnitDriver(server.url, 921_600, record_to=path) as driver:
        identity = driver.identity()
        driver.set_output(attitude_rate_hz=50, raw_rate_hz=100, nmea_rate_hz=10)
        driver.clock.sleep(5.0)
    bench_frames = driver.stats.frames  # after shutdown: the reader has stopped counting
    frames, sentences = decode_from_doc(recording_from_doc(path))
    assert len(frames) == bench_frames  # both decoders accept exactly the same frames
    kinds = [k for k, _, _ in frames]
    assert kinds.count(0x03) == 1 and kinds.count(0x05) == 2
    ident = next(f for k, _, f in frames if k == 0x03)
    assert ident["serial"].rstrip(b"\0").decode() == identity.serial_number == "SG-TEST-0001"
    assert ident["sample_rate"] == 100.0 and ident["protocol"] == 1
    seqs = [s for _, s, _ in frames]
    assert all((b - a) % 256 == 1 for a, b in zip(seqs, seqs[1:]))
    attitudes = [f for k, _, f in frames if k == 0x01]
    raws = [f for k, _, f in frames if k == 0x02]
    assert len(attitudes) > 100 and len(raws) > 200
    for a in attitudes:
        assert a["heading"] * 1e-7 == _near(heading_at(a["time_us"], 30.0, 0.01))
        assert (a["pitch"] * 1e-7, a["roll"] * 1e-7) == (_near(5.0), _near(-3.0))
        assert abs(math.hypot(a["q0"], a["q1"], a["q2"], a["q3"]) - 1.0) < 1e-6
    for r in raws:
        assert r["period_us"] == 10_000 and r["dvz"] == _near(-9.80665 * 0.01, 1e-12)
    assert len(sentences) >= 2 * 40
    assert {s[:6] for s in sentences} == {"$HEHDT", "$PASHR"}


class _near(float):
    """A float that compares equal to values within ``tol`` (1e-7 deg quantisation by default)."""

    def __new__(cls, value: float, tol: float = 0.6e-7) -> _near:
        obj = super().__new__(cls, value)
        obj.tol = tol  # type: ignore[attr-defined]
        return obj

    def __eq__(self, other: object) -> bool:
        return isinstance(other, float) and abs(other - float(self)) <= self.tol  # type: ignore[attr-defined]

    __hash__ = float.__hash__
