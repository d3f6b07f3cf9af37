"""Every message survives encode -> frame -> parse; angles keep 1e-7 deg resolution."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
from samples import MESSAGES

from bench.sgunit.codec import SPECS, encode_frame, frame_size
from bench.sgunit.messages import Attitude, Calibration, MsgType, TriadCalibration, WriteCalibration
from bench.sgunit.parser import FrameParser

DOC = Path(__file__).parents[2] / "docs" / "sg-protocol.md"


def test_every_message_type_has_a_sample() -> None:
    assert {type(m) for m in MESSAGES} == {spec.cls for spec in SPECS.values()}


@pytest.mark.parametrize("message", MESSAGES, ids=lambda m: type(m).__name__)
def test_round_trip(message: object) -> None:
    frame = encode_frame(message, 42)  # type: ignore[arg-type]
    assert len(frame) == frame_size(type(message))
    parser = FrameParser()
    decoded = parser.feed(frame)
    assert len(decoded) == 1
    if isinstance(message, Attitude):
        got = decoded[0]
        assert got.time_us == message.time_us and got.stage == message.stage and got.flags == message.flags
        for name in ("heading_deg", "pitch_deg", "roll_deg", "latitude_deg"):
            assert getattr(got, name) == pytest.approx(getattr(message, name), abs=0.6e-7)
        assert got.quaternion == pytest.approx(message.quaternion, abs=1e-7)
        assert encode_frame(got, 42) == frame  # the quantised value is a fixed point
    else:
        assert decoded[0] == message
    assert parser.stats.crc_errors == 0 and parser.stats.resyncs == 0


def test_heading_wraps_into_0_360() -> None:
    frame = encode_frame(Attitude(0, 359.99999999, 0.0, 0.0, (1.0, 0.0, 0.0, 0.0), 0, 0, 0.0), 0)  # type: ignore[arg-type]
    heading = FrameParser().feed(frame)[0].heading_deg
    assert 0.0 <= heading < 360.0 and min(heading, 360.0 - heading) < 1e-7


def test_bad_coefficients_decode_but_fail_their_check() -> None:
    """A decoder holds whatever arrived; the check is for whoever would use it."""
    diagonal = TriadCalibration(misalignment_mrad=((1.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)))
    with pytest.raises(ValueError, match="diagonal"):
        diagonal.check()
    frame = encode_frame(WriteCalibration(Calibration(gyro=TriadCalibration(bias=(math.nan, 0.0, 0.0)))), 1)
    (decoded,) = FrameParser().feed(frame)
    assert math.isnan(decoded.calibration.gyro.bias[0])
    with pytest.raises(ValueError, match="finite"):
        decoded.calibration.check()


def test_documented_example_frames_decode_as_documented() -> None:
    """The hex examples in docs/sg-protocol.md are what this codec produces."""
    text = DOC.read_text()
    examples = re.findall(r"<!-- example (\w+) -->\n```\n([0-9A-F ]+)\n```", text)
    assert len(examples) >= 2
    for name, hexdump in examples:
        frame = bytes.fromhex(hexdump)
        decoded = FrameParser().feed(frame)
        assert len(decoded) == 1, name
        assert type(decoded[0]).__name__ == name
        assert MsgType(frame[4]).name.replace("_", "") == name.upper()
        assert encode_frame(decoded[0], frame[5]) == frame
