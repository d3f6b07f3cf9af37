"""A CiA 402 drive as a lab may have it, written from the standard (CiA 301/402), not from our simulator.

A ``canopen.LocalNode`` on a python-can virtual bus, stepped at each SYNC on its own clock (the host's
monotonic clock, as a real drive's): profile position (linear: the register's distance, moved at the
profile velocity), profile velocity (ramped at the profile acceleration), homing (35/37 current
position; 17-30 a home switch at ``switch_at`` counts, searched at 0x6099:1), quick stop, the consumer
heartbeat 0x1016 with the abort connection option 0x6007, and a stored home offset 0x607C.
Options give the variations a lab meets: a noisy velocity actual, a start far from zero, a static
PDO mapping (the ROS-Industrial CIA402VTD EDS, its velocity TPDO event-driven: sent when its data
change, no more often than its inhibit time), user units (position, velocity and acceleration as
multiples of encoder counts, stated in the unit objects and the factor group), modulo positioning
(0x607B position range limit with the 0x60F2 rotary-axis option), missing optional objects, a
following-error bit raised as a warning.
"""

from __future__ import annotations

import math
import random
import struct
import threading
import time
from pathlib import Path

import canopen
from canopen.objectdictionary import (
    INTEGER8, INTEGER16, INTEGER32, UNSIGNED8, UNSIGNED16, UNSIGNED32, ODArray, ODRecord, ODVariable,
)
from canopen.sdo import SdoAbortedError

EDS = Path(__file__).resolve().parents[2] / "fixtures" / "drives" / "cia402_slave.eds"

BASE_OBJECTS = {  # index: (type, access)
    0x1017: (UNSIGNED16, "rw"), 0x603F: (UNSIGNED16, "ro"), 0x6040: (UNSIGNED16, "rw"), 0x6041: (UNSIGNED16, "ro"),
    0x605A: (INTEGER16, "rw"), 0x6060: (INTEGER8, "rw"), 0x6061: (INTEGER8, "ro"), 0x6064: (INTEGER32, "ro"),
    0x6065: (UNSIGNED32, "rw"), 0x6067: (UNSIGNED32, "rw"), 0x6007: (INTEGER16, "rw"),
    0x606C: (INTEGER32, "ro"), 0x607A: (INTEGER32, "rw"), 0x607C: (INTEGER32, "rw"), 0x6081: (UNSIGNED32, "rw"),
    0x6083: (UNSIGNED32, "rw"), 0x6084: (UNSIGNED32, "rw"), 0x6085: (UNSIGNED32, "rw"), 0x6098: (INTEGER8, "rw"),
    0x609A: (UNSIGNED32, "rw"), 0x60FF: (INTEGER32, "rw"),
}
OPTIONAL_OBJECTS = {0x6066: (UNSIGNED16, "rw"), 0x6068: (UNSIGNED16, "rw"), 0x60A8: (UNSIGNED32, "rw"),
                    0x60A9: (UNSIGNED32, "rw"), 0x60AA: (UNSIGNED32, "rw"), 0x60F2: (UNSIGNED16, "rw")}
OPTIONAL_RECORDS = {0x607B: INTEGER32, 0x608F: UNSIGNED32, 0x6091: UNSIGNED32, 0x6092: UNSIGNED32}  # subs 1, 2
READ_ONLY = 0x06010002


def _var(name, index, sub, data_type, access="rw", default=0):
    var = ODVariable(name, index, sub)
    var.data_type, var.access_type, var.default = data_type, access, default
    return var


def dictionary(static: bool, optional: tuple[int, ...], node_id: int) -> canopen.ObjectDictionary:
    if static:
        od = canopen.import_od(str(EDS), node_id)
    else:
        od = canopen.ObjectDictionary()
        for base in (0x1400, 0x1600, 0x1800, 0x1A00):
            for n in range(4):
                record = ODRecord(f"pdo 0x{base + n:04X}", base + n)
                for sub in (range(3) if base in (0x1400, 0x1800) else range(9)):
                    small = sub == 0 or (sub == 2 and base in (0x1400, 0x1800))
                    record.add_member(_var(f"sub{sub}", base + n, sub, UNSIGNED8 if small else UNSIGNED32))
                od.add_object(record)
    objects = dict(BASE_OBJECTS)
    objects.update({index: OPTIONAL_OBJECTS[index] for index in optional if index in OPTIONAL_OBJECTS})
    for index, (data_type, access) in objects.items():
        if index not in od:
            od.add_object(_var(f"0x{index:04X}", index, 0, data_type, access))
    for index in optional:
        if index in OPTIONAL_RECORDS and index not in od:
            record = ODRecord(f"0x{index:04X}", index)
            record.add_member(_var("sub0", index, 0, UNSIGNED8, "ro", 2))
            for sub in (1, 2):
                record.add_member(_var(f"sub{sub}", index, sub, OPTIONAL_RECORDS[index]))
            od.add_object(record)
    for index, subs in ((0x6099, 2), (0x1016, 1)):
        if index not in od:
            record = ODRecord(f"0x{index:04X}", index)
            for sub in range(subs + 1):
                record.add_member(_var(f"sub{sub}", index, sub, UNSIGNED8 if sub == 0 else UNSIGNED32, "rw", subs * (sub == 0)))
            od.add_object(record)
    return od


class StandardDrive:
    """One drive; every option is something a standard drive may do."""

    def __init__(self, network: canopen.Network, node_id: int, *, start_position: int = 0, home_offset: int = 0,
                 velocity_noise: float = 0.0, static_pdo: bool = False, velocity_unit: int | None = None,
                 optional: tuple[int, ...] = (0x6066, 0x6068), switch_at: int = 5000,
                 homing_methods: tuple[int, ...] = (*range(17, 31), 35, 37), seed: int = 0,
                 units: dict[int, int | tuple[int, int]] | None = None,
                 scales: tuple[float, float, float] = (1.0, 1.0, 1.0), modulo: bool = False,
                 velocity_stated: bool = True, od: canopen.ObjectDictionary | None = None,
                 lies: float = 1.0, fixed_range: int | None = None) -> None:
        """``units``: the unit objects (0x60A8/0x60A9/0x60AA values, 0x608F/0x6091/0x6092 ratios) the drive
        states; ``scales``: what its user units are, as user units per count (per count/s, per count/s^2);
        ``modulo``: it has 0x607B and 0x60F2; ``velocity_stated``: a drive whose velocity is in counts/s says so
        in 0x60A9 (else it states its velocity unit nowhere); ``od``: the drive's whole dictionary as its vendor's
        EDS gives it (``vendor_drive``: nothing added, an SDO for anything else aborts); ``lies``: it turns this
        many times faster than commanded and reports the commanded velocity (a broken drive); ``fixed_range``: it
        has 0x607B read-only at -fixed_range..fixed_range (its register wraps there)."""
        self.network, self.id = network, node_id
        self.static_pdo = static_pdo
        units = dict(units or {})
        self.pos_scale, self.per_count_s, self.acc_scale = scales
        if velocity_unit is not None:
            prefix = (velocity_unit >> 24) & 0xFF
            prefix = prefix - 256 if prefix >= 128 else prefix
            self.per_count_s = self.acc_scale = 60.0 / 8388608 / 10.0 ** prefix  # rev/min, 2^23 counts/rev
            units[0x60A9] = velocity_unit
        if velocity_stated and scales[1] == 1.0 and not {0x60A9, 0x6094} & set(units):
            units[0x60A9] = 0x00B50300  # increments per second
        extra = tuple(units) + ((0x607B, 0x60F2) if modulo else ())
        self.lies = lies
        od = od if od is not None else dictionary(static_pdo, optional + extra, node_id)
        if fixed_range is not None:
            record = ODRecord("Position range limit", 0x607B)
            record.add_member(_var("sub0", 0x607B, 0, UNSIGNED8, "ro", 2))
            for sub, value in ((1, -fixed_range), (2, fixed_range)):
                record.add_member(_var(f"sub{sub}", 0x607B, sub, INTEGER32, "ro", value))
            od.add_object(record)
        self.node = canopen.LocalNode(node_id, od)
        network.add_node(self.node)
        self.node.add_write_callback(self.on_write)
        self.node.add_read_callback(self.on_read)
        for index, value in units.items():
            if isinstance(value, tuple):
                self.store(index, value[0], 1)
                self.store(index, value[1], 2)
            else:
                self.store(index, value)
        self.homing_methods = homing_methods
        self.switch_at = switch_at
        self.noise = velocity_noise
        self.rng = random.Random(seed)
        self.lock = threading.RLock()
        self.p = float(start_position)  # counts, unbounded; the register is its INT32 wrap
        self.v = 0.0  # counts/s
        self.status = 0x40  # switch on disabled
        self.mode = 0
        self.target = self.p
        self.homing = None  # None, or the phase of a running homing
        self.homed = False
        self.moving = False
        self.fe_warning = False
        for index, value in ((0x607C, home_offset), (0x6098, 35)):
            if index in self.node.object_dictionary:
                self.store(index, value)
        self.last_step = time.monotonic()
        self.master_seen: float | None = None
        self.consumer: tuple[int, float] | None = None
        self.setpoints: list[int] = []
        self.rpdo: dict[int, list[tuple[int, int, int]]] = {}
        self.tpdo: list[tuple[int, int, list[tuple[int, int, int]]]] = []
        self.events: list[dict] = []
        """Event-driven TPDOs: cob, inhibit time (s), mapping, the last payload sent and when."""
        self.event_frames = 0
        network.subscribe(0, self.on_nmt)
        network.subscribe(0x80, self.on_sync)

    # --- object dictionary ---------------------------------------------------------------------
    def value(self, index: int, sub: int = 0) -> int:
        entry = self.node.object_dictionary[index]
        entry = entry[sub] if isinstance(entry, (ODRecord, ODArray)) else entry
        return entry.decode_raw(self.node.get_data(index, sub, check_readable=False))

    def store(self, index: int, value: int, sub: int = 0) -> None:
        entry = self.node.object_dictionary[index]
        entry = entry[sub] if isinstance(entry, (ODRecord, ODArray)) else entry
        self.node.data_store.setdefault(index, {})[sub] = entry.encode_raw(value)

    def on_read(self, index, subindex, od):
        if index == 0x6041:
            return self.statusword()
        if index == 0x6064:
            return self.register()
        if index == 0x606C:
            noisy = self.v * (1.0 + self.rng.gauss(0.0, self.noise)) if self.noise else self.v
            return round(noisy * self.per_count_s)
        if index == 0x6061:
            return self.mode
        if index == 0x1013:  # high-resolution time stamp of the last SYNC (its own clock), microseconds
            return round(self.last_step * 1e6) & 0xFFFFFFFF
        return None

    def on_write(self, index, subindex, od, data) -> None:
        if self.static_pdo and 0x1600 <= index <= 0x1A03 and (index < 0x1800 or index >= 0x1A00):
            raise SdoAbortedError(READ_ONLY)  # static mapping: the mapping objects are read-only
        value = od.decode_raw(data)
        with self.lock:
            if index == 0x6098 and value not in self.homing_methods:
                raise SdoAbortedError(0x06090030)  # value range exceeded
            if index == 0x1016 and subindex == 1:
                self.consumer = ((value >> 16) & 0x7F, (value & 0xFFFF) / 1000.0) if value & 0xFFFF else None
                self.master_seen = None
                if self.consumer:
                    self.network.subscribe(0x700 + self.consumer[0], self.on_master_heartbeat)
            if index == 0x6060:
                self.mode = value
            if index == 0x6040:
                self.node.data_store.setdefault(index, {})[0] = bytes(data)
                self.controlword(value)

    def on_master_heartbeat(self, can_id, data, timestamp) -> None:
        self.master_seen = time.monotonic()

    def span(self) -> tuple[int, int] | None:
        """The position range limit (min, max) when set: position actual and targets wrap within it."""
        if 0x607B not in self.node.object_dictionary:
            return None
        low, high = self.value(0x607B, 1), self.value(0x607B, 2)
        return (low, high) if high > low else None

    def register(self) -> int:
        """Position actual 0x6064 in user units: INT32 wrap, or modulo the position range limit."""
        value = round(self.p * self.pos_scale)
        limits = self.span()
        if limits is None:
            return wrap(value)
        return limits[0] + (value - limits[0]) % (limits[1] - limits[0])

    def distance(self, value: int) -> float:
        """Counts to go for a target 0x607A: linear, or on a modulo axis as the 0x60F2 rotary bits say."""
        register, limits = self.register(), self.span()
        if limits is None:
            return (value - register) / self.pos_scale
        span = limits[1] - limits[0]
        rotary = (self.value(0x60F2) >> 6) & 3 if 0x60F2 in self.node.object_dictionary else 0
        go = {0: value - register, 1: -((register - value) % span), 2: (value - register) % span,
              3: (value - register + span // 2) % span - span // 2}[rotary]
        return go / self.pos_scale

    # --- NMT and PDOs ----------------------------------------------------------------------------
    def on_nmt(self, can_id, data, timestamp) -> None:
        command, target = data[0], data[1]
        if target not in (0, self.id):
            return
        if command in (0x81, 0x82):
            self.node.nmt.state = "INITIALISING"
            self.network.send_message(0x700 + self.id, [0])
            self.node.nmt.state = "PRE-OPERATIONAL"
            for index in (0x1400, 0x1401, 0x1402, 0x1403, 0x1800, 0x1801, 0x1802, 0x1803, 0x1016):
                self.node.data_store.pop(index, None)
            self.consumer = None
        elif command == 0x01:
            self.node.nmt.state = "OPERATIONAL"
            self.rpdo, self.tpdo, self.events = {}, [], []
            for n in range(4):
                if 0x1400 + n not in self.node.object_dictionary or 0x1800 + n not in self.node.object_dictionary:
                    continue  # a drive with fewer PDOs
                cob = self.value(0x1400 + n, 1)
                if not cob & 1 << 31:
                    self.rpdo[cob & 0x7FF] = self.mapping(0x1600 + n)
                    self.network.subscribe(cob & 0x7FF, self.on_rpdo)
                cob = self.value(0x1800 + n, 1)
                if not cob & 1 << 31 and 1 <= self.value(0x1800 + n, 2) <= 240:
                    self.tpdo.append((cob & 0x7FF, self.value(0x1800 + n, 2), self.mapping(0x1A00 + n)))
                elif not cob & 1 << 31 and self.value(0x1800 + n, 2) in (254, 255):
                    inhibit = self.value(0x1800 + n, 3) / 10_000 if 3 in self.node.object_dictionary[0x1800 + n] else 0.0
                    self.events.append({"cob": cob & 0x7FF, "inhibit": inhibit, "map": self.mapping(0x1A00 + n),
                                        "sent": None, "at": -math.inf})
        elif command == 0x80:
            self.node.nmt.state = "PRE-OPERATIONAL"
        elif command == 0x02:
            self.node.nmt.state = "STOPPED"

    def mapping(self, index: int) -> list[tuple[int, int, int]]:
        entries = [self.value(index, sub) for sub in range(1, self.value(index, 0) + 1)]
        return [(e >> 16, (e >> 8) & 0xFF, (e & 0xFF) // 8) for e in entries]

    def on_rpdo(self, can_id, data, timestamp) -> None:
        if self.node.nmt.state != "OPERATIONAL" or can_id not in self.rpdo:
            return
        offset, word = 0, None
        with self.lock:
            for index, sub, size in self.rpdo[can_id]:
                chunk = bytes(data[offset:offset + size])
                offset += size
                self.node.data_store.setdefault(index, {})[sub] = chunk
                if index == 0x6040:
                    word = struct.unpack("<H", chunk)[0]
                elif index == 0x6060:
                    self.mode = struct.unpack("<b", chunk)[0]
            if word is not None:
                self.controlword(word)
        self.send_events()

    def send_events(self) -> None:
        """Event-driven TPDOs: sent when their data change, at most once per inhibit time."""
        if self.node.nmt.state != "OPERATIONAL":
            return
        now = time.monotonic()
        for event in self.events:
            payload = b"".join(self.node.get_data(i, s)[:size] for i, s, size in event["map"])
            if payload != event["sent"] and now - event["at"] >= event["inhibit"]:
                event["sent"], event["at"] = payload, now
                self.event_frames += 1
                self.network.send_message(event["cob"], payload)

    def on_sync(self, can_id, data, timestamp) -> None:
        with self.lock:
            self.step()
        if self.node.nmt.state != "OPERATIONAL":
            return
        for cob, _, entries in self.tpdo:
            payload = b"".join(self.node.get_data(i, s)[:size] for i, s, size in entries)
            self.network.send_message(cob, payload)
        self.send_events()

    # --- CiA 402 ---------------------------------------------------------------------------------
    def statusword(self) -> int:
        word = self.status | 0x0200
        if self.status & 0x6F == 0x27:
            if self.mode == 1:
                word |= (0x1000 if self.ack else 0) | (0x0400 if not self.moving else 0) | (0x2000 if self.fe_warning else 0)
            elif self.mode == 3:
                word |= 0x0400 if abs(self.v - self.value(0x60FF) / self.per_count_s) < 1.0 else 0
            elif self.mode == 6:
                word |= (0x1400 if self.homed else 0)
        return word

    ack = False

    def controlword(self, word: int) -> None:
        state = self.status & 0x6F
        rising = word & ~getattr(self, "_last_word", 0)
        self._last_word = word
        if word & 0x82 == 0:
            self.status = 0x40
        elif word & 0x86 == 0x02:
            self.quick_stop()
        elif word & 0x87 == 0x06:
            self.status = 0x21
        elif word & 0x8F == 0x07 and state in (0x21, 0x27):
            self.status = 0x23
        elif word & 0x8F == 0x0F and state in (0x23, 0x27, 0x07):
            if state == 0x23:
                self.target = self.p
            self.status = 0x27
        if self.status & 0x6F != 0x27:
            return
        if self.mode == 1 and rising & 0x10:
            value = self.value(0x607A)
            self.setpoints.append(value)
            if word & 0x40:  # relative (CiA 402, 0x60F2 bits 0-1 = 00): to the preceding target
                self.target += value / self.pos_scale
            else:
                self.target = self.p + self.distance(value)
            self.moving, self.ack = True, True
        if not word & 0x10:
            self.ack = False
        if self.mode == 6 and rising & 0x10:
            self.homed = False
            self.homing = "switch" if self.value(0x6098) < 31 else "here"

    def quick_stop(self) -> None:
        self.v, self.moving, self.homing = 0.0, False, None  # stops at once, then switch on disabled
        self.target = self.p
        self.status = 0x40

    def step(self) -> None:
        now = time.monotonic()
        dt, self.last_step = now - self.last_step, now
        if self.consumer and self.master_seen is not None and now - self.master_seen > self.consumer[1]:
            self.master_seen = None  # abort connection option 0x6007: 3 = quick stop
            self.node.emcy.send(0x8130, 0x11)
            if self.value(0x6007) == 3:
                self.quick_stop()
        if self.status & 0x6F != 0x27:
            self.v = 0.0
            return
        if self.mode == 1 and self.moving:
            speed = self.value(0x6081) / self.per_count_s
            distance = self.target - self.p
            if abs(distance) <= speed * dt:
                self.p, self.v, self.moving = self.target, 0.0, False
            else:
                self.v = math.copysign(speed, distance)
                self.p += self.v * dt * self.lies
        elif self.mode == 3:
            goal = self.value(0x60FF) / self.per_count_s
            accel = self.value(0x6083) / self.acc_scale
            change = max(-accel * dt, min(accel * dt, goal - self.v))
            self.p += (self.v + change / 2.0) * dt * self.lies
            self.v += change
        elif self.mode == 6 and self.homing == "here":
            self.p, self.homing, self.homed = self.value(0x607C) / self.pos_scale, None, True
        elif self.mode == 6 and self.homing == "switch":
            speed = self.value(0x6099, 1) / self.per_count_s
            if self.p < self.switch_at:
                self.v = speed
                self.p = min(self.p + speed * dt, float(self.switch_at))
            else:  # the switch edge is the home position: position actual becomes the home offset
                self.p, self.v, self.homing, self.homed = self.value(0x607C) / self.pos_scale, 0.0, None, True
                self.target = self.p
        else:
            self.v = 0.0


def wrap(value: int) -> int:
    return ((int(value) + 2**31) % 2**32) - 2**31
