"""Setting a CiA 402 drive up at connect, as a lab has it: every choice a station key, nothing assumed.

- Optional objects (0x6066 following-error time-out, 0x6068 position window time, 0x60A4 jerk,
  0x607C home offset, the unit objects and the factor group, 0x60F2 positioning option, 0x607B
  position range limit) are probed over SDO; a drive without one is met without it, and a drive
  whose value the master cannot honour is refused naming the object and the value.
- Continuous axes: the drive's own modulo positioning (0x607B = one revolution, 0x60F2 rotary bits
  "shortest way") where it has both objects, otherwise targets relative to its actual position
  (``positioning`` = "auto", "modulo" or "relative"; the choice is made and checked here).
- PDO mapping: ``pdo_mapping = "write"`` writes the bench's mapping; ``"static"`` reads the drive's
  (its EDS named by ``eds`` is the expected one), verifies that it carries what the master needs and
  only enables the PDOs used, event-driven ones as they are (with an inhibit time).
- Drive-side supervision of the master: consumer heartbeat 0x1016 on the master's heartbeat and the
  abort connection option 0x6007, so a dead bench or a cut bus stops the table on its own.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import canopen
from canopen.sdo import SdoAbortedError, SdoCommunicationError

from bench.station.model import QUICK_STOP_DECEL_FACTOR
from bench.turntable import cia402 as c
from bench.turntable.commissioning import (
    MAX_PROFILE_VELOCITY, Description, identity, missing, resolution_problems,
)
from bench.turntable.units import DriveUnits, StatedUnits, drive_units

if TYPE_CHECKING:
    from bench.turntable.axis import Axis


ROTARY_BITS = 0x00C0
"""0x60F2 bits 6-7, rotary axis: 00 linear (within 0x607B if set), 11 the shortest way within 0x607B."""
SHORTEST_WAY = 0x00C0

EVENT_DRIVEN = (254, 255)
"""TPDO transmission types sent on the drive's own events (CiA 301), not on SYNC."""

WRITTEN_TPDOS = {1: [c.STATUSWORD, c.POSITION_ACTUAL, c.MODE_DISPLAY], 2: [c.VELOCITY_ACTUAL]}
WRITTEN_RPDOS = {1: [c.CONTROLWORD, c.TARGET_POSITION], 2: [c.TARGET_VELOCITY]}


class DriveSetup:
    """One drive's configuration and what it showed: its units, its PDOs, the objects it lacks."""

    def __init__(self, axis: Axis) -> None:
        self.axis = axis
        self.units = DriveUnits()
        self.position_rpdo = axis.node.rpdo[1]
        self.velocity_rpdo = axis.node.rpdo[2]
        self.last_tpdo = axis.node.tpdo[2].predefined_cob_id
        """COB-ID of the synchronous TPDO that completes a cycle's sample."""
        self.absent: list[str] = []
        """Optional objects the drive does not have, for the log and the status."""
        self.time_stamped = False
        """TPDO 2 carries the drive's 0x1013 time stamp: station time can come from the drive's clock."""
        self.register_range: tuple[int, int] | None = None
        """A fixed (read-only) 0x607B range the register wraps at (min, max), None: INT32 or modulo."""
        self.modulus: int | None = None
        """Modulo positioning: the drive's position range (0x607B max - min, position units) is one
        revolution and it takes the shortest way to a target; None: linear, targets relative."""
        self.description = Description(axis.probe)
        """What the drive has (its EDS/DCF, or probed), set at each connect."""
        self.identity: dict = {}
        """0x1018 (vendor_id, product_code, revision, serial) and the EDS/DCF it was described by (its SHA-256),
        read at each connect: what the record keeps of the drive."""
        self.written: list[str] = []
        """Objects written at connect, for the record."""
        self.read_only: list[str] = []
        """Optional objects the drive has read-only, with the value read (never written)."""
        self.decelerates = True
        """The drive has a writable 0x6084 profile deceleration (else it decelerates with 0x6083)."""
        self.interpolation_rpdo = None
        """The RPDO carrying 0x60C1:1 (interpolated position set-points), None when the drive has no
        interpolated position mode (trajectories are then refused, naming it)."""
        self.ip_buffer_size: int | None = None
        """Set-points the drive's interpolation FIFO holds (0x60C4:1 maximum buffer size): a trajectory keeps
        fewer than that in it (:meth:`_interpolation_fifo`). None where the drive has mode 7 but neither it nor the
        station file states its FIFO: trajectories are then refused."""

    def configure(self) -> None:
        a, cfg = self.axis, self.axis.config
        self.absent, self.written, self.read_only = [], [], []
        self.time_stamped = False
        self.description = Description.of(cfg, a.probe)
        self.identity = {**identity(self.description), "description": self.description.source,
                         "digest": self.description.digest}
        problems = missing(self.description, cfg, a.master.station.turntable)
        if problems:
            raise self._refuse("; ".join(problems))
        self._units()
        self._positioning()
        position = self.units.position_value
        self._write(c.HEARTBEAT_TIME, round(a.master.heartbeat_period * 1000))
        self._supervision()
        self._optional(c.QUICK_STOP_OPTION, 2)  # quick-stop ramp, then switch on disabled
        self._optional(c.FOLLOWING_ERROR_WINDOW, position(a.counts(cfg.following_error_window)))
        a.fe_timeout_on_drive = self._optional(c.FOLLOWING_ERROR_TIMEOUT, round(cfg.following_error_timeout * 1000))
        self._optional(c.POSITION_WINDOW, max(1, position(a.counts(cfg.position_window))))
        self._optional(c.POSITION_WINDOW_TIME, 0)  # the master does the settle timing itself
        self.decelerates = self.description.has(c.PROFILE_DECELERATION) and \
            self.description.writable(c.PROFILE_DECELERATION)  # absent: the drive decelerates with 0x6083
        if not self.decelerates:
            self.absent.append(f"0x{c.PROFILE_DECELERATION:04X}")
        a._profile = None
        a.set_profile(cfg.max_rate, cfg.max_accel)
        self._optional(c.QUICK_STOP_DECELERATION,
                       self.units.acceleration_value(a.counts(QUICK_STOP_DECEL_FACTOR * cfg.max_accel)))
        self._optional(MAX_PROFILE_VELOCITY, abs(self.units.velocity_value(a.counts(cfg.max_rate))))
        self._homing()
        if cfg.max_jerk is not None:
            self._optional(c.PROFILE_JERK, self.units.acceleration_value(a.counts(cfg.max_jerk)), 1)
        if cfg.pdo_mapping == "static":
            self._static_pdos()
        else:
            self._written_pdos()
        self.ip_buffer_size = None if self.interpolation_rpdo is None else self._interpolation_fifo()
        a.master.recorder.mark(f"axis {a.name}: {self.summary()}")  # the choices made, in the record

    def summary(self) -> str:
        """What connect chose and found: units, positioning, mapping, absent objects."""
        positioning = "linear, relative targets" if self.modulus is None else f"modulo {self.modulus} per revolution"
        fifo = "" if self.ip_buffer_size is None else f"; interpolation FIFO {self.ip_buffer_size} set-points"
        read_only = "" if not self.read_only else f"; read-only {', '.join(self.read_only)}"
        return (f"units {self.units.description}; positioning {positioning}; PDO mapping "
                f"{self.axis.config.pdo_mapping}{fifo}; absent {', '.join(self.absent) or 'none'}{read_only}; "
                f"described by {self.description.source}"
                + (f" (sha256 {self.description.digest})" if self.description.digest else "")
                + "; identity " + ", ".join(f"{k} {'-' if v is None else f'0x{v:08X}'}" for k, v in self.identity.items()
                                            if k in ("vendor_id", "product_code", "revision", "serial")))

    # --- probing ---------------------------------------------------------------------------------
    def _write(self, index: int, value: int, subindex: int | None = None) -> None:
        """Write an object the drive has (the description says so), and note it for the record."""
        self.axis.write(index, value, subindex)
        self.description.forget(index, subindex)
        self.written.append(_name(index, subindex))

    def _optional(self, index: int, value: int, subindex: int | None = None) -> bool:
        """Write an optional object where the drive has it and it is writable (a read-only one is read and
        noted, never written); True if written."""
        if not self.description.has(index, subindex):
            self.absent.append(_name(index, subindex))
            return False
        if not self.description.writable(index, subindex):
            self.read_only.append(f"{_name(index, subindex)} = {self.description.value(index, subindex)}")
            return False
        self._write(index, value, subindex)
        return True

    def _refuse(self, what: str):
        return self.axis.master.fail(self.axis.name, what)

    def _units(self) -> None:
        a, cfg = self.axis, self.axis.config
        stated = StatedUnits(cfg.position_unit, cfg.velocity_unit, cfg.acceleration_unit)
        try:
            self.units = drive_units(self.description.value, cfg.counts_per_rev, stated)
        except ValueError as exc:
            raise self._refuse(f"drive units not honoured: {exc}") from None
        step = 1.0 / self.units.position  # counts per position unit
        if step / 2.0 > a.counts(cfg.position_window):
            hint = (f"; set the feed constant 0x6092 to {cfg.counts_per_rev}:1 (increments per revolution) in the "
                    "drive, or state its position unit" if self.units.sources[0].startswith("0x6092") else "")
            raise self._refuse(f"the drive's position unit ({self.units.description.split(',')[0]}, {step:.4g} "
                               f"counts) is too coarse for the position window ({a.counts(cfg.position_window)} "
                               f"counts): a target could never settle{hint}")
        for problem in resolution_problems(self.units, cfg):
            raise self._refuse(problem)

    def _positioning(self) -> None:
        """Modulo where asked for (or, with "auto", on a continuous axis whose drive has 0x60F2 and a writable
        0x607B), else linear with relative targets; either way written and read back. A read-only 0x607B is
        read: a fixed range is where the register wraps (the master counts the turns across it)."""
        a, cfg, d = self.axis, self.axis.config, self.description
        option = d.value(c.POSITIONING_OPTION) if d.has(c.POSITIONING_OPTION) else None
        limits = d.value(c.POSITION_RANGE_LIMIT, 1) if d.has(c.POSITION_RANGE_LIMIT, 1) else None
        fixed = limits is not None and not (d.writable(c.POSITION_RANGE_LIMIT, 1) and d.writable(c.POSITION_RANGE_LIMIT, 2))
        per_rev = self.units.position * cfg.counts_per_rev
        span = round(per_rev)
        whole = math.isclose(per_rev, span, rel_tol=0.0, abs_tol=1e-6)
        capable = option is not None and limits is not None and not fixed and whole
        modulo = cfg.positioning == "modulo" or (cfg.positioning == "auto" and cfg.continuous and capable)
        self.modulus, self.register_range = None, None
        if modulo:
            if option is None or limits is None or fixed:
                lacks = " and ".join(name for name, value in (("0x60F2", option), ("0x607B", limits)) if value is None)
                raise self._refuse(f'positioning = "modulo" needs the positioning option code 0x60F2 and a writable '
                                   f"position range limit 0x607B; the drive {'has 0x607B read-only' if fixed else ''}"
                                   f'{"lacks " + lacks if lacks else ""} (use "relative": targets relative to the '
                                   "actual position)")
            if not whole:
                raise self._refuse(f'positioning = "modulo" needs a whole number of position units per '
                                   f"revolution for 0x607B; the drive's unit gives {per_rev:.9g}")
            self._set_range(0, span)
            self._set_option((option & ~ROTARY_BITS) | SHORTEST_WAY)
            self.modulus = span
            return
        if option is not None and option & ROTARY_BITS:
            if not d.writable(c.POSITIONING_OPTION):
                raise self._refuse(f"positioning option code 0x60F2 = 0x{option:04X} is read-only with its rotary "
                                   "bits set: the drive positions modulo, which the bench cannot turn off")
            self._set_option(option & ~ROTARY_BITS)
        if limits is not None:
            self._linear_range(limits, fixed)

    def _linear_range(self, low: int, fixed: bool) -> None:
        """No wrap inside the drive (0x607B = 0/0, written); a fixed range is read and accepted where the
        axis's travel lies inside it (the register then wraps at its ends)."""
        a, cfg, d = self.axis, self.axis.config, self.description
        high = d.value(c.POSITION_RANGE_LIMIT, 2) or 0
        if not fixed and (low, high) != (0, 0):  # no wrap inside the drive: the master counts the turns
            fixed = not a.try_write(c.POSITION_RANGE_LIMIT, 0, 1)  # probed: read-only only shows on a write
            if not fixed:
                self._set_range(0, 0)
        if not fixed:
            return
        self.read_only.append(f"0x607B = {low}..{high}")
        if (low, high) in ((0, 0), (-2**31, 2**31 - 1)):
            return
        if high <= low:
            raise self._refuse(f"position range limit 0x607B is read-only at {low}..{high}: not a range")
        self.register_range = (low, high)
        if cfg.travel is not None:
            ends = [self.units.position_value(a.counts(end)) for end in cfg.travel]
            if not low <= min(ends) <= max(ends) <= high:
                raise self._refuse(f"position range limit 0x607B is read-only at {low}..{high} and the travel "
                                   f"({ends[0]}..{ends[1]} in position units) leaves it: the register would wrap "
                                   "inside the travel")

    def _set_range(self, low: int, high: int) -> None:
        a = self.axis
        a.write(c.POSITION_RANGE_LIMIT, low, 1)
        a.write(c.POSITION_RANGE_LIMIT, high, 2)
        shown = (a.read(c.POSITION_RANGE_LIMIT, 1), a.read(c.POSITION_RANGE_LIMIT, 2))
        if shown != (low, high):
            raise self._refuse(f"position range limit 0x607B written as {low}..{high}, the drive shows "
                               f"{shown[0]}..{shown[1]}")

    def _set_option(self, value: int) -> None:
        self.axis.write(c.POSITIONING_OPTION, value)
        shown = self.axis.read(c.POSITIONING_OPTION)
        if shown & ROTARY_BITS != value & ROTARY_BITS:
            raise self._refuse(f"positioning option code 0x60F2 written as 0x{value:04X}, the drive shows "
                               f"0x{shown:04X}")

    def wrap(self, delta: int) -> int:
        """A change of the drive's position register, as the distance it stands for (its register wraps at
        INT32, at its modulo range, or at a fixed read-only range, read as max = min)."""
        span = self.modulus or (None if self.register_range is None else self.register_range[1] - self.register_range[0])
        if span is None:
            return c.wrap_int32(delta)
        half = span // 2
        return (delta + half) % span - half

    def _supervision(self) -> None:
        """0x6007 and 0x1016:1 where the drive has both (:func:`missing` refused a drive without them when the
        station requires them)."""
        a, tt, d = self.axis, self.axis.master.station.turntable, self.description
        if tt.drive_supervision <= 0:
            return
        entry = tt.master_node_id << 16 | round(tt.drive_supervision * 1000)
        if not (d.has(c.CONSUMER_HEARTBEAT, 1) and d.has(c.ABORT_CONNECTION)):
            self.absent += [_name(i, s) for i, s in ((c.CONSUMER_HEARTBEAT, 1), (c.ABORT_CONNECTION, None))
                            if not d.has(i, s)]
            return
        self._write(c.ABORT_CONNECTION, tt.abort_connection)
        self._write(c.CONSUMER_HEARTBEAT, entry, 1)
        a.supervised = True

    def _homing(self) -> None:
        a, cfg = self.axis, self.axis.config
        try:
            with a._sdo_lock:
                a.node.sdo[c.HOMING_METHOD].raw = cfg.homing_method
        except SdoAbortedError as exc:
            raise self._refuse(f"the drive refuses homing method {cfg.homing_method} (0x6098): {exc}") from None
        except SdoCommunicationError as exc:
            raise self._refuse(f"SDO time-out writing 0x6098 ({exc})") from None
        self.written.append(_name(c.HOMING_METHOD, None))
        speed = self.units.velocity_value(a.counts(cfg.homing_rate))
        self._optional(c.HOMING_SPEEDS, speed, 1)  # search for switch (required where the method searches)
        self._optional(c.HOMING_SPEEDS, speed, 2)  # search for zero (index pulse / switch edge)
        self._optional(c.HOMING_ACCELERATION, self.units.acceleration_value(a.counts(cfg.max_accel)))
        if cfg.home_offset is not None and self.description.writable(c.HOME_OFFSET):
            self._write(c.HOME_OFFSET, self.units.position_value(cfg.home_offset))
            a.home_offset = cfg.home_offset
        else:
            stored = self.description.value(c.HOME_OFFSET)
            if not self.description.has(c.HOME_OFFSET):
                self.absent.append(_name(c.HOME_OFFSET, None))
            if cfg.home_offset is not None and self.units.position_counts(stored or 0) != cfg.home_offset:
                raise self._refuse(f"home offset 0x607C is read-only at {stored}; the station's home_offset_counts "
                                   f"is {cfg.home_offset} (leave it out to use the drive's)")
            a.home_offset = self.units.position_counts(stored or 0)
        value = self.units.position_value(a.home_offset)
        if self.modulus is not None and not 0 <= value < self.modulus:
            raise self._refuse(f"home offset 0x607C = {value} lies outside the modulo range 0 ... {self.modulus} "
                               "(0x607B): homing could never settle there")

    def _interpolation_fifo(self) -> int | None:
        """0x60C4:1 maximum buffer size, or the station file's ``interpolation_fifo`` where the drive does not state
        it (the smaller where both do: a point sent to a full FIFO is lost); None where neither says."""
        stated = self.description.value(c.IP_BUFFER, 1)
        if stated is None:
            self.absent.append(f"0x{c.IP_BUFFER:04X}:1")
        known = [n for n in (stated, self.axis.config.interpolation_fifo) if n is not None]
        return min(known) if known else None

    # --- PDOs ------------------------------------------------------------------------------------
    def _written_pdos(self) -> None:
        """The bench's mapping, laid into the PDOs the drive has, each within its number of mapping entries (an
        EDS may give a PDO fewer than eight) and 64 bits: the sample's objects in order over the TPDOs, each RPDO's
        group (controlword + target position together) into the next RPDO that holds it."""
        a = self.axis
        self.time_stamped = a.master.pacing.drive_time or (
            a.master.station.turntable.drive_time_stamps and self.description.value(c.TIME_STAMP) is not None
            and self.description.mappable(c.TIME_STAMP))
        sample = [*WRITTEN_TPDOS[1], *WRITTEN_TPDOS[2]] + ([c.TIME_STAMP] if self.time_stamped else [])
        tpdos = self._layout(a.node.tpdo, [[entry] for entry in sample], 0x1A00)
        groups = [WRITTEN_RPDOS[1], WRITTEN_RPDOS[2]]
        rpdos = None
        if self.description.has(c.IP_DATA_RECORD, 1) and self.description.mappable(c.IP_DATA_RECORD, 1):
            rpdos = self._layout(a.node.rpdo, groups + [[(c.IP_DATA_RECORD, 1)]], 0x1600, whole=True)
        interpolates = rpdos is not None  # optional: mode 7 only where the drive has it and an RPDO for it
        rpdos = rpdos or self._layout(a.node.rpdo, groups, 0x1600, whole=True)
        if tpdos is None or rpdos is None:
            raise self._refuse(f"the drive's PDOs cannot hold the bench's mapping ({_describe_capacity(self)}): set "
                               'pdo_mapping = "static" if its own mapping carries what the bench needs')
        self._write_map(a.node.tpdo, tpdos, 1)
        self._write_map(a.node.rpdo, rpdos, 255)
        numbers = sorted(rpdos)
        self.position_rpdo, self.velocity_rpdo = a.node.rpdo[numbers[0]], a.node.rpdo[numbers[1]]
        self.interpolation_rpdo = a.node.rpdo[numbers[2]] if interpolates else None
        self.last_tpdo = a.node.tpdo[max(tpdos)].cob_id

    def _capacity(self, mapping_index: int) -> int:
        """Mapping entries a PDO holds: the EDS's sub-indices of its mapping record, 8 where probed; 0 if absent."""
        if not self.description.has(mapping_index - 0x200, 1):
            return 0
        record = self.description.od[mapping_index] if self.description.od is not None else None
        return 8 if record is None else min(8, max(record.subindices))

    def _layout(self, pdos, groups: list[list], mapping_base: int, whole: bool = False) -> dict[int, list] | None:
        """PDO number -> entries: ``groups`` in order, a group kept in one PDO when ``whole`` (else spread);
        None if they do not fit."""
        layout: dict[int, list] = {}
        numbers = iter(sorted(pdos.map))
        number, room, bits = None, 0, 0
        for group in groups:
            size = sum(self._bits(entry) for entry in group)
            while number is None or len(group) > room or bits + size > 64 or (whole and number in layout):
                number = next(numbers, None)
                if number is None:
                    return None
                room, bits = self._capacity(mapping_base + number - 1), 0
            layout.setdefault(number, []).extend(group)
            room, bits = room - len(group), bits + size
        return layout

    def _bits(self, entry) -> int:
        index, sub = entry if isinstance(entry, tuple) else (entry, None)
        node = self.axis.node.sdo[index] if sub is None else self.axis.node.sdo[index][sub]
        return len(node.od.encode_raw(0)) * 8

    def _write_map(self, pdos, layout: dict[int, list[int | tuple[int, int]]], trans_type: int) -> None:
        for number, pdo in pdos.map.items():
            if not self.description.has(pdo.com_record.od.index, 1):
                continue  # a PDO the drive does not have (its EDS says so)
            pdo.clear()
            pdo.cob_id = pdo.predefined_cob_id
            pdo.enabled = number in layout
            pdo.trans_type = trans_type
            for entry in layout.get(number, []):
                pdo.add_variable(*(entry if isinstance(entry, tuple) else (entry,)))
            if not layout.get(number) and self._capacity(pdo.map_array.od.index) == 0:
                continue
            self.axis._sdo(pdo.save, f"mapping PDO 0x{pdo.cob_id:03X}")

    def _static_pdos(self) -> None:
        """Read the drive's own mapping, check it against its EDS, enable the PDOs the master uses."""
        a, cfg = self.axis, self.axis.config
        for pdos in (a.node.tpdo, a.node.rpdo):
            for pdo in pdos.map.values():
                a._sdo(pdo.read, f"reading PDO configuration 0x{pdo.com_record.od.index:04X}")
        if cfg.eds is not None:
            self._check_against_eds(cfg.eds)
        tpdos = [pdo for pdo in a.node.tpdo.map.values() if _carries(pdo, c.STATUSWORD, c.POSITION_ACTUAL)
                 or _carries(pdo, c.MODE_DISPLAY) or _carries(pdo, c.VELOCITY_ACTUAL)]
        needed = {c.STATUSWORD, c.POSITION_ACTUAL, c.MODE_DISPLAY}
        carried = {var.index for pdo in tpdos for var in pdo.map}
        position = next((p for p in a.node.rpdo.map.values() if _carries(p, c.CONTROLWORD, c.TARGET_POSITION)), None)
        velocity = next((p for p in a.node.rpdo.map.values() if _carries(p, c.TARGET_VELOCITY)), None)
        if not needed <= carried or position is None or velocity is None:
            raise self._refuse("static PDO mapping lacks what the master needs (TPDOs with 0x6041, 0x6064, "
                               "0x6061; an RPDO with 0x6040 + 0x607A; one with 0x60FF): drive maps "
                               + _describe(a.node))
        events = [p for p in tpdos if p.trans_type in EVENT_DRIVEN
                  and not (_carries(p, c.POSITION_ACTUAL) or _carries(p, c.MODE_DISPLAY))]
        synchronous = [p for p in tpdos if p not in events]
        for pdo in synchronous + [position, velocity]:
            self._enable(pdo, sync=pdo in synchronous)
        for pdo in events:  # statusword and velocity as the drive sends them, on its events
            self._enable(pdo, sync=False, inhibit=a.master.sync_period)
        self.position_rpdo, self.velocity_rpdo = position, velocity
        self.interpolation_rpdo = next((p for p in a.node.rpdo.map.values() if _carries(p, c.IP_DATA_RECORD)), None)
        if self.interpolation_rpdo is not None:
            self._enable(self.interpolation_rpdo, sync=False)
        self.last_tpdo = max(synchronous, key=lambda p: p.com_record.od.index).cob_id

    def _enable(self, pdo, *, sync: bool, inhibit: float | None = None) -> None:
        """Communication parameters only (the mapping is the drive's): SYNC for a TPDO of the sample, an
        inhibit time (0x18xx:3, where the drive takes one) bounding an event-driven one's bus load, then
        a valid COB-ID."""
        com = pdo.com_record
        if sync and not 1 <= (pdo.trans_type or 0) <= 240:
            self.axis._sdo(lambda: setattr(com[2], "raw", 1), f"setting 0x{com.od.index:04X}:2 to SYNC")
        if inhibit is not None:
            self._optional(com.od.index, round(inhibit * 10_000), 3)
        cob = pdo.cob_id or pdo.predefined_cob_id
        self.axis._sdo(lambda: setattr(com[1], "raw", cob), f"enabling PDO 0x{cob:03X}")
        self.axis._sdo(pdo.read, f"reading PDO configuration 0x{com.od.index:04X}")

    def _check_against_eds(self, eds) -> None:
        a = self.axis
        expected = canopen.RemoteNode(a.node.id, canopen.import_od(str(eds), a.node.id))
        for kind in ("tpdo", "rpdo"):
            for number, pdo in getattr(expected, kind).map.items():
                try:
                    pdo.read(from_od=True)
                except (KeyError, AttributeError):
                    continue
                actual = getattr(a.node, kind).map[number]
                if _layout(pdo) != _layout(actual):
                    raise self._refuse(f"{kind.upper()} {number} mapping {_layout(actual)} differs from the "
                                       f"EDS {eds} ({_layout(pdo)})")


def _carries(pdo, *indices: int) -> bool:
    mapped = [var.index for var in pdo.map]
    return all(index in mapped for index in indices)


def _layout(pdo) -> list[str]:
    return [f"0x{var.index:04X}:{var.subindex}/{var.length}" for var in pdo.map]


def _describe(node) -> str:
    parts = []
    for kind in ("tpdo", "rpdo"):
        for number, pdo in getattr(node, kind).map.items():
            parts.append(f"{kind.upper()}{number}={'+'.join(_layout(pdo)) or '-'}")
    return ", ".join(parts)


def _name(index: int, subindex: int | None) -> str:
    return f"0x{index:04X}" + (f":{subindex}" if subindex is not None else "")


def _describe_capacity(setup: DriveSetup) -> str:
    return ", ".join(f"{kind}{n + 1} {setup._capacity(base + n)} entries" for kind, base in (("TPDO", 0x1A00), ("RPDO", 0x1600))
                     for n in range(4))
