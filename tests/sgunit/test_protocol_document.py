"""docs/sg-protocol.md's examples and its answers to issue 14's open points, held by the bench's side."""

from __future__ import annotations

import math
import os
import re
import threading
import time
import tty
from pathlib import Path

import pytest
from nmea_decoder import parse

from bench.physics import attitude as att
from bench.sgunit import nmea
from bench.sgunit.codec import encode_frame
from bench.sgunit.driver import UnitDriver
from bench.sgunit.messages import (
    Ack, Attitude, Nak, NakReason, SetOutput, StatusFlags, StoreCalibration,
)
from bench.sgunit.parser import FrameParser

DOC = Path(__file__).resolve().parents[2] / "docs" / "sg-protocol.md"


def test_the_attitude_example_quaternion_is_its_angles():
    """Finding 4: section 8's quaternion is the printed heading, pitch and roll (to f32), no gimbal lock."""
    hexdump = re.search(r"<!-- example Attitude -->\n```\n([0-9A-F ]+)\n```", DOC.read_text()).group(1)
    (message,) = FrameParser().feed(bytes.fromhex(hexdump))
    euler = att.to_euler(message.quaternion)
    assert math.degrees(euler.heading) == pytest.approx(message.heading_deg, abs=1e-5)
    assert math.degrees(euler.pitch) == pytest.approx(message.pitch_deg, abs=1e-5)
    assert math.degrees(euler.roll) == pytest.approx(message.roll_deg, abs=1e-5)
    assert not message.flags & StatusFlags.GIMBAL_LOCK and message.quaternion[0] >= 0


def test_nmea_sentences_are_at_most_82_characters_with_dollar_and_cr_lf():
    worst = Attitude(86_399_999_000, 359.999, -89.999, -179.999, (1.0, 0.0, 0.0, 0.0), 4, StatusFlags(0), 0.0)
    for line in nmea.encode_attitude(worst).split(b"\r\n")[:-1]:
        assert len(line) + 2 <= 82
    assert nmea.hdt(359.9996) == nmea.sentence("HEHDT,0.000,T")       # rounded, then reduced into [0, 360)
    assert nmea.hdt(5.0) == nmea.sentence("HEHDT,5.000,T")            # not zero-padded
    assert parse(nmea.sentence("HEHDT,005.000,T").decode().strip()).heading_deg == 5.0  # padded: read too


class ScriptedUnit:
    """The unit side of a pty, answering each command frame with a scripted reply."""

    def __init__(self, answer) -> None:  # noqa: ANN001
        self.master, slave = os.openpty()
        tty.setraw(slave)
        self.slave = slave
        self.url = os.ttyname(slave)
        self.answer = answer
        self.commands: list[tuple[int, object]] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        parser = FrameParser()
        os.set_blocking(self.master, False)
        while not self._stop.is_set():
            try:
                data = os.read(self.master, 4096)
            except BlockingIOError:
                time.sleep(0.005)
                continue
            for sequence, message in parser.feed_with_sequence(data):
                self.commands.append((sequence, message))
                os.write(self.master, self.answer(sequence, message, len(self.commands)))

    def close(self) -> None:
        self._stop.set()
        self._thread.join(2.0)
        os.close(self.master)
        os.close(self.slave)


def test_a_truncated_frame_before_a_reply_is_given_up_when_the_line_goes_idle():
    """Finding 5: a header promising 256 bytes that never come does not swallow the ACK behind it."""
    def answer(sequence, message, n):  # noqa: ANN001
        return b"\xa5\x5a\x00\x01\x01\x00" + encode_frame(Ack(0x84, sequence), n)

    unit = ScriptedUnit(answer)
    try:
        with UnitDriver(unit.url, 115_200) as driver:
            started = time.monotonic()
            driver.set_output(attitude_rate_hz=10)  # acknowledged: the truncated frame was given up in time
            assert driver.stats.expired >= 1
            assert time.monotonic() - started < 20.0  # a hang guard only, 10x the command time-out
    finally:
        unit.close()


def test_busy_is_retried_until_the_unit_takes_the_command():
    """Finding 5: NAK BUSY means "not now": the bench sends the command again within its time-out."""
    def answer(sequence, message, n):  # noqa: ANN001
        if n < 3:
            return encode_frame(Nak(0x87, sequence, int(NakReason.BUSY)), n)
        return encode_frame(Ack(0x87, sequence), n)

    unit = ScriptedUnit(answer)
    try:
        with UnitDriver(unit.url, 115_200) as driver:
            driver.store_calibration()
        assert [type(m) for _, m in unit.commands] == [StoreCalibration] * 3
    finally:
        unit.close()


def test_a_unit_silent_by_default_is_told_to_send_attitude():
    """Finding 5: a document-compliant unit may power on silent; the bench asks for the default output."""
    def answer(sequence, message, n):  # noqa: ANN001
        reply = encode_frame(Ack(0x84, sequence), n)
        if isinstance(message, SetOutput) and message.attitude_rate_hz:
            reply += b"".join(encode_frame(Attitude(k * 100_000, 1.0, 0.0, 0.0, (1.0, 0.0, 0.0, 0.0), 1,
                                                    StatusFlags(0), 0.0), n + k) for k in range(1, 5))
        return reply

    unit = ScriptedUnit(answer)
    try:
        with UnitDriver(unit.url, 115_200) as driver:
            driver.ensure_streaming(wait_s=0.3)
            assert driver.clock.sleep(0.0) == pytest.approx(0.4)
        assert [m for _, m in unit.commands] == [SetOutput(10, 0, 0)]
    finally:
        unit.close()


def test_a_non_zero_reserved_field_is_ignored():
    """Finding 5: reserved fields are ignored on receipt, not refused (ATTITUDE byte 43, SET_OUTPUT bytes 6-7)."""
    import zlib

    def with_payload(frame: bytes, offset: int, value: int) -> bytes:
        body = bytearray(frame[2:-4])
        body[4 + offset] = value
        return frame[:2] + bytes(body) + zlib.crc32(body).to_bytes(4, "little")

    attitude = Attitude(1_000_000, 10.0, 1.0, 2.0, (1.0, 0.0, 0.0, 0.0), 3, StatusFlags(3), 45.0)
    (decoded,) = FrameParser().feed(with_payload(encode_frame(attitude, 1), 43, 0x5A))
    assert decoded == attitude
    (command,) = FrameParser().feed(with_payload(encode_frame(SetOutput(10, 0, 0), 1), 6, 0x01))
    assert command == SetOutput(10, 0, 0)
