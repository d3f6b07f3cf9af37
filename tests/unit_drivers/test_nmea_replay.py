"""Recorded logs of real heading devices (fixtures/units/nmea/, gpsd's public test data) replayed through the
NMEA driver over a pseudo-terminal: every good-checksum sentence decoded, every other line counted, no exception."""

import os
import random
import time
import tty
from functools import reduce
from operator import xor
from pathlib import Path

import pytest

from bench.sgunit.messages import Attitude, NmeaSentence, Stage
from bench.unit_interface.config import NmeaConfig
from bench.unit_drivers.nmea_driver import NmeaUnitDriver, RateOfTurnMessage

FIXTURES = Path("fixtures/units/nmea")
CONFIG = NmeaConfig(serial_number="REPLAY", model="recorded", firmware="", rate_hz=1.0, heading_sentence="HDT",
                    attitude_sentence="none", rate_of_turn=True, data_time="cycles", latency_ms=0.0, alignment_s=0.0)


def good(line: str) -> bool:
    """An independent checksum check: '$' or '!', body, '*', two hex digits matching the XOR of the body."""
    if len(line) < 4 or line[0] not in "$!" or line[-3] != "*":
        return False
    try:
        return reduce(xor, line[1:-3].encode(), 0) == int(line[-2:], 16)
    except ValueError:
        return False


def replay(data: bytes) -> tuple[NmeaUnitDriver, list]:
    master, slave = os.openpty()
    tty.setraw(slave)
    driver = NmeaUnitDriver(os.ttyname(slave), 4800, CONFIG, silence_s=30.0)
    got: list = []
    driver.add_listener(got.append)
    driver.open()
    try:
        for i in range(0, len(data), 97):
            os.write(master, data[i:i + 97])
        deadline = time.monotonic() + 10.0
        while driver.stats.bytes_received < len(data) and time.monotonic() < deadline:
            time.sleep(0.02)
        driver.check()
    finally:
        driver.shutdown()
        os.close(master)
        os.close(slave)
    return driver, got


@pytest.mark.parametrize("name", ["saab-r4.nmea", "hemisphere.nmea"])
def test_a_recorded_log_replays_through_the_driver(name):
    text = (FIXTURES / name).read_text()
    lines = [line for line in text.splitlines() if line]
    data = "".join(line + "\r\n" for line in lines).encode()
    driver, got = replay(data)
    sentences = [m.text for m in got if isinstance(m, NmeaSentence)]
    assert sentences == [line for line in lines if good(line)]
    assert driver.stats.checksum_errors == sum(not good(line) for line in lines)
    hdt = [line for line in lines if good(line) and line[3:6] == "HDT"]
    attitudes = [m for m in got if isinstance(m, Attitude)]
    assert len(attitudes) == len(hdt) == driver.stats.cycles
    for line, attitude in zip(hdt, attitudes):
        field = line.split(",")[1]
        if field:
            assert attitude.heading_deg == float(field) and attitude.stage == Stage.OPERATIONAL
        else:
            assert attitude.stage == Stage.COARSE_ALIGNMENT   # no heading: not valid, not aligned
    rot = [line for line in lines if good(line) and line[3:6] == "ROT"]
    assert len([m for m in got if isinstance(m, RateOfTurnMessage)]) == len(rot)


def test_a_damaged_recording_is_counted_never_used():
    data = bytearray((FIXTURES / "saab-r4.nmea").read_bytes().replace(b"\n", b"\r\n"))
    rng = random.Random(14)
    for _ in range(200):
        data[rng.randrange(len(data))] = rng.randrange(256)
    driver, got = replay(bytes(data))
    expected = []
    for raw in bytes(data).split(b"\n")[:-1]:
        line = raw.rstrip(b"\r")
        if len(line) > 82 or not line.isascii():
            continue   # too long for a sentence, or not text: refused
        text = line.decode("ascii")
        text = text[max(text.rfind("$"), text.rfind("!")):]   # a sentence begins at its last '$' or '!'
        if good(text):
            expected.append(text)
    sentences = [m.text for m in got if isinstance(m, NmeaSentence)]
    assert sentences == expected
    assert driver.stats.checksum_errors > 0
    assert all(isinstance(m.heading_deg, float) for m in got if isinstance(m, Attitude))
