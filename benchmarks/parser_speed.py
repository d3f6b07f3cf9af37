"""Parser throughput against the 921 600-baud line: frames -> checked message dataclasses.

Run: .venv/bin/python benchmarks/parser_speed.py  (exit status 1 below the target).
The stream is what a busy unit sends: attitude and raw data at the same rate, a pair of NMEA
sentences every tenth attitude, fed in the 4 KiB chunks the driver reads.
"""

from __future__ import annotations

import sys
import time

from bench.sgunit.codec import FrameEncoder
from bench.sgunit.messages import Attitude, RawData, StatusFlags
from bench.sgunit.nmea import encode_attitude
from bench.sgunit.parser import FrameParser

LINE_BAUD = 921_600
LINE_BYTES_PER_S = LINE_BAUD / 10  # 8N1
TARGET = 100.0
CHUNK = 4096


def make_stream(seconds: float, rate_hz: int = 100) -> bytes:
    encoder = FrameEncoder()
    out = bytearray()
    for i in range(int(seconds * rate_hz)):
        t = i * 1_000_000 // rate_hz
        att = Attitude(t, (i * 0.01) % 360.0, 1.5, -2.5, (0.9, 0.1, 0.2, 0.3), 3, StatusFlags(3), 51.5)
        out += encoder.encode(att)[1]
        out += encoder.encode(RawData(t, 10_000, (1e-7, 2e-7, 3e-7), (1e-3, 2e-3, -0.098), 25.0))[1]
        if i % 10 == 0:
            out += encode_attitude(att)
    return bytes(out)


def main() -> int:
    stream = make_stream(2000.0)
    chunks = [stream[i:i + CHUNK] for i in range(0, len(stream), CHUNK)]
    best = float("inf")
    for _ in range(3):
        parser = FrameParser()
        t0 = time.perf_counter()
        count = 0
        for chunk in chunks:
            count += len(parser.feed(chunk))
        best = min(best, time.perf_counter() - t0)
        assert parser.stats.crc_errors == parser.stats.resyncs == 0
    rate = len(stream) / best
    ratio = rate / LINE_BYTES_PER_S
    print(f"parsed {len(stream) / 1e6:.1f} MB, {count} messages in {best:.3f} s: {rate / 1e6:.2f} MB/s, "
          f"{count / best / 1e3:.0f} k messages/s")
    print(f"line rate at {LINE_BAUD} Bd: {LINE_BYTES_PER_S / 1e3:.1f} kB/s -> parser = {ratio:.0f}x line rate "
          f"(target >= {TARGET:.0f}x): {'PASS' if ratio >= TARGET else 'FAIL'}")
    return 0 if ratio >= TARGET else 1


if __name__ == "__main__":
    sys.exit(main())
