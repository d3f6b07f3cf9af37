"""CiA 301/402 numbers the master and the simulated drives agree on (the standard, not a choice)."""

from __future__ import annotations

from enum import Enum

# Object indices.
CONSUMER_HEARTBEAT = 0x1016
"""Consumer heartbeat time, sub 1..n: bits 16-23 the producer's node id, bits 0-15 the time-out in ms."""
HEARTBEAT_TIME = 0x1017
ABORT_CONNECTION = 0x6007
"""Abort connection option code: 0 none, 1 fault, 2 disable voltage, 3 quick stop."""
TIME_STAMP = 0x1013
"""CiA 301 high-resolution time stamp, UNSIGNED32 microseconds (mappable into a TPDO)."""
ERROR_CODE = 0x603F
CONTROLWORD = 0x6040
STATUSWORD = 0x6041
QUICK_STOP_OPTION = 0x605A
MODE = 0x6060
MODE_DISPLAY = 0x6061
POSITION_ACTUAL = 0x6064
FOLLOWING_ERROR_WINDOW = 0x6065
FOLLOWING_ERROR_TIMEOUT = 0x6066
POSITION_WINDOW = 0x6067
POSITION_WINDOW_TIME = 0x6068
VELOCITY_ACTUAL = 0x606C
TARGET_POSITION = 0x607A
POSITION_RANGE_LIMIT = 0x607B
"""Sub 1 min, sub 2 max (position units): with both set, position actual and targets wrap within them (modulo)."""
HOME_OFFSET = 0x607C
PROFILE_VELOCITY = 0x6081
PROFILE_ACCELERATION = 0x6083
PROFILE_DECELERATION = 0x6084
QUICK_STOP_DECELERATION = 0x6085
HOMING_METHOD = 0x6098
HOMING_SPEEDS = 0x6099
HOMING_ACCELERATION = 0x609A
TARGET_VELOCITY = 0x60FF
PROFILE_JERK = 0x60A4
SI_UNIT_POSITION = 0x60A8
SI_UNIT_VELOCITY = 0x60A9
SI_UNIT_ACCELERATION = 0x60AA
ENCODER_RESOLUTION = 0x608F
GEAR_RATIO = 0x6091
FEED_CONSTANT = 0x6092
POSITIONING_OPTION = 0x60F2
"""Bits 6-7, rotary axis: 00 linear within 0x607B, 01 negative direction only, 10 positive only, 11 shortest way."""
IP_DATA_RECORD = 0x60C1
"""Interpolation data record, sub 1: the next position set-point of interpolated position mode."""
IP_TIME_PERIOD = 0x60C2
"""Interpolation time period: sub 1 the value, sub 2 its power of ten in seconds (-3: ms)."""
IP_BUFFER = 0x60C4
"""Interpolation data configuration: sub 1 maximum buffer size, sub 2 actual buffer size (points held)."""

# Modes of operation.
PROFILE_POSITION = 1
PROFILE_VELOCITY_MODE = 3
HOMING = 6
INTERPOLATED_POSITION = 7

# Controlword commands (bits 0-3, 7) and operation-mode bits.
CW_SHUTDOWN = 0x0006
CW_SWITCH_ON = 0x0007
CW_ENABLE_OPERATION = 0x000F
CW_QUICK_STOP = 0x0002
CW_FAULT_RESET = 0x0080
CW_NEW_SETPOINT = 0x0010  # profile position; "start homing" in homing mode; "enable ip mode" in mode 7
CW_CHANGE_IMMEDIATELY = 0x0020
CW_RELATIVE = 0x0040
CW_HALT = 0x0100

# Statusword bits.
SW_REMOTE = 0x0200
SW_TARGET_REACHED = 0x0400
SW_INTERNAL_LIMIT = 0x0800
SW_SETPOINT_ACK = 0x1000  # profile position; "speed = 0" in velocity mode; "homing attained" in homing;
# "ip mode active" in interpolated position mode
SW_FOLLOWING_ERROR = 0x2000  # profile position; "homing error" in homing mode


class PowerState(Enum):
    """The CiA 402 power state machine, decoded from the statusword."""

    NOT_READY_TO_SWITCH_ON = (0x4F, 0x00)
    SWITCH_ON_DISABLED = (0x4F, 0x40)
    READY_TO_SWITCH_ON = (0x6F, 0x21)
    SWITCHED_ON = (0x6F, 0x23)
    OPERATION_ENABLED = (0x6F, 0x27)
    QUICK_STOP_ACTIVE = (0x6F, 0x07)
    FAULT_REACTION_ACTIVE = (0x4F, 0x0F)
    FAULT = (0x4F, 0x08)

    @classmethod
    def decode(cls, statusword: int) -> "PowerState":
        for state in cls:
            mask, value = state.value
            if statusword & mask == value:
                return state
        return cls.NOT_READY_TO_SWITCH_ON

    @property
    def bits(self) -> int:
        return self.value[1]


EMCY_CODES = {
    0x2310: "continuous over-current",
    0x3210: "DC-link over-voltage",
    0x4310: "drive over-temperature",
    0x5441: "enable input lost",
    0x7305: "incremental encoder fault",
    0x8130: "life guard or heartbeat error",
    0x8611: "following error",
    0x8612: "reference limit (limit switch)",
    0xFF00: "device specific",
}
"""Error codes of CiA 301/402 a turntable drive reports, for fault messages."""


def describe_emcy(code: int) -> str:
    if code in EMCY_CODES:
        return EMCY_CODES[code]
    families = {0x1000: "generic error", 0x2000: "current", 0x3000: "voltage", 0x4000: "temperature",
                0x5000: "device hardware", 0x6000: "device software", 0x7000: "additional modules",
                0x8000: "monitoring", 0x9000: "external error", 0xF000: "additional functions"}
    return families.get(code & 0xF000, "unknown error code")


def wrap_int32(value: int) -> int:
    """Two's-complement INT32 wrap: what a drive's 32-bit position register holds."""
    return ((int(value) + 2**31) % 2**32) - 2**31
