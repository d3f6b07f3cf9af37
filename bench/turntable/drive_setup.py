"""Setting a CiA 402 drive up at connect, as a lab has it: every choice a station key, nothing assumed.

- Optional objects (0x6066 following-error time-out, 0x6068 position window time, 0x60A4 jerk,
  0x607C home offset, 0x60A8/0x60A9 units, 0x60F2 positioning option) are probed over SDO; a drive
  without one is met without it, and a drive whose value the master cannot honour is refused.
- PDO mapping: ``pdo_mapping = "write"`` writes the bench's mapping; ``"static"`` reads the drive's
  (its EDS named by ``eds`` is the expected one), verifies that it carries what the master needs and
  only enables the PDOs used.
- Drive-side supervision of the master: consumer heartbeat 0x1016 on the master's heartbeat and the
  abort connection option 0x6007, so a dead bench or a cut bus stops the table on its own.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import canopen
from canopen.sdo import SdoAbortedError, SdoCommunicationError

from bench.turntable import cia402 as c
from bench.turntable.units import DriveUnits, drive_units

if TYPE_CHECKING:
    from bench.turntable.axis import Axis

QUICK_STOP_DECEL_FACTOR = 2.0
"""Quick-stop deceleration as a multiple of the axis's maximum acceleration."""

ROTARY_BITS = 0x00C0
"""0x60F2 bits 6-7: rotary-axis (modulo) positioning; the bench keeps targets relative, so they must be 0."""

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
        self.interpolation_rpdo = None
        """The RPDO carrying 0x60C1:1 (interpolated position set-points), None when the drive has no
        interpolated position mode (trajectories are then refused, naming it)."""

    def configure(self) -> None:
        a, cfg = self.axis, self.axis.config
        self.absent = []
        self.time_stamped = False
        self._units()
        self._positioning()
        a.write(c.HEARTBEAT_TIME, round(a.master.heartbeat_period * 1000))
        self._supervision()
        a.write(c.QUICK_STOP_OPTION, 2)  # quick-stop ramp, then switch on disabled
        a.write(c.FOLLOWING_ERROR_WINDOW, a.counts(cfg.following_error_window))
        a.fe_timeout_on_drive = self._optional(c.FOLLOWING_ERROR_TIMEOUT, round(cfg.following_error_timeout * 1000))
        a.write(c.POSITION_WINDOW, max(1, a.counts(cfg.position_window)))
        self._optional(c.POSITION_WINDOW_TIME, 0)  # the master does the settle timing itself
        a._profile = None
        a.set_profile(cfg.max_rate, cfg.max_accel)
        a.write(c.QUICK_STOP_DECELERATION, self.units.acceleration_value(a.counts(QUICK_STOP_DECEL_FACTOR * cfg.max_accel)))
        self._homing()
        if cfg.max_jerk is not None:
            self._optional(c.PROFILE_JERK, self.units.acceleration_value(a.counts(cfg.max_jerk)), 1)
        if cfg.pdo_mapping == "static":
            self._static_pdos()
        else:
            self._written_pdos()

    # --- probing ---------------------------------------------------------------------------------
    def _optional(self, index: int, value: int, subindex: int | None = None) -> bool:
        """Write an optional object if the drive has it; True if written."""
        if self.axis.probe(index, subindex) is None:
            self.absent.append(f"0x{index:04X}" + (f":{subindex}" if subindex is not None else ""))
            return False
        self.axis.write(index, value, subindex)
        return True

    def _refuse(self, what: str):
        return self.axis.master.fail(self.axis.name, what)

    def _units(self) -> None:
        a = self.axis
        try:
            self.units = drive_units(a.probe(c.SI_UNIT_POSITION), a.probe(c.SI_UNIT_VELOCITY), a.config.counts_per_rev)
        except ValueError as exc:
            raise self._refuse(f"drive units not honoured: {exc}") from None

    def _positioning(self) -> None:
        option = self.axis.probe(c.POSITIONING_OPTION)
        if option is not None and option & ROTARY_BITS:
            raise self._refuse(f"positioning option code 0x60F2 = 0x{option:04X} selects rotary (modulo) "
                               "positioning; the bench sends targets relative to the actual position and "
                               "needs normal (linear) positioning (bits 6-7 = 0)")

    def _supervision(self) -> None:
        a, tt = self.axis, self.axis.master.station.turntable
        if tt.drive_supervision <= 0:
            return
        entry = tt.master_node_id << 16 | round(tt.drive_supervision * 1000)
        if a.probe(c.CONSUMER_HEARTBEAT, 1) is None or a.probe(c.ABORT_CONNECTION) is None:
            if tt.supervision_required:
                raise self._refuse("the drive has no consumer heartbeat 0x1016:1 or abort connection option "
                                   "0x6007, so it cannot stop by itself if the bench dies; set [turntable] "
                                   "drive_supervision_mode = \"if_supported\" to run it unsupervised")
            self.absent.append("0x1016/0x6007")
            return
        a.write(c.ABORT_CONNECTION, tt.abort_connection)
        a.write(c.CONSUMER_HEARTBEAT, entry, 1)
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
        speed = self.units.velocity_value(a.counts(cfg.homing_rate))
        a.write(c.HOMING_SPEEDS, speed, 1)  # search for switch
        a.write(c.HOMING_SPEEDS, speed, 2)  # search for zero (index pulse / switch edge)
        a.write(c.HOMING_ACCELERATION, self.units.acceleration_value(a.counts(cfg.max_accel)))
        if cfg.home_offset is not None:
            a.write(c.HOME_OFFSET, cfg.home_offset)
            a.home_offset = cfg.home_offset
        else:
            stored = a.probe(c.HOME_OFFSET)
            a.home_offset = stored or 0

    # --- PDOs ------------------------------------------------------------------------------------
    def _written_pdos(self) -> None:
        a = self.axis
        self.time_stamped = a.master.pacing.drive_time or (
            a.master.station.turntable.drive_time_stamps and a.probe(c.TIME_STAMP) is not None)
        second = [c.VELOCITY_ACTUAL, c.TIME_STAMP] if self.time_stamped else [c.VELOCITY_ACTUAL]
        self._write_map(a.node.tpdo, {1: WRITTEN_TPDOS[1], 2: second}, 1)
        interpolates = a.probe(c.IP_DATA_RECORD, 1) is not None  # optional: mode 7 only where the drive has it
        self._write_map(a.node.rpdo, {**WRITTEN_RPDOS, **({3: [(c.IP_DATA_RECORD, 1)]} if interpolates else {})}, 255)
        self.position_rpdo, self.velocity_rpdo = a.node.rpdo[1], a.node.rpdo[2]
        self.interpolation_rpdo = a.node.rpdo[3] if interpolates else None
        self.last_tpdo = a.node.tpdo[2].cob_id

    def _write_map(self, pdos, layout: dict[int, list[int | tuple[int, int]]], trans_type: int) -> None:
        for number, pdo in pdos.map.items():
            pdo.clear()
            pdo.cob_id = pdo.predefined_cob_id
            pdo.enabled = number in layout
            pdo.trans_type = trans_type
            for entry in layout.get(number, []):
                pdo.add_variable(*(entry if isinstance(entry, tuple) else (entry,)))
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
        used = [p for p in tpdos if (p.trans_type is not None and 1 <= p.trans_type <= 240)
                or not _carries(p, c.VELOCITY_ACTUAL)]
        for pdo in used + [position, velocity]:
            self._enable(pdo, sync=pdo in used)
        self.position_rpdo, self.velocity_rpdo = position, velocity
        self.interpolation_rpdo = next((p for p in a.node.rpdo.map.values() if _carries(p, c.IP_DATA_RECORD)), None)
        if self.interpolation_rpdo is not None:
            self._enable(self.interpolation_rpdo, sync=False)
        sync_tpdos = [p for p in used if 1 <= p.trans_type <= 240]
        self.last_tpdo = max(sync_tpdos, key=lambda p: p.com_record.od.index).cob_id

    def _enable(self, pdo, *, sync: bool) -> None:
        """Communication parameters only (the mapping is the drive's): valid COB-ID, SYNC for TPDOs."""
        com = pdo.com_record
        if sync and not 1 <= (pdo.trans_type or 0) <= 240:
            self.axis._sdo(lambda: setattr(com[2], "raw", 1), f"setting 0x{com.od.index:04X}:2 to SYNC")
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
