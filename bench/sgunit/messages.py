"""The SG protocol's messages as plain dataclasses (docs/sg-protocol.md is the authority).

Angles are degrees and times are integer microseconds here because that is what the
protocol carries; convert to radians at the point of use.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from bench.gyrocompass.calibration import check_gain

Vector3 = tuple[float, float, float]
Matrix3 = tuple[Vector3, Vector3, Vector3]
Quaternion = tuple[float, float, float, float]

PROTOCOL_VERSION = 1


class MsgType(enum.IntEnum):
    """Message type byte: 0x01-0x7F unit to bench, 0x81-0xFF bench to unit."""

    ATTITUDE = 0x01
    RAW_DATA = 0x02
    IDENTITY = 0x03
    CALIBRATION = 0x04
    ACK = 0x05
    NAK = 0x06
    GET_IDENTITY = 0x81
    RESTART = 0x82
    START_ALIGNMENT = 0x83
    SET_OUTPUT = 0x84
    READ_CALIBRATION = 0x85
    WRITE_CALIBRATION = 0x86
    STORE_CALIBRATION = 0x87


class Stage(enum.IntEnum):
    """Algorithm stage reported in the attitude message."""

    STANDBY = 0
    COARSE_ALIGNMENT = 1
    FINE_ALIGNMENT = 2
    OPERATIONAL = 3
    FAULT = 4


class StatusFlags(enum.IntFlag):
    """Attitude status bits (uint16); unknown bits are kept, not refused."""

    ATTITUDE_VALID = 1 << 0
    ALIGNED = 1 << 1
    """Alignment finished (stage OPERATIONAL): the heading meets its specification."""
    GIMBAL_LOCK = 1 << 2
    MOTION_DETECTED = 1 << 3
    CALIBRATION_FROM_NVM = 1 << 4
    NVM_ERROR = 1 << 5
    GYRO_FAULT = 1 << 6
    ACCEL_FAULT = 1 << 7
    TEMPERATURE_RANGE = 1 << 8


class NakReason(enum.IntEnum):
    """Why the unit refused a command."""

    UNKNOWN_COMMAND = 1
    BAD_LENGTH = 2
    BAD_PARAMETER = 3
    BUSY = 4
    LINE_CAPACITY = 5
    NVM_ERROR = 6


@dataclass(slots=True)
class Attitude:
    time_us: int
    heading_deg: float
    pitch_deg: float
    roll_deg: float
    quaternion: Quaternion
    """Body (FRD) to NED, scalar first."""
    stage: int
    """A :class:`Stage` value (kept as int so a newer firmware's stage does not break decoding)."""
    flags: StatusFlags
    latitude_deg: float

    @property
    def time_s(self) -> float:
        return self.time_us * 1e-6


@dataclass(slots=True)
class RawData:
    time_us: int
    """End of the integration period."""
    period_us: int
    delta_angle_rad: Vector3
    delta_velocity_mps: Vector3
    temperature_c: float

    @property
    def time_s(self) -> float:
        return self.time_us * 1e-6


@dataclass(slots=True)
class Identity:
    serial_number: str
    model: str
    firmware: str
    calibration_version: int
    sample_rate_hz: float
    protocol_version: int = PROTOCOL_VERSION


def _zero_matrix() -> Matrix3:
    return ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


@dataclass(slots=True)
class TriadCalibration:
    """measured = (I + S + M) true + b for one sensor triad.

    ``bias`` is deg/h for gyros and micro-g for accelerometers; ``scale_ppm`` the
    diagonal of S; ``misalignment_mrad`` the full 3x3 M with a zero diagonal.
    """

    bias: Vector3 = (0.0, 0.0, 0.0)
    scale_ppm: Vector3 = (0.0, 0.0, 0.0)
    misalignment_mrad: Matrix3 = field(default_factory=_zero_matrix)

    def check(self, what: str = "triad") -> None:
        """Raise ValueError for a non-finite value, a non-zero misalignment diagonal, or a singular or
        ill-conditioned I + S + M (section 6.6: NAK BAD_PARAMETER).

        Not run on construction: a decoder must be able to hold whatever arrived.
        """
        if any(self.misalignment_mrad[i][i] != 0.0 for i in range(3)):
            raise ValueError(f"{what}: misalignment diagonal must be zero (scale factors carry the diagonal)")
        values = (*self.bias, *self.scale_ppm, *(v for row in self.misalignment_mrad for v in row))
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"{what}: calibration coefficients must be finite")
        gain = np.eye(3) + np.diag(np.array(self.scale_ppm) * 1e-6) + np.array(self.misalignment_mrad) * 1e-3
        check_gain(gain, what)


@dataclass(slots=True)
class Calibration:
    gyro: TriadCalibration = field(default_factory=TriadCalibration)
    accel: TriadCalibration = field(default_factory=TriadCalibration)
    version: int = 0
    """Incremented by the unit at each store; ignored when written."""

    def check(self) -> None:
        self.gyro.check("gyro")
        self.accel.check("accel")


@dataclass(slots=True)
class Ack:
    command: int
    """Type byte of the acknowledged command."""
    sequence: int
    """Sequence number of the acknowledged command frame."""


@dataclass(slots=True)
class Nak:
    command: int
    sequence: int
    reason: int
    """A :class:`NakReason` value."""


@dataclass(slots=True)
class GetIdentity:
    pass


@dataclass(slots=True)
class Restart:
    pass


@dataclass(slots=True)
class StartAlignment:
    pass


@dataclass(slots=True)
class SetOutput:
    """Output rates in Hz; 0 switches an output off. Each must divide the sample rate."""

    attitude_rate_hz: int = 0
    raw_rate_hz: int = 0
    nmea_rate_hz: int = 0


@dataclass(slots=True)
class ReadCalibration:
    pass


@dataclass(slots=True)
class WriteCalibration:
    calibration: Calibration


@dataclass(slots=True)
class StoreCalibration:
    pass


@dataclass(slots=True)
class UnknownFrame:
    """A CRC-valid frame of a type this side does not know, or of the wrong length for its type."""

    msg_type: int
    sequence: int
    payload: bytes


@dataclass(slots=True)
class NmeaSentence:
    """One checksum-valid NMEA 0183 line found in the stream, without its CR LF."""

    text: str


Message = (Attitude | RawData | Identity | Calibration | Ack | Nak | GetIdentity | Restart | StartAlignment
           | SetOutput | ReadCalibration | WriteCalibration | StoreCalibration | NmeaSentence
           | UnknownFrame)
