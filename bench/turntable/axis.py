"""One CiA 402 axis as the master sees it: configuration, state machine, moves, supervision.

canopen's ``BaseNode402`` is not used: its waits run on the wall clock and poll over
SDO, while this bench supervises in station time from the TPDOs. This class owns the
profile-position handshake (target, controlword bit 4 rising, wait for statusword
bit 12, bit 4 low, only then look at bit 10), checked mode switching (0x6060 written,
0x6061 seen in the TPDO) and the settle logic (position window held for the settle
time, measured on position actual).
"""

from __future__ import annotations

import math
import threading
from typing import TYPE_CHECKING

import canopen
from canopen.sdo import SdoAbortedError, SdoCommunicationError

from bench.station import AxisConfig
from bench.turntable import cia402 as c
from bench.turntable.cia402 import PowerState, describe_emcy
from bench.turntable.drive_setup import DriveSetup

if TYPE_CHECKING:
    from bench.turntable.master import Master

READ_ONLY_ABORT = 0x06010002
"""CiA 301 SDO abort code: attempt to write a read-only object."""

STATE_TIMEOUT = 0.5
"""Station seconds a drive may take for a state, mode or handshake step."""

STOPPED_RATE = 1e-5
"""An axis slower than this (rad/s, about 2 arcsec/s) counts as standing still."""


class Axis:
    """The master's view of one drive, updated from its TPDOs in the notifier thread."""

    def __init__(self, config: AxisConfig, node: canopen.RemoteNode, master: Master) -> None:
        self.config = config
        self.name = config.name
        self.node = node
        self.master = master
        self.statusword: int | None = None
        self.mode_display = 0
        self.position = 0  # unwrapped counts (multi-turn, beyond INT32)
        self.velocity = 0  # counts/s
        self.sample_time = 0.0  # station time of the last TPDO
        self.pdo_live = False
        self.booted = False
        self._raw: int | None = None
        self._position_time: float | None = None
        self._turns_lost = ""
        """Why the turn count of a modulo drive was lost (samples too far apart), or empty."""
        """The drive's position register as last received (its position units)."""
        self._unwrapped = 0
        """The register's turns counted by the master (position units, beyond INT32 and 0x607B)."""
        self._last_heartbeat: float | None = None
        self._heartbeat_pending = False
        self._nmt_state: int | None = None
        self._operational_seen = False
        self._emcy: list[canopen.emcy.EmcyError] = []
        self._controlword = 0
        self._profile: tuple[int, int] | None = None
        self.goal: int | None = None
        """Last commanded target, unwrapped counts (None after a stop, a rate or homing)."""
        self.reference: int | None = None
        """The drive's preceding target (unwrapped position units) a relative set-point (controlword bit 6) adds
        to, as CiA 402 defines it (0x60F2 bits 0-1 = 00); None when unknown (after a rate, homing, a stop)."""
        self.home_offset = 0
        """0x607C, counts: the position actual the drive reports once homed (0 if it has none)."""
        self.fe_timeout_on_drive = True
        """The drive has 0x6066 and judges a following error itself; otherwise the master times bit 13."""
        self._fe_since: float | None = None
        self.supervised = False
        """The drive consumes the master's heartbeat (0x1016 written at connect)."""
        self.setup = DriveSetup(self)
        self._rpdo_lock = threading.Lock()
        self._sdo_lock = threading.Lock()  # one SDO client: one transfer at a time
        node.nmt.add_heartbeat_callback(self._on_heartbeat)
        node.emcy.add_callback(self._emcy.append)
        for number in node.tpdo.map:
            node.tpdo[number].add_callback(self._on_tpdo)

    # --- configuration (PRE-OPERATIONAL, SDO) -------------------------------------------------------
    def configure(self) -> None:
        """Set the drive up for this bench (see :class:`DriveSetup`: every choice a station key). A turn
        count lost before restarts from the drive's register (the angle within a revolution is its own)."""
        self._position_time = None  # no motion is judged across the restart
        if self._turns_lost:
            self._raw, self._turns_lost = None, ""
        self.setup.configure()

    def end_supervision(self) -> None:
        """An orderly leave: the drive stops consuming the master's heartbeat (never raises at close)."""
        if self.supervised:
            try:
                with self._sdo_lock:
                    self.node.sdo[c.CONSUMER_HEARTBEAT][1].raw = 0
            except Exception:  # the drive then stops by itself, which is safe
                pass
            self.supervised = False

    def counts(self, angle: float) -> int:
        return round(angle / self.config.rad_per_count)

    # --- SDO with fault semantics --------------------------------------------------------------------
    def write(self, index: int, value: int, subindex: int | None = None) -> None:
        target = self.node.sdo[index] if subindex is None else self.node.sdo[index][subindex]
        self._sdo(lambda: setattr(target, "raw", value), f"writing 0x{index:04X}")

    def read(self, index: int, subindex: int | None = None) -> int:
        target = self.node.sdo[index] if subindex is None else self.node.sdo[index][subindex]
        return self._sdo(lambda: target.raw, f"reading 0x{index:04X}")

    def try_write(self, index: int, value: int, subindex: int | None = None) -> bool:
        """Write an object the drive may have read-only: False if it refuses as read-only (abort 0x06010002), a
        fault for any other refusal."""
        if self.master.fault is not None:
            raise self.master.latched()
        target = self.node.sdo[index] if subindex is None else self.node.sdo[index][subindex]
        try:
            with self._sdo_lock:
                target.raw = value
            return True
        except SdoAbortedError as exc:
            if exc.code == READ_ONLY_ABORT:
                return False
            raise self.master.fail(self.name, f"SDO abort writing 0x{index:04X}: {exc}") from None
        except SdoCommunicationError as exc:
            raise self.master.fail(self.name, f"SDO time-out writing 0x{index:04X} ({exc})") from None

    def probe(self, index: int, subindex: int | None = None) -> int | None:
        """An optional object's value, or None when the drive lacks it (an SDO abort: never assumed)."""
        if self.master.fault is not None:
            raise self.master.latched()
        target = self.node.sdo[index] if subindex is None else self.node.sdo[index][subindex]
        try:
            with self._sdo_lock:
                return target.raw
        except SdoAbortedError:
            return None
        except SdoCommunicationError as exc:
            raise self.master.fail(self.name, f"SDO time-out reading 0x{index:04X} ({exc})") from None

    def _sdo(self, action, what: str):
        if self.master.fault is not None:
            raise self.master.latched()
        try:
            with self._sdo_lock:
                return action()
        except SdoCommunicationError as exc:
            raise self.master.fail(self.name, f"SDO time-out {what} ({exc})") from None
        except SdoAbortedError as exc:
            raise self.master.fail(self.name, f"SDO abort {what}: {exc}") from None

    # --- PDO traffic --------------------------------------------------------------------------------
    def _on_heartbeat(self, state: int) -> None:
        self._nmt_state = state
        if state == 5:
            self._operational_seen = True
        if state == 0:
            self.booted = True
        if state != 5:  # not OPERATIONAL: it sends no PDOs
            self.pdo_live = False
        if self._last_heartbeat is not None:
            if self.master.clock == "drive":
                self._heartbeat_pending = True  # stamped by the drive time of the TPDO that follows
            else:
                self._last_heartbeat = self.master.time

    def supervise_heartbeat(self, since: float | None) -> None:
        """Start heartbeat supervision from station time ``since``; None suspends it (NMT reset)."""
        self._last_heartbeat = since
        self._operational_seen = False  # a drive leaving OPERATIONAL counts only once it was in it

    def _on_tpdo(self, pdo) -> None:
        """Any TPDO: take what it carries (the mapping is the drive's or ours); the cycle's sample is
        complete with the last synchronous TPDO the master uses (``setup.last_tpdo``)."""
        received = self.master.received_time()
        for var in pdo.map:
            index = var.index
            if index == c.POSITION_ACTUAL:
                raw = var.raw
                self._count_turns_check(received if received is not None else self.master.time)
                self._unwrapped = raw if self._raw is None else self._unwrapped + self.setup.wrap(raw - self._raw)
                self.position = self.setup.units.position_counts(self._unwrapped)
                self._raw = raw
            elif index == c.STATUSWORD:
                self.statusword = var.raw
            elif index == c.MODE_DISPLAY:
                self.mode_display = var.raw
            elif index == c.VELOCITY_ACTUAL:
                self.velocity = self.setup.units.velocity_counts(var.raw)
            elif index == c.TIME_STAMP and self.setup.time_stamped:
                self.master.observe_drive_time(self.name, var.raw)
                if self._heartbeat_pending and self._last_heartbeat is not None:
                    self._last_heartbeat = self.master.time
                self._heartbeat_pending = False
        if pdo.cob_id == self.setup.last_tpdo:
            self._sampled(received)

    def _count_turns_check(self, now: float) -> None:
        """On a modulo drive the turns are counted from the register's steps: samples must come closer
        than half a revolution of motion (from the velocities seen and the acceleration limit), else
        the count is lost and the table faults (:meth:`check`)."""
        last, self._position_time = self._position_time, now
        if self.setup.modulus is None or last is None or self._turns_lost:
            return
        gap, cfg = now - last, self.config
        speed = abs(self.velocity) * cfg.rad_per_count
        reach = min(cfg.max_rate * gap, speed * gap + cfg.max_accel * gap * gap / 2.0)
        if reach >= math.pi:
            self._turns_lost = (f"samples {gap:.3f} s apart: up to {math.degrees(reach):.0f} deg of motion between "
                                "them, so the modulo drive's turns cannot be counted")

    def _sampled(self, received: float) -> None:
        """This cycle's TPDOs are in: the sample is complete (``received``: its station time). A TPDO still
        on its way from before an NMT reset does not make the drive live again: lockstep would then wait
        for a rebooting drive."""
        self.sample_time = self.master.time if received is None else received
        self.pdo_live = self.booted
        self.master.tpdo_arrived(self.name)

    def rebase(self) -> None:
        """After homing the drive's zero moved: restart the multi-turn count from its register."""
        if self._raw is not None:
            self._unwrapped = self._raw
            self.position = self.setup.units.position_counts(self._raw)
        self.goal = self.reference = None

    def send_controlword(self, word: int, target: int | None = None, *, register: int | None = None) -> None:
        """The RPDO with controlword and target position; ``target`` in unwrapped counts, sent as the
        drive's register value relative to its actual position (:meth:`register_target`), or ``register``:
        the value 0x607A takes as it is (a displacement with controlword bit 6)."""
        with self._rpdo_lock:
            pdo = self.setup.position_rpdo
            self._controlword = word
            pdo[c.CONTROLWORD].raw = word
            if target is not None:
                pdo[c.TARGET_POSITION].raw = self.register_target(target)
            elif register is not None:
                pdo[c.TARGET_POSITION].raw = register
            pdo.transmit()

    def relative(self, target: int) -> bool:
        """A set-point to ``target`` (unwrapped counts) goes as a displacement (controlword bit 6): on a continuous
        axis whose linear drive's absolute register value would leave INT32 (the register wraps as the standard
        intends; the master counts the turns)."""
        if not self.config.continuous or self.setup.modulus is not None or self.setup.register_range is not None:
            return False
        try:
            self.register_target(target)
        except ValueError:
            return True
        return False

    def register_target(self, target: int) -> int:
        """The drive's 0x607A for unwrapped ``target`` (counts): on a modulo drive the target within its
        range (it takes the shortest way); on a linear one its own register plus the distance to go, so
        it moves exactly that distance, and a value outside INT32 is refused before any frame."""
        value = self.setup.units.position_value(target)
        if self.setup.modulus is not None:
            return value % self.setup.modulus
        raw = self._raw if self._raw is not None else 0
        value = raw + (value - self._unwrapped)
        low, high = self.setup.register_range or (-2**31, 2**31 - 1)
        if not low <= value <= high:
            raise ValueError(value)
        return value

    def send_target_velocity(self, counts_per_s: int) -> None:
        with self._rpdo_lock:
            pdo = self.setup.velocity_rpdo
            if c.CONTROLWORD in [var.index for var in pdo.map]:
                pdo[c.CONTROLWORD].raw = self._controlword
            pdo[c.TARGET_VELOCITY].raw = self.setup.units.velocity_value(counts_per_s)
            pdo.transmit()

    # --- supervision (SYNC thread) -------------------------------------------------------------------
    def check(self, now: float, heartbeat_timeout: float) -> str | None:
        """The cause of a fault seen in this cycle, or None."""
        received, self._emcy[:] = list(self._emcy), []
        for emcy in received:
            if emcy.code & 0xFF00:  # 0x00xx is "error reset / no error"
                return (f"EMCY 0x{emcy.code:04X} ({describe_emcy(emcy.code)}), "
                        f"error register 0x{emcy.register:02X}")
        if self._last_heartbeat is not None and self._operational_seen and self._nmt_state != 5:
            return ("drive rebooted (boot-up message): unconfigured, its motor off" if self._nmt_state == 0
                    else f"drive left OPERATIONAL (NMT state 0x{self._nmt_state:02X})")
        if self._last_heartbeat is not None and now - self._last_heartbeat > heartbeat_timeout:
            return f"heartbeat lost (none for {now - self._last_heartbeat:.3f} s, limit {heartbeat_timeout:.3f} s)"
        if self.statusword is None:
            return None
        if self._turns_lost:
            return self._turns_lost
        modulus = self.setup.modulus
        if modulus is not None and self._raw is not None and not 0 <= self._raw < modulus:
            return (f"position actual 0x6064 = {self._raw} outside the modulo range 0 ... {modulus} written to "
                    "0x607B (max is read as min): the drive counts its range otherwise")
        state = PowerState.decode(self.statusword)
        if state in (PowerState.FAULT, PowerState.FAULT_REACTION_ACTIVE):
            return f"drive in {state.name} (statusword 0x{self.statusword:04X})"
        if self.mode_display == c.PROFILE_POSITION and self.statusword & c.SW_FOLLOWING_ERROR:
            # bit 13 is the drive's judgement after its 0x6066 time-out; a drive without 0x6066 gets
            # the station's time-out from the master, so a transient warning bit never trips
            if self._fe_since is None:
                self._fe_since = now
            held = now - self._fe_since
            if self.fe_timeout_on_drive or held >= self.config.following_error_timeout - 1e-9:
                return f"following error (statusword 0x{self.statusword:04X})"
        else:
            self._fe_since = None
        return None

    # --- state machine and modes (procedure thread) --------------------------------------------------
    @property
    def state(self) -> PowerState:
        return PowerState.decode(self.statusword or 0)

    def at_rest(self, now: float) -> bool:
        """Known to be no longer driving: a fresh sample shows a state without torque control. A stale
        sample (older than two SYNC periods) is unknown, never at rest."""
        if self.statusword is None or now - self.sample_time > 2.0 * self.master.sync_period:
            return False
        return self.state not in (PowerState.OPERATION_ENABLED, PowerState.QUICK_STOP_ACTIVE)

    def enable(self) -> None:
        """Walk the CiA 402 state machine to OPERATION ENABLED, holding the current position."""
        steps = {
            PowerState.SWITCH_ON_DISABLED: (c.CW_SHUTDOWN, PowerState.READY_TO_SWITCH_ON),
            PowerState.READY_TO_SWITCH_ON: (c.CW_SWITCH_ON, PowerState.SWITCHED_ON),
            PowerState.SWITCHED_ON: (c.CW_ENABLE_OPERATION, PowerState.OPERATION_ENABLED),
            PowerState.QUICK_STOP_ACTIVE: (c.CW_ENABLE_OPERATION, PowerState.OPERATION_ENABLED),
        }
        for _ in range(4):
            state = self.state
            if state == PowerState.OPERATION_ENABLED:
                return
            if state not in steps:
                raise self.master.fail(self.name, f"cannot enable from {state.name}")
            word, wanted = steps[state]
            self.goal = self.reference = None
            self.send_controlword(word, self.position if word == c.CW_ENABLE_OPERATION else None)
            self.wait(lambda: self.state == wanted, f"state {wanted.name} not reached")

    def fault_reset(self) -> None:
        """Rising edge of controlword bit 7, then check that the fault really cleared."""
        if self.state not in (PowerState.FAULT, PowerState.FAULT_REACTION_ACTIVE):
            return
        self.send_controlword(0x0000)
        self.send_controlword(c.CW_FAULT_RESET)
        self.master.wait_until(lambda: self.state not in (PowerState.FAULT, PowerState.FAULT_REACTION_ACTIVE),
                               STATE_TIMEOUT, lambda: "fault did not clear after fault reset", lambda: self.name)

    def set_mode(self, mode: int) -> None:
        if self.mode_display == mode:
            return
        self.write(c.MODE, mode)
        self.wait(lambda: self.mode_display == mode, f"mode {mode} not shown in 0x6061")

    def wait(self, predicate, what: str, timeout: float = STATE_TIMEOUT) -> None:
        self.master.wait_until(predicate, timeout, lambda: what, lambda: self.name)

    # --- motion ----------------------------------------------------------------------------------------
    def set_profile(self, rate: float, accel: float) -> None:
        """Profile velocity and acceleration (rad/s, rad/s^2, in the drive's units), written only when
        they change."""
        units = self.setup.units
        profile = (units.velocity_value(self.counts(rate)), units.acceleration_value(self.counts(accel)))
        if profile != self._profile:
            self.write(c.PROFILE_VELOCITY, abs(profile[0]))
            self.write(c.PROFILE_ACCELERATION, profile[1])
            if self.setup.decelerates:  # optional: without 0x6084 the drive decelerates with 0x6083
                self.write(c.PROFILE_DECELERATION, profile[1])
            self._profile = profile

    def start_move(self, target: int) -> None:
        """Profile position to ``target`` (unwrapped counts; the drive gets its register value relative
        to its actual position, or a displacement where that would leave INT32): hand the set-point over,
        wait for its acknowledgement."""
        self.set_mode(c.PROFILE_POSITION)
        self.goal = target
        value = self.setup.units.position_value(target)
        if not self.relative(target):
            self._setpoint(c.CW_ENABLE_OPERATION, target=target)
            self.reference = value
            return
        if self.reference is None:  # the drive's preceding target unknown: make it its actual position first
            self._setpoint(c.CW_ENABLE_OPERATION, register=self._raw)
            self.reference = self._unwrapped
        self._setpoint(c.CW_ENABLE_OPERATION | c.CW_RELATIVE, register=value - self.reference)
        self.reference = value

    def _setpoint(self, base: int, **target) -> None:
        """The set-point handshake: bit 4 rising (change immediately), acknowledgement (bit 12), bit 4 low."""
        self.send_controlword(base, **target)
        self.send_controlword(base | c.CW_NEW_SETPOINT | c.CW_CHANGE_IMMEDIATELY, **target)
        self.wait(lambda: bool(self.statusword & c.SW_SETPOINT_ACK), "set-point not acknowledged (bit 12)")
        self.send_controlword(base, **target)

    def target_reached(self) -> bool:
        """Bit 10, read only after the handshake: in profile position with bit 12 low again,
        in homing with bit 12 ("homing attained") set."""
        word = self.statusword or 0
        attained = bool(word & c.SW_SETPOINT_ACK)
        return bool(word & c.SW_TARGET_REACHED) and attained == (self.mode_display == c.HOMING)

    def start_rate(self, counts_per_s: int) -> None:
        self.goal = self.reference = None
        self.set_mode(c.PROFILE_VELOCITY_MODE)
        self.send_target_velocity(counts_per_s)
        self.send_controlword(c.CW_ENABLE_OPERATION)

    def halt(self) -> None:
        self.goal = self.reference = None
        if self.mode_display == c.PROFILE_VELOCITY_MODE:
            self.send_target_velocity(0)
        self.send_controlword(c.CW_ENABLE_OPERATION | c.CW_HALT)

    def standing_still(self) -> bool:
        """Halted and still: the velocity reads zero and, in profile velocity, bit 10 says the drive's own velocity
        reached its zero target — a drive that reports in whole rpm reads 0 while it still turns below 1 rpm."""
        if abs(self.rate()) >= STOPPED_RATE:
            return False
        return self.mode_display != c.PROFILE_VELOCITY_MODE or bool((self.statusword or 0) & c.SW_TARGET_REACHED)

    def start_homing(self) -> None:
        self.goal = self.reference = None
        if self.mode_display == c.HOMING:  # leave it first: a stale "homing attained" must not count
            self.set_mode(c.PROFILE_POSITION)
        self.set_mode(c.HOMING)
        self.send_controlword(c.CW_ENABLE_OPERATION)
        self.send_controlword(c.CW_ENABLE_OPERATION | c.CW_NEW_SETPOINT)

    def angle(self) -> float:
        return self.position * self.config.rad_per_count

    def rate(self) -> float:
        return self.velocity * self.config.rad_per_count

    def error_code_text(self) -> str:
        """0x603F, for a fault message; never raises (the bus may be the problem)."""
        try:
            with self._sdo_lock:
                code = self.node.sdo[c.ERROR_CODE].raw
        except Exception:
            return ""
        return f"error code 0x{code:04X} ({describe_emcy(code)})" if code else ""


def profile_time(distance: float, rate: float, accel: float, jerk: float | None = None) -> float:
    """Duration of a rest-to-rest move under rate and acceleration limits, s; a jerk limit
    (applied as a moving average over accel/jerk, as the drives do) adds accel/jerk."""
    distance = abs(distance)
    smoothing = accel / jerk if jerk else 0.0
    if distance >= rate * rate / accel:
        return distance / rate + rate / accel + smoothing
    return 2.0 * math.sqrt(distance / accel) + smoothing
