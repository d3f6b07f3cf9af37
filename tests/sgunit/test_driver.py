"""The driver against the simulated unit's serial server over a real pty (and a 127.0.0.1 socket)."""

from __future__ import annotations

import time
import zlib
from pathlib import Path

import pytest
import serial
from fake_core import FakeCore, heading_at
from samples import CALIBRATION

from bench.checked_toml import ConfigError
from bench.sgunit.codec import encode_frame
from bench.sgunit.driver import MIN_SILENCE_WALL_S, UnitDriver
from bench.sgunit.errors import UnitDisconnected, UnitRefused, UnitSilent
from bench.sgunit.messages import Ack, Attitude, Calibration, Nak, NakReason, RawData, TriadCalibration
from bench.sgunit.parser import FrameParser
from bench.sgunit.recorder import read_records, received_bytes, replay
from bench.sim.unit.core_interface import OutputConfig
from bench.sim.unit.serial_server import SerialServer


def test_identity_and_stream_follow_the_core(driver: UnitDriver) -> None:
    ident = driver.identity()
    assert (ident.serial_number, ident.sample_rate_hz, ident.protocol_version) == ("SG-TEST-0001", 100.0, 1)
    with driver.subscribe([Attitude, RawData]) as sub:
        got = [sub.get(2.0) for _ in range(400)]
    attitudes = [m for m in got if isinstance(m, Attitude)]
    assert len(attitudes) > 150 and len(got) - len(attitudes) > 150
    for att in attitudes:
        assert att.heading_deg == pytest.approx(heading_at(att.time_us, 30.0, 0.01), abs=1e-7)
        assert (att.pitch_deg, att.roll_deg) == pytest.approx((5.0, -3.0), abs=1e-7)
    times = [m.time_us for m in attitudes]
    assert all(b - a == 10_000 for a, b in zip(times, times[1:]))
    s = driver.stats
    assert (s.crc_errors, s.resyncs, s.sequence_gaps, s.unknown_frames) == (0, 0, 0, 0)


def test_calibration_write_store_restart(driver: UnitDriver, core: FakeCore) -> None:
    driver.write_calibration(CALIBRATION)
    assert driver.read_calibration() == Calibration(CALIBRATION.gyro, CALIBRATION.accel, version=0)
    driver.restart()  # unstored coefficients are lost
    assert driver.read_calibration() == Calibration()
    driver.write_calibration(CALIBRATION)
    driver.store_calibration()
    driver.restart()
    assert driver.read_calibration() == Calibration(CALIBRATION.gyro, CALIBRATION.accel, version=1)
    assert driver.identity().calibration_version == 1
    assert core.restarts == 2


def test_bad_coefficients_are_refused_before_sending(driver: UnitDriver) -> None:
    bad = Calibration(gyro=TriadCalibration(bias=(float("inf"), 0.0, 0.0)))
    with pytest.raises(ConfigError, match="finite"):
        driver.write_calibration(bad)


def test_nak_reasons(driver: UnitDriver) -> None:
    with pytest.raises(UnitRefused, match="BAD_PARAMETER"):
        driver.set_output(attitude_rate_hz=7)  # does not divide 100 Hz
    driver.set_output(attitude_rate_hz=50)
    with driver.subscribe([Attitude]) as sub:
        sub.get(2.0)
        times = [sub.get(2.0).time_us for _ in range(5)]
    assert all(b - a == 20_000 for a, b in zip(times, times[1:]))


def test_line_capacity_depends_on_the_baud_rate() -> None:
    core = FakeCore()
    with pytest.raises(ConfigError, match="bytes/s"):
        SerialServer(core, baudrate=115_200, output=OutputConfig(100, 100, 0))
    with SerialServer(core, baudrate=115_200, output=OutputConfig(10, 0, 0)) as srv, \
            UnitDriver(srv.url, 115_200) as drv:
        with pytest.raises(UnitRefused, match="LINE_CAPACITY"):
            drv.set_output(100, 100, 0)
        drv.set_output(100, 0, 0)


def test_unknown_command_and_bad_length_are_nakked(server: SerialServer) -> None:
    port = serial.serial_for_url(server.url, baudrate=921_600, timeout=0.05)
    port.reset_input_buffer()
    unknown = b"\xa5\x5a" + bytes([0, 0, 0x99, 5])
    unknown += zlib.crc32(unknown[2:]).to_bytes(4, "little")
    body = bytes([1, 0, 0x81, 6, 0xEE])  # GET_IDENTITY with a 1-byte payload
    bad_length = b"\xa5\x5a" + body + zlib.crc32(body).to_bytes(4, "little")
    port.write(unknown + bad_length)
    parser, replies, deadline = FrameParser(), [], time.monotonic() + 3.0
    while len(replies) < 2 and time.monotonic() < deadline:
        replies += [m for m in parser.feed(port.read(4096)) if isinstance(m, (Ack, Nak))]
    port.close()
    assert replies == [Nak(0x99, 5, NakReason.UNKNOWN_COMMAND), Nak(0x81, 6, NakReason.BAD_LENGTH)]


def test_port_vanishing_is_a_clear_error_to_every_waiter(server: SerialServer, driver: UnitDriver,
                                                        tmp_path: Path) -> None:
    with driver.subscribe() as sub:
        live = [sub.get(2.0) for _ in range(300)]
        server.vanish()
        t0 = time.monotonic()
        with pytest.raises(UnitDisconnected, match="went away"):
            while True:
                live.append(sub.get(2.0))
        assert time.monotonic() - t0 < 10.0  # a hang guard only: the reader sees the port gone at its next read
    with pytest.raises(UnitDisconnected):
        driver.identity()
    recorded = received_bytes(tmp_path / "session.sgraw")
    assert len(recorded) > 300 * 54 and bytes(server.sent).find(recorded) >= 0
    replayed, stats = replay(tmp_path / "session.sgraw")
    # the recording reproduces exactly what the bench was given (the subscription began a little later)
    assert replayed[-len(live):] == live
    assert stats.crc_errors == 0
    assert all(r.time_ns > 0 for r in read_records(tmp_path / "session.sgraw"))


def test_silent_unit_is_detected_and_reconnect_recovers(server: SerialServer, driver: UnitDriver) -> None:
    """Unthrottled, one unit second is milliseconds of wall time: the jitter floor decides."""
    with driver.subscribe([Attitude]) as sub:
        driver.clock.sleep(200.0)  # long enough to measure how fast unit time runs
        server.pause()
        t0 = time.monotonic()
        with pytest.raises(UnitSilent, match="no valid frame"):
            while True:
                sub.get(2.0 * MIN_SILENCE_WALL_S)
        waited = time.monotonic() - t0
        assert waited > MIN_SILENCE_WALL_S - 0.05  # never before the floor: jitter is not silence
        assert waited < 10 * MIN_SILENCE_WALL_S  # a hang guard only
    server.resume()
    driver.reconnect()
    with driver.subscribe([Attitude]) as sub:
        assert isinstance(sub.get(2.0), Attitude)
    assert driver.identity().serial_number == "SG-TEST-0001"


def test_silence_of_one_unit_second_on_a_real_time_unit(core: FakeCore) -> None:
    with SerialServer(core, speed=1.0, output=OutputConfig(100, 0, 0)) as srv, UnitDriver(srv.url, 921_600) as drv:
        drv.clock.sleep(0.8)
        srv.pause()
        t0 = time.monotonic()
        with pytest.raises(UnitSilent, match="1 s of unit time at 1x"):  # the limit, named in unit time
            drv.clock.sleep(10.0)
        waited = time.monotonic() - t0
        assert waited > 0.9  # not before one unit second at 1x
        assert waited < 10.0  # a hang guard only


def test_socket_transport(core: FakeCore) -> None:
    with SerialServer(core, transport="socket", output=OutputConfig(100, 0, 0)) as srv:
        assert srv.url.startswith("socket://127.0.0.1:")
        with UnitDriver(srv.url, 921_600) as drv, drv.subscribe([Attitude]) as sub:
            assert drv.identity().model == "FakeCore"
            att = sub.get(2.0)
            assert att.heading_deg == pytest.approx(heading_at(att.time_us, 30.0, 0.01), abs=1e-7)
        # the simulated unit takes the next connection, as a terminal server would
        with UnitDriver(srv.url, 921_600) as drv:
            assert drv.identity().model == "FakeCore"
    assert srv.error is None


def test_cannot_open_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(UnitDisconnected, match="cannot open"):
        UnitDriver(str(tmp_path / "no-such-tty"), 921_600).open()


def test_frames_on_the_command_line_carry_our_sequence(driver: UnitDriver, tmp_path: Path) -> None:
    driver.identity()
    sent = [r.data for r in read_records(tmp_path / "session.sgraw") if r.direction == 1]
    assert sent[0][5] == 0 and FrameParser().feed(sent[0]) != []
    assert encode_frame(FrameParser().feed(sent[0])[0], 0) == sent[0]
