"""The object dictionary of a CiA 402 servo drive, as the master and the simulator describe it.

It lists only the standard objects this bench uses (it plays the role of the drive's EDS). The
master's copy also has the optional objects it probes that our simulated drive lacks (the position
range limit, the factor group, the acceleration unit): the master must be able to ask for them.
"""

from __future__ import annotations

from canopen.objectdictionary import (
    INTEGER8, INTEGER16, INTEGER32, UNSIGNED8, UNSIGNED16, UNSIGNED32, ObjectDictionary, ODRecord, ODVariable,
)

from bench.turntable import cia402 as c

_VARIABLES = [
    # index, name, type, access, default
    (0x1000, "Device type", UNSIGNED32, "ro", 0x00020192),
    (0x1001, "Error register", UNSIGNED8, "ro", 0),
    (c.HEARTBEAT_TIME, "Producer heartbeat time", UNSIGNED16, "rw", 0),
    (c.TIME_STAMP, "High resolution time stamp", UNSIGNED32, "rw", 0),
    (c.ERROR_CODE, "Error code", UNSIGNED16, "ro", 0),
    (c.CONTROLWORD, "Controlword", UNSIGNED16, "rw", 0),
    (c.STATUSWORD, "Statusword", UNSIGNED16, "ro", 0),
    (c.ABORT_CONNECTION, "Abort connection option code", INTEGER16, "rw", 1),
    (c.QUICK_STOP_OPTION, "Quick stop option code", INTEGER16, "rw", 2),
    (c.MODE, "Modes of operation", INTEGER8, "rw", 0),
    (c.MODE_DISPLAY, "Modes of operation display", INTEGER8, "ro", 0),
    (c.POSITION_ACTUAL, "Position actual value", INTEGER32, "ro", 0),
    (c.FOLLOWING_ERROR_WINDOW, "Following error window", UNSIGNED32, "rw", 0),
    (c.FOLLOWING_ERROR_TIMEOUT, "Following error time out", UNSIGNED16, "rw", 0),
    (c.POSITION_WINDOW, "Position window", UNSIGNED32, "rw", 0),
    (c.POSITION_WINDOW_TIME, "Position window time", UNSIGNED16, "rw", 0),
    (c.VELOCITY_ACTUAL, "Velocity actual value", INTEGER32, "ro", 0),
    (c.TARGET_POSITION, "Target position", INTEGER32, "rw", 0),
    (c.HOME_OFFSET, "Home offset", INTEGER32, "rw", 0),
    (c.PROFILE_VELOCITY, "Profile velocity", UNSIGNED32, "rw", 0),
    (c.PROFILE_ACCELERATION, "Profile acceleration", UNSIGNED32, "rw", 0),
    (c.PROFILE_DECELERATION, "Profile deceleration", UNSIGNED32, "rw", 0),
    (c.QUICK_STOP_DECELERATION, "Quick stop deceleration", UNSIGNED32, "rw", 0),
    (c.HOMING_METHOD, "Homing method", INTEGER8, "rw", 35),
    (c.HOMING_ACCELERATION, "Homing acceleration", UNSIGNED32, "rw", 0),
    (c.TARGET_VELOCITY, "Target velocity", INTEGER32, "rw", 0),
    (c.SI_UNIT_POSITION, "SI unit position", UNSIGNED32, "rw", 0x00B50000),
    (c.SI_UNIT_VELOCITY, "SI unit velocity", UNSIGNED32, "rw", 0x00B50300),
    (c.POSITIONING_OPTION, "Positioning option code", UNSIGNED16, "rw", 0),
    (0x6502, "Supported drive modes", UNSIGNED32, "ro", 0x65),  # pp, pv, homing, ip (bits 0, 2, 5, 6)
]

_PROBED_VARIABLES = [
    (c.SI_UNIT_ACCELERATION, "SI unit acceleration", UNSIGNED32, "rw", 0),
    (0x607F, "Max profile velocity", UNSIGNED32, "rw", 0),
    (0x6089, "Position notation index", INTEGER8, "rw", 0), (0x608A, "Position dimension index", UNSIGNED8, "rw", 0),
    (0x608B, "Velocity notation index", INTEGER8, "rw", 0), (0x608C, "Velocity dimension index", UNSIGNED8, "rw", 0),
    (0x608D, "Acceleration notation index", INTEGER8, "rw", 0),
    (0x608E, "Acceleration dimension index", UNSIGNED8, "rw", 0),
]
_PROBED_RECORDS = [  # index, name, sub 1, sub 2, type
    (c.POSITION_RANGE_LIMIT, "Position range limit", "Min position range limit", "Max position range limit", INTEGER32),
    (c.ENCODER_RESOLUTION, "Position encoder resolution", "Encoder increments", "Motor revolutions", UNSIGNED32),
    (c.GEAR_RATIO, "Gear ratio", "Motor revolutions", "Shaft revolutions", UNSIGNED32),
    (c.FEED_CONSTANT, "Feed constant", "Feed", "Shaft revolutions", UNSIGNED32),
    (0x6093, "Position factor", "Numerator", "Feed constant", UNSIGNED32),
    (0x6094, "Velocity encoder factor", "Numerator", "Divisor", UNSIGNED32),
    (0x6097, "Acceleration factor", "Numerator", "Divisor", UNSIGNED32),
]

IDENTITY = {1: ("Vendor-ID", 0x00000000), 2: ("Product code", 0x42454E43), 3: ("Revision number", 0x00010000),
            4: ("Serial number", 0)}
"""0x1018 of the simulated drive (mandatory in CiA 301): vendor 0 (unassigned), product "BENC"; the serial is
its node id."""

PDO_COUNT = 4

IP_BUFFER_SIZE = 256
"""Position set-points an interpolated-position drive buffers (0x60C4:1)."""


def drive_dictionary(probed: bool = True) -> ObjectDictionary:
    """A fresh dictionary (one per node: canopen keeps PDO state in it); ``probed``: with the optional
    objects only the master asks for (the master's copy; the simulated drive has none of them)."""
    od = ObjectDictionary()
    for index, name, data_type, access, default in _VARIABLES + (_PROBED_VARIABLES if probed else []):
        od.add_object(_variable(name, index, 0, data_type, access, default))
    for index, name, first, second, data_type in _PROBED_RECORDS if probed else []:
        record = ODRecord(name, index)
        record.add_member(_variable("Highest sub-index", index, 0, UNSIGNED8, "const", 2))
        record.add_member(_variable(first, index, 1, data_type, "rw", 0))
        record.add_member(_variable(second, index, 2, data_type, "rw", 0))
        od.add_object(record)
    identity = ODRecord("Identity object", 0x1018)
    identity.add_member(_variable("Highest sub-index", 0x1018, 0, UNSIGNED8, "const", 4))
    for sub, (name, value) in IDENTITY.items():
        identity.add_member(_variable(name, 0x1018, sub, UNSIGNED32, "ro", value))
    od.add_object(identity)
    homing = ODRecord("Homing speeds", c.HOMING_SPEEDS)
    homing.add_member(_variable("Highest sub-index", c.HOMING_SPEEDS, 0, UNSIGNED8, "const", 2))
    homing.add_member(_variable("Speed for switch search", c.HOMING_SPEEDS, 1, UNSIGNED32, "rw", 0))
    homing.add_member(_variable("Speed for zero search", c.HOMING_SPEEDS, 2, UNSIGNED32, "rw", 0))
    od.add_object(homing)
    consumer = ODRecord("Consumer heartbeat time", c.CONSUMER_HEARTBEAT)
    consumer.add_member(_variable("Highest sub-index", c.CONSUMER_HEARTBEAT, 0, UNSIGNED8, "const", 1))
    consumer.add_member(_variable("Consumer heartbeat time 1", c.CONSUMER_HEARTBEAT, 1, UNSIGNED32, "rw", 0))
    od.add_object(consumer)
    jerk = ODRecord("Profile jerk", c.PROFILE_JERK)
    jerk.add_member(_variable("Highest sub-index", c.PROFILE_JERK, 0, UNSIGNED8, "const", 1))
    jerk.add_member(_variable("Profile jerk 1", c.PROFILE_JERK, 1, UNSIGNED32, "rw", 0))
    od.add_object(jerk)
    ip_data = ODRecord("Interpolation data record", c.IP_DATA_RECORD)
    ip_data.add_member(_variable("Highest sub-index", c.IP_DATA_RECORD, 0, UNSIGNED8, "const", 1))
    ip_data.add_member(_variable("Position set-point", c.IP_DATA_RECORD, 1, INTEGER32, "rw", 0))
    od.add_object(ip_data)
    ip_period = ODRecord("Interpolation time period", c.IP_TIME_PERIOD)
    ip_period.add_member(_variable("Highest sub-index", c.IP_TIME_PERIOD, 0, UNSIGNED8, "const", 2))
    ip_period.add_member(_variable("Interpolation time period value", c.IP_TIME_PERIOD, 1, UNSIGNED8, "rw", 1))
    ip_period.add_member(_variable("Interpolation time index", c.IP_TIME_PERIOD, 2, INTEGER8, "rw", -3))
    od.add_object(ip_period)
    ip_buffer = ODRecord("Interpolation data configuration", c.IP_BUFFER)
    ip_buffer.add_member(_variable("Highest sub-index", c.IP_BUFFER, 0, UNSIGNED8, "const", 2))
    ip_buffer.add_member(_variable("Maximum buffer size", c.IP_BUFFER, 1, UNSIGNED32, "ro", IP_BUFFER_SIZE))
    ip_buffer.add_member(_variable("Actual buffer size", c.IP_BUFFER, 2, UNSIGNED32, "ro", 0))
    od.add_object(ip_buffer)
    for n in range(PDO_COUNT):
        od.add_object(_communication(0x1400 + n, f"RPDO {n + 1} communication", 0x200 + 0x100 * n, True))
        od.add_object(_mapping(0x1600 + n, f"RPDO {n + 1} mapping"))
        od.add_object(_communication(0x1800 + n, f"TPDO {n + 1} communication", 0x180 + 0x100 * n, False))
        od.add_object(_mapping(0x1A00 + n, f"TPDO {n + 1} mapping"))
    return od


def _variable(name: str, index: int, subindex: int, data_type: int, access: str, default: int) -> ODVariable:
    var = ODVariable(name, index, subindex)
    var.data_type = data_type
    var.access_type = access
    var.default = default
    unmappable = (c.ABORT_CONNECTION, c.SI_UNIT_POSITION, c.SI_UNIT_VELOCITY, c.POSITIONING_OPTION,
                  c.IP_TIME_PERIOD, c.IP_BUFFER)
    var.pdo_mappable = (index >= 0x6000 and index not in unmappable) or index == c.TIME_STAMP
    return var


def _communication(index: int, name: str, cob_base: int, receive: bool) -> ODRecord:
    record = ODRecord(name, index)
    record.add_member(_variable("Highest sub-index", index, 0, UNSIGNED8, "const", 2 if receive else 5))
    # Disabled until the master maps it (the master writes the COB-ID with its node id).
    cob = _variable("COB-ID", index, 1, UNSIGNED32, "rw", (1 << 31) | cob_base)
    record.add_member(cob)
    record.add_member(_variable("Transmission type", index, 2, UNSIGNED8, "rw", 255 if receive else 1))
    if not receive:  # an event-driven TPDO's inhibit time (100 us) and event timer (ms)
        record.add_member(_variable("Inhibit time", index, 3, UNSIGNED16, "rw", 0))
        record.add_member(_variable("Event timer", index, 5, UNSIGNED16, "rw", 0))
    return record


def _mapping(index: int, name: str) -> ODRecord:
    record = ODRecord(name, index)
    record.add_member(_variable("Number of mapped objects", index, 0, UNSIGNED8, "rw", 0))
    for sub in range(1, 9):
        record.add_member(_variable(f"Mapped object {sub}", index, sub, UNSIGNED32, "rw", 0))
    return record
