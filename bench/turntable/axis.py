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
from bench.turntable.cia402 import PowerState, describe_emcy, wrap_int32

if TYPE_CHECKING:
    from bench.turntable.master import Master

STATE_TIMEOUT = 0.5
"""Station seconds a drive may take for a state, mode or handshake step."""

QUICK_STOP_DECEL_FACTOR = 2.0
"""Quick-stop deceleration as a multiple of the axis's maximum acceleration."""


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
        self._last_heartbeat: float | None = None
        self._heartbeat_pending = False
        self._nmt_state: int | None = None
        self._operational_seen = False
        self._emcy: list[canopen.emcy.EmcyError] = []
        self._controlword = 0
        self._profile: tuple[int, int] | None = None
        self.goal: int | None = None
        """Last commanded target, unwrapped counts (None after a stop, a rate or homing)."""
        self._rpdo_lock = threading.Lock()
        self._sdo_lock = threading.Lock()  # one SDO client: one transfer at a time
        node.nmt.add_heartbeat_callback(self._on_heartbeat)
        node.emcy.add_callback(self._emcy.append)
        node.tpdo[1].add_callback(self._on_tpdo1)
        node.tpdo[2].add_callback(self._on_tpdo2)

    # --- configuration (PRE-OPERATIONAL, SDO) -------------------------------------------------------
    def configure(self) -> None:
        cfg, counts = self.config, self.counts
        self.write(c.HEARTBEAT_TIME, round(self.master.heartbeat_period * 1000))
        self.write(c.QUICK_STOP_OPTION, 2)  # quick-stop ramp, then switch on disabled
        self.write(c.FOLLOWING_ERROR_WINDOW, counts(cfg.following_error_window))
        self.write(c.FOLLOWING_ERROR_TIMEOUT, round(cfg.following_error_timeout * 1000))
        self.write(c.POSITION_WINDOW, max(1, counts(cfg.position_window)))
        self.write(c.POSITION_WINDOW_TIME, 0)  # the master does the settle timing itself
        self._profile = None
        self.set_profile(cfg.max_rate, cfg.max_accel)
        self.write(c.QUICK_STOP_DECELERATION, counts(QUICK_STOP_DECEL_FACTOR * cfg.max_accel))
        self.write(c.HOMING_METHOD, cfg.homing_method)
        self.write(c.HOMING_SPEEDS, counts(cfg.homing_rate), 2)
        self.write(c.HOMING_ACCELERATION, counts(cfg.max_accel))
        if cfg.max_jerk is not None:
            self.write(c.PROFILE_JERK, counts(cfg.max_jerk), 1)
        second = [c.VELOCITY_ACTUAL, c.TIME_STAMP] if self.master.pacing.drive_time else [c.VELOCITY_ACTUAL]
        self._map(self.node.tpdo, {1: [c.STATUSWORD, c.POSITION_ACTUAL, c.MODE_DISPLAY], 2: second}, 1)
        self._map(self.node.rpdo, {1: [c.CONTROLWORD, c.TARGET_POSITION], 2: [c.TARGET_VELOCITY]}, 255)

    def _map(self, pdos, layout: dict[int, list[int]], trans_type: int) -> None:
        for number, pdo in pdos.map.items():
            pdo.clear()
            pdo.cob_id = pdo.predefined_cob_id
            pdo.enabled = number in layout
            pdo.trans_type = trans_type
            for index in layout.get(number, []):
                pdo.add_variable(index)
            self._sdo(pdo.save, f"mapping PDO 0x{pdo.cob_id:03X}")

    def counts(self, angle: float) -> int:
        return round(angle / self.config.rad_per_count)

    # --- SDO with fault semantics --------------------------------------------------------------------
    def write(self, index: int, value: int, subindex: int | None = None) -> None:
        target = self.node.sdo[index] if subindex is None else self.node.sdo[index][subindex]
        self._sdo(lambda: setattr(target, "raw", value), f"writing 0x{index:04X}")

    def read(self, index: int) -> int:
        return self._sdo(lambda: self.node.sdo[index].raw, f"reading 0x{index:04X}")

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
            if self.master.pacing.drive_time:
                self._heartbeat_pending = True  # stamped by the drive time of the TPDO that follows
            else:
                self._last_heartbeat = self.master.time

    def supervise_heartbeat(self, since: float | None) -> None:
        """Start heartbeat supervision from station time ``since``; None suspends it (NMT reset)."""
        self._last_heartbeat = since
        self._operational_seen = False  # a drive leaving OPERATIONAL counts only once it was in it

    def _on_tpdo1(self, pdo) -> None:
        raw = pdo[c.POSITION_ACTUAL].raw
        self.position = raw if self._raw is None else self.position + wrap_int32(raw - self._raw)
        self._raw = raw
        self.mode_display = pdo[c.MODE_DISPLAY].raw
        self.statusword = pdo[c.STATUSWORD].raw
        if not self.master.pacing.drive_time:
            self._sampled()

    def _on_tpdo2(self, pdo) -> None:
        self.velocity = pdo[c.VELOCITY_ACTUAL].raw
        if self.master.pacing.drive_time:
            self.master.observe_drive_time(pdo[c.TIME_STAMP].raw)
            if self._heartbeat_pending and self._last_heartbeat is not None:
                self._last_heartbeat = self.master.time
            self._heartbeat_pending = False
            self._sampled()

    def _sampled(self) -> None:
        """This cycle's TPDOs are in: the sample is complete. A TPDO still on its way from before an
        NMT reset does not make the drive live again: lockstep would then wait for a rebooting drive."""
        self.sample_time = self.master.time
        self.pdo_live = self.booted
        self.master.tpdo_arrived(self.name)

    def rebase(self) -> None:
        """After homing the drive's zero moved: restart the multi-turn count from its register."""
        if self._raw is not None:
            self.position = self._raw

    def send_controlword(self, word: int, target: int | None = None) -> None:
        """RPDO 1: controlword and (wrapped to INT32) target position."""
        with self._rpdo_lock:
            pdo = self.node.rpdo[1]
            self._controlword = word
            pdo[c.CONTROLWORD].raw = word
            if target is not None:
                pdo[c.TARGET_POSITION].raw = wrap_int32(target)
            pdo.transmit()

    def send_target_velocity(self, counts_per_s: int) -> None:
        with self._rpdo_lock:
            pdo = self.node.rpdo[2]
            pdo[c.TARGET_VELOCITY].raw = counts_per_s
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
        state = PowerState.decode(self.statusword)
        if state in (PowerState.FAULT, PowerState.FAULT_REACTION_ACTIVE):
            return f"drive in {state.name} (statusword 0x{self.statusword:04X})"
        if self.mode_display == c.PROFILE_POSITION and self.statusword & c.SW_FOLLOWING_ERROR:
            return f"following error (statusword 0x{self.statusword:04X})"
        return None

    # --- state machine and modes (procedure thread) --------------------------------------------------
    @property
    def state(self) -> PowerState:
        return PowerState.decode(self.statusword or 0)

    def at_rest(self, now: float) -> bool:
        """Not driving any more (or no longer heard from, so nothing more can be done)."""
        stale = now - self.sample_time > 2.0 * self.master.sync_period
        return stale or self.state not in (PowerState.OPERATION_ENABLED, PowerState.QUICK_STOP_ACTIVE)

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
            self.goal = None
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
        """Profile velocity and acceleration (rad/s, rad/s^2), written only when they change."""
        profile = (self.counts(rate), self.counts(accel))
        if profile != self._profile:
            self.write(c.PROFILE_VELOCITY, profile[0])
            self.write(c.PROFILE_ACCELERATION, profile[1])
            self.write(c.PROFILE_DECELERATION, profile[1])
            self._profile = profile

    def start_move(self, target: int) -> None:
        """Profile position to ``target`` (unwrapped counts; the drive gets it wrapped to INT32,
        and positions modulo INT32 along the shortest way): hand the set-point over, wait for
        its acknowledgement."""
        self.set_mode(c.PROFILE_POSITION)
        self.goal = target
        base = c.CW_ENABLE_OPERATION
        self.send_controlword(base, target)
        self.send_controlword(base | c.CW_NEW_SETPOINT | c.CW_CHANGE_IMMEDIATELY, target)
        self.wait(lambda: bool(self.statusword & c.SW_SETPOINT_ACK), "set-point not acknowledged (bit 12)")
        self.send_controlword(base, target)

    def target_reached(self) -> bool:
        """Bit 10, read only after the handshake: in profile position with bit 12 low again,
        in homing with bit 12 ("homing attained") set."""
        word = self.statusword or 0
        attained = bool(word & c.SW_SETPOINT_ACK)
        return bool(word & c.SW_TARGET_REACHED) and attained == (self.mode_display == c.HOMING)

    def start_rate(self, counts_per_s: int) -> None:
        self.goal = None
        self.set_mode(c.PROFILE_VELOCITY_MODE)
        self.send_target_velocity(counts_per_s)
        self.send_controlword(c.CW_ENABLE_OPERATION)

    def halt(self) -> None:
        self.goal = None
        if self.mode_display == c.PROFILE_VELOCITY_MODE:
            self.send_target_velocity(0)
        self.send_controlword(c.CW_ENABLE_OPERATION | c.CW_HALT)

    def start_homing(self) -> None:
        self.goal = None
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
