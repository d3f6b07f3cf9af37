"""Encode and decode SG protocol frames: sync, length, type, sequence, payload, CRC-32.

Layouts here mirror the tables of docs/sg-protocol.md one to one; the document is
the contract, this module one implementation of it.
"""

from __future__ import annotations

import struct
import zlib
from collections.abc import Callable
from functools import lru_cache
from typing import Any, NamedTuple

from bench.sgunit.messages import (
    Ack, Attitude, Calibration, GetIdentity, Identity, Message, MsgType, Nak, RawData, ReadCalibration, Restart,
    SetOutput, StartAlignment, StatusFlags, StoreCalibration, TriadCalibration, WriteCalibration,
)

SYNC = b"\xa5\x5a"
HEADER_SIZE = 6
"""Sync (2) + length (2) + type (1) + sequence (1)."""
CRC_SIZE = 4
OVERHEAD = HEADER_SIZE + CRC_SIZE
MAX_PAYLOAD = 256
"""Longest payload a receiver waits for; a longer length field is a false sync."""

ANGLE_LSB_DEG = 1e-7
_HEADING_MODULUS = 3_600_000_000

_ATTITUDE = struct.Struct("<QIiiiffffHBx")
_RAW = struct.Struct("<QI3d3df")
_IDENTITY = struct.Struct("<16s16s16sIfH")
_CALIBRATION = struct.Struct("<12d12dI")
_ACK = struct.Struct("<BB")
_NAK = struct.Struct("<BBB")
_SET_OUTPUT = struct.Struct("<HHHH")
_CRC = struct.Struct("<I")
_HEADER = struct.Struct("<HBB")
"""Length, type and sequence: the header after the sync."""


def _encode_attitude(m: Attitude) -> bytes:
    heading = round((m.heading_deg % 360.0) / ANGLE_LSB_DEG) % _HEADING_MODULUS
    roll = (m.roll_deg + 180.0) % 360.0 - 180.0
    # every angle rounded inline and the flags packed as the int they are: ten attitudes a unit second
    return _ATTITUDE.pack(m.time_us, heading, round(m.pitch_deg / ANGLE_LSB_DEG), round(roll / ANGLE_LSB_DEG),
                          round(m.latitude_deg / ANGLE_LSB_DEG), *m.quaternion, m.flags, m.stage)


_status_flags = lru_cache(maxsize=256)(StatusFlags)
"""The flags of a status word, built once per word (an enum built at every message was a third of decoding one)."""


def _decode_attitude(buf: bytes, offset: int) -> Attitude:
    t, h, p, r, lat, q0, q1, q2, q3, flags, stage = _ATTITUDE.unpack_from(buf, offset)
    return Attitude(t, h * ANGLE_LSB_DEG, p * ANGLE_LSB_DEG, r * ANGLE_LSB_DEG, (q0, q1, q2, q3), stage,
                    _status_flags(flags), lat * ANGLE_LSB_DEG)


def _encode_raw(m: RawData) -> bytes:
    return _RAW.pack(m.time_us, m.period_us, *m.delta_angle_rad, *m.delta_velocity_mps, m.temperature_c)


def _decode_raw(buf: bytes, offset: int) -> RawData:
    t, period, ax, ay, az, vx, vy, vz, temp = _RAW.unpack_from(buf, offset)
    return RawData(t, period, (ax, ay, az), (vx, vy, vz), temp)


def _text(value: str, field: str) -> bytes:
    raw = value.encode("ascii")
    if len(raw) > 16:
        raise ValueError(f"{field} {value!r} is longer than 16 ASCII characters")
    return raw


def _untext(raw: bytes) -> str:
    """A NUL-padded field; a NUL inside the text is kept (``A\\0B`` is not ``A``: the bench refuses it whole)."""
    return raw.rstrip(b"\0").decode("ascii", errors="replace")


def _encode_identity(m: Identity) -> bytes:
    return _IDENTITY.pack(_text(m.serial_number, "serial number"), _text(m.model, "model"),
                          _text(m.firmware, "firmware"), m.calibration_version, m.sample_rate_hz,
                          m.protocol_version)


def _decode_identity(buf: bytes, offset: int) -> Identity:
    serial, model, firmware, cal_version, rate, proto = _IDENTITY.unpack_from(buf, offset)
    return Identity(_untext(serial), _untext(model), _untext(firmware), cal_version, rate, proto)


_OFF_DIAGONAL = ((0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1))


def _triad_values(t: TriadCalibration) -> tuple[float, ...]:
    return (*t.bias, *t.scale_ppm, *(t.misalignment_mrad[i][j] for i, j in _OFF_DIAGONAL))


def _triad(values: tuple[float, ...]) -> TriadCalibration:
    m = [[0.0] * 3 for _ in range(3)]
    for (i, j), v in zip(_OFF_DIAGONAL, values[6:12]):
        m[i][j] = v
    return TriadCalibration((values[0], values[1], values[2]), (values[3], values[4], values[5]),
                            (tuple(m[0]), tuple(m[1]), tuple(m[2])))  # type: ignore[arg-type]


def _encode_calibration(c: Calibration) -> bytes:
    return _CALIBRATION.pack(*_triad_values(c.gyro), *_triad_values(c.accel), c.version)


def _decode_calibration(buf: bytes, offset: int) -> Calibration:
    values = _CALIBRATION.unpack_from(buf, offset)
    return Calibration(_triad(values[0:12]), _triad(values[12:24]), values[24])


def _empty(cls: type) -> tuple[Callable[[Any], bytes], Callable[[bytes, int], Any]]:
    return (lambda m: b""), (lambda buf, offset: cls())


class _Spec(NamedTuple):
    length: int
    cls: type
    encode: Callable[[Any], bytes]
    decode: Callable[[bytes, int], Any]


SPECS: dict[int, _Spec] = {
    MsgType.ATTITUDE: _Spec(_ATTITUDE.size, Attitude, _encode_attitude, _decode_attitude),
    MsgType.RAW_DATA: _Spec(_RAW.size, RawData, _encode_raw, _decode_raw),
    MsgType.IDENTITY: _Spec(_IDENTITY.size, Identity, _encode_identity, _decode_identity),
    MsgType.CALIBRATION: _Spec(_CALIBRATION.size, Calibration, _encode_calibration, _decode_calibration),
    MsgType.ACK: _Spec(_ACK.size, Ack, lambda m: _ACK.pack(m.command, m.sequence),
                       lambda buf, o: Ack(*_ACK.unpack_from(buf, o))),
    MsgType.NAK: _Spec(_NAK.size, Nak, lambda m: _NAK.pack(m.command, m.sequence, m.reason),
                       lambda buf, o: Nak(*_NAK.unpack_from(buf, o))),
    MsgType.GET_IDENTITY: _Spec(0, GetIdentity, *_empty(GetIdentity)),
    MsgType.RESTART: _Spec(0, Restart, *_empty(Restart)),
    MsgType.START_ALIGNMENT: _Spec(0, StartAlignment, *_empty(StartAlignment)),
    MsgType.SET_OUTPUT: _Spec(_SET_OUTPUT.size, SetOutput,
                              lambda m: _SET_OUTPUT.pack(m.attitude_rate_hz, m.raw_rate_hz, m.nmea_rate_hz, 0),
                              lambda buf, o: SetOutput(*_SET_OUTPUT.unpack_from(buf, o)[:3])),
    MsgType.READ_CALIBRATION: _Spec(0, ReadCalibration, *_empty(ReadCalibration)),
    MsgType.WRITE_CALIBRATION: _Spec(_CALIBRATION.size, WriteCalibration,
                                     lambda m: _encode_calibration(m.calibration),
                                     lambda buf, o: WriteCalibration(_decode_calibration(buf, o))),
    MsgType.STORE_CALIBRATION: _Spec(0, StoreCalibration, *_empty(StoreCalibration)),
}

TYPE_OF: dict[type, int] = {spec.cls: msg_type for msg_type, spec in SPECS.items()}
MAX_FRAME = OVERHEAD + MAX_PAYLOAD


def message_type(message: Message) -> int:
    return TYPE_OF[type(message)]


def frame_size(message_cls: type) -> int:
    """Bytes on the line for one frame of this message class."""
    return OVERHEAD + SPECS[TYPE_OF[message_cls]].length


def encode_frame(message: Message, sequence: int) -> bytes:
    """One complete frame; ``sequence`` is taken modulo 256."""
    msg_type = TYPE_OF[type(message)]
    payload = SPECS[msg_type].encode(message)
    body = _HEADER.pack(len(payload), msg_type, sequence & 0xFF) + payload
    return b"".join((SYNC, body, _CRC.pack(zlib.crc32(body))))


class FrameEncoder:
    """Numbers outgoing frames with the sender's wrapping 8-bit sequence counter."""

    def __init__(self) -> None:
        self.sequence = 0

    def encode(self, message: Message) -> tuple[int, bytes]:
        """The sequence number used and the frame bytes."""
        seq = self.sequence
        self.sequence = (seq + 1) & 0xFF
        return seq, encode_frame(message, seq)
