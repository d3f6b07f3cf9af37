"""NMEA output parses with pynmea2 and carries valid checksums; an NMEA-only stream is readable."""

from __future__ import annotations

from functools import reduce
from operator import xor

import pynmea2
import pytest
from fake_core import heading_at
from nmea_decoder import parse
from hypothesis import given
from hypothesis import strategies as st

from bench.sgunit import nmea
from bench.sgunit.driver import UnitDriver
from bench.sgunit.messages import Attitude, NmeaSentence, RawData, StatusFlags


def attitude(heading: float, pitch: float, roll: float, time_us: int = 3_723_456_000) -> Attitude:
    return Attitude(time_us, heading, pitch, roll, (1.0, 0.0, 0.0, 0.0), 2, StatusFlags(0), 45.0)


def checksum_ok(line: bytes) -> bool:
    body, _, given_sum = line.strip().lstrip(b"$").partition(b"*")
    return reduce(xor, body, 0) == int(given_sum, 16)


@given(st.floats(-720, 720), st.floats(-90, 90), st.floats(-180, 180), st.integers(0, 2**40))
def test_sentences_parse_with_pynmea2(heading: float, pitch: float, roll: float, time_us: int) -> None:
    att = attitude(heading, pitch, roll, time_us)
    hdt, pashr = nmea.encode_attitude(att).decode().splitlines()
    assert all(checksum_ok(s.encode()) for s in (hdt, pashr)) and all(len(s) + 2 <= 82 for s in (hdt, pashr))
    parsed_hdt = pynmea2.parse(hdt, check=True)
    value = float(parsed_hdt.heading)
    assert 0.0 <= value < 360.0
    assert abs((value - heading + 180.0) % 360.0 - 180.0) <= 5e-4 + 1e-9
    parsed = pynmea2.parse(pashr, check=True)
    assert isinstance(parsed, pynmea2.types.proprietary.ash.ASHRATT)
    assert (parsed.pitch, parsed.roll) == pytest.approx((pitch, roll), abs=5e-4)
    fix = parse(pashr)
    assert fix is not None and fix.stage == 2
    assert fix.time_of_day_s == pytest.approx((time_us // 1000 % 86_400_000) / 1000.0, abs=1e-6)


def test_wrong_or_missing_checksum_is_refused() -> None:
    good = nmea.hdt(12.5).decode().strip()
    assert parse(good) is not None
    assert parse(good[:-2] + ("00" if good[-2:] != "00" else "01")) is None
    assert parse(good.split("*")[0]) is None
    assert parse("$GPGGA,184353.07,1929.045,S,02410.506,E,1,04,2.6,100.00,M,-33.9,M,,0000*6D") is None
    assert parse("garbage") is None


def test_unit_streaming_nmea_only(driver: UnitDriver) -> None:
    """Heading acceptance against a unit that talks NMEA: the fixes follow the known heading."""
    driver.set_output(nmea_rate_hz=10)
    with driver.subscribe([NmeaSentence, Attitude, RawData]) as sub:
        items = [sub.get(2.0) for _ in range(400)]
    tail = items[-100:]  # binary frames sent before the switch have drained by now
    assert all(isinstance(m, NmeaSentence) for m in tail)
    fixes = [parse(m.text) for m in tail]
    pashr = [f for f in fixes if f is not None and f.time_of_day_s is not None]
    assert len(pashr) == 50 and all(f is not None for f in fixes)
    for fix in pashr:
        expected = heading_at(round(fix.time_of_day_s * 1e6), 30.0, 0.01)
        assert fix.heading_deg == pytest.approx(expected, abs=5e-4)
        assert (fix.pitch_deg, fix.roll_deg) == pytest.approx((5.0, -3.0), abs=5e-4)
    assert driver.stats.crc_errors == driver.stats.resyncs == 0
