"""IEC 61162-1 sentences of heading devices, fed to the NMEA driver byte by byte: what counts, what is refused."""

import math

import pytest

from bench.sgunit.messages import Attitude, Stage, StatusFlags
from bench.sgunit.nmea import sentence
from bench.unit_interface.config import NmeaConfig
from bench.unit_drivers.nmea_driver import NmeaUnitDriver, RateOfTurnMessage
from bench.unit_interface.nmea_sentences import checksum_ok, decode


def config(**overrides) -> NmeaConfig:
    values = dict(serial_number="HDG-1", model="m", firmware="", rate_hz=10.0, heading_sentence="THS",
                  attitude_sentence="PASHR", rate_of_turn=True, data_time="cycles", latency_ms=0.0, alignment_s=0.0)
    return NmeaConfig(**{**values, **overrides})


def fed(lines: list[bytes], **overrides) -> tuple[NmeaUnitDriver, list]:
    driver = NmeaUnitDriver("loop://", 4800, config(**overrides))
    got = []
    driver.add_listener(got.append)
    for line in lines:
        for i in range(0, len(line), 7):  # any chunking
            driver.feed(line[i:i + 7])
    return driver, [m for m in got if isinstance(m, (Attitude, RateOfTurnMessage))]


def pashr(heading: float, roll: float, pitch: float) -> bytes:
    return sentence(f"PASHR,120000.000,{heading:.3f},T,{roll:.3f},{pitch:.3f},0.00,,,,0,3")


def test_any_talker_id_and_only_mode_a_counts_as_aligned():
    lines = [sentence("INTHS,10.000,A"), pashr(10.0, 1.5, -2.0), sentence("GPTHS,11.000,E"), pashr(11.0, 1.5, -2.0),
             sentence("HETHS,12.000,V"), pashr(12.0, 1.5, -2.0), sentence("HETHS,,A"), pashr(13.0, 0.0, 0.0)]
    driver, got = fed(lines)
    attitudes = [m for m in got if isinstance(m, Attitude)]
    assert [a.stage for a in attitudes] == [Stage.OPERATIONAL, Stage.COARSE_ALIGNMENT, Stage.COARSE_ALIGNMENT,
                                            Stage.COARSE_ALIGNMENT]
    assert [bool(a.flags & StatusFlags.ALIGNED) for a in attitudes] == [True, False, False, False]
    assert (attitudes[0].heading_deg, attitudes[0].roll_deg, attitudes[0].pitch_deg) == (10.0, 1.5, -2.0)
    assert [a.time_us for a in attitudes] == [100_000, 200_000, 300_000, 400_000]   # the n-th cycle at 10 Hz
    assert driver.stats.not_valid == 3 and driver.stats.checksum_errors == 0


def test_bad_or_missing_checksums_are_counted_and_never_used():
    good = sentence("HEHDT,45.000,T")
    bad = good.replace(b"*", b"*0")[:-3] + b"\r\n"                  # wrong checksum digits
    flipped = good.replace(b"45.000", b"46.000")                     # a flipped character
    lines = [bad, flipped, b"$HEHDT,47.000,T\r\n", b"$HEHDT,48.0\x80,T*00\r\n", b"garbage\r\n", good,
             b"$" + b"X" * 90 + b"\r\n"]
    driver, got = fed(lines, heading_sentence="HDT", attitude_sentence="none", rate_of_turn=False)
    assert [m.heading_deg for m in got] == [45.0]
    assert driver.stats.checksum_errors == 6 and driver.stats.sentences == 1
    assert math.isnan(got[0].pitch_deg)   # an HDT-only unit has no pitch and roll


def test_rate_of_turn_and_undecodable_fields():
    lines = [sentence("HEROT,-12.500,A"), sentence("HEROT,abc,A"), sentence("HETHS,1e999,A")]
    driver, got = fed(lines)
    assert [(m.rate_deg_min, m.valid) for m in got] == [(-12.5, True)]
    assert driver.stats.undecodable == 2


def test_an_hdt_unit_is_not_aligned_before_alignment_s_after_a_power_on():
    """The stale cycles still in the line's buffers when the power goes off are not the power-on's: the first
    cycle after power-on is, and an HDT unit's heading counts ``alignment_s`` after it."""
    import threading
    import time

    from bench.power.base import PowerCycle
    from bench.unit_interface.config import PowerConfig

    driver = NmeaUnitDriver("loop://", 4800, config(heading_sentence="HDT", attitude_sentence="none",
                                                     rate_of_turn=False, rate_hz=1.0, alignment_s=3.0))
    got = []
    driver.add_listener(got.append)

    class Supply:
        name = "fake"
        config = PowerConfig(source="scpi", off_s=0.2, return_s=5.0)

        def cycle(self, switched_off) -> PowerCycle:  # noqa: ANN001
            off_at = time.time()
            switched_off(off_at + self.config.off_s)
            for _ in range(3):            # drained from the line's buffers after the switch-off
                driver.feed(sentence("HEHDT,10.000,T"))
            time.sleep(0.25)
            threading.Timer(0.05, lambda: [driver.feed(sentence("HEHDT,90.000,T")) for _ in range(5)]).start()
            return PowerCycle(self.name, off_at, time.time())

    driver.power = Supply()
    driver.restart()
    time.sleep(0.2)
    stages = [(m.heading_deg, m.stage) for m in got if isinstance(m, Attitude)]
    assert stages == [(10.0, 3)] * 3 + [(90.0, 1)] * 3 + [(90.0, 3)] * 2
    assert driver.powered_on_s == 4.0 and driver.power_cycles[0].source == "fake"


@pytest.mark.parametrize("line,expected", [("$PRDID,-1.2,0.8,242.4", (242.4, -1.2, 0.8)),
                                           ("$PTNTHPR,85.9,N,-0.9,N,0.8,N", (85.9, -0.9, 0.8))])
def test_vendor_attitude_sentences_are_table_entries(line, expected):
    text = sentence(line[1:]).decode().strip()
    assert checksum_ok(text)
    decoded = decode(text)
    assert (decoded.heading_deg, decoded.pitch_deg, decoded.roll_deg) == expected
