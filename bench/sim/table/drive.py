"""A simulated CiA 402 servo drive: a ``canopen.LocalNode`` plus everything LocalNode lacks.

LocalNode answers SDO from its data store. This class adds what a drive does on its
own: boot-up after power-on and NMT reset, a heartbeat produced in *simulated* time
(LocalNode's own producer runs on the wall clock, so it is disabled), a SYNC-driven
TPDO transmitter and an RPDO consumer that follow whatever PDO mapping the master
wrote, the CiA 402 power state machine, profile position, profile velocity and
homing modes (with the FIR jerk filter of 0x60A4), interpolated position mode (0x60C1 set-points
buffered FIFO, one taken per interpolation period 0x60C2 on the drive's clock, linear between them), its own following-error and position-window monitors, and faults a
test can inject.

The drive keeps the platform position as unbounded float counts and reports
``0x6064`` wrapped to INT32, like a real multi-turn register. Positioning is linear, as a
standard drive's without modulo options: an absolute target is reached by moving the
difference between it and the register, so the master must send targets relative to the
actual position. It supervises the master as a standard drive may: the consumer heartbeat
0x1016 (judged on the host's monotonic clock, the drive's real-time clock) and, when the
master's heartbeat stops, the abort connection option 0x6007 (quick stop, disable voltage or
fault) with EMCY 0x8130.
"""

from __future__ import annotations

import collections
import math
import struct
import time

import canopen
import numpy as np
from canopen.nmt import NMT_STATES
from canopen.sdo import SdoAbortedError

from bench.sim.table.interpolation_block import compile_kernel, interpolate_block
from bench.sim.table.servo import ServoAxis
from bench.turntable import cia402 as c
from bench.turntable.cia402 import PowerState, wrap_int32
from bench.turntable.dictionary import IP_BUFFER_SIZE, PDO_COUNT, drive_dictionary

_PDO_DISABLED = 1 << 31
_NMT_CODES = {name: code for code, name in NMT_STATES.items()}
_REFUSED = 0x08000022  # "data cannot be transferred because of the present device state"
INJECTABLE = ("emcy", "drive_fault", "heartbeat_loss", "following_error", "limit_switch",
              "sdo_timeout", "sdo_abort", "reboot")


class SimulatedDrive:
    """One axis drive on the simulator's network; stepped by :class:`SimulatedTable`."""

    def __init__(self, network: canopen.Network, node_id: int, counts_per_rev: int, bandwidth_hz: float,
                 noise_counts: float, rng: np.random.Generator) -> None:
        compile_kernel()
        self.network = network
        self.counts_per_rev = counts_per_rev
        self._now = 0.0
        self.node = canopen.LocalNode(node_id, drive_dictionary(probed=False))
        self.node.object_dictionary[0x1018][4].default = node_id  # its serial number: the node id (0x1018 is const)
        self.node.nmt.start_heartbeat = self._set_heartbeat  # heartbeat in simulated time instead
        network.add_node(self.node)
        network.subscribe(0, self._on_nmt)
        self.node.add_write_callback(self._on_write)
        self.node.add_read_callback(self._on_read)
        self.servo = ServoAxis(bandwidth_hz)
        self.noise_counts = noise_counts
        self.rng = rng
        self._rpdo_subscriptions: list[int] = []
        self._tpdo_maps: list[tuple[int, int, list[tuple[int, int, int]]]] = []
        self.silent = False
        self._written = True
        """The master wrote something (SDO or RPDO) since the last step: the drive must step to see it."""
        self._reset_application()
        self._power_on()

    # --- NMT and heartbeat --------------------------------------------------------------------
    def _power_on(self) -> None:
        self._reset_communication()
        self._boot_pending = True

    def _reset_communication(self) -> None:
        for index in [i for i in self.node.data_store if i < 0x2000]:
            del self.node.data_store[index]
        self._consume(0)
        self._emcy = []  # an emergency not yet sent belongs to the session the reset ended
        self.heartbeat_period = 0.0
        self._next_heartbeat = math.inf
        for cob_id in self._rpdo_subscriptions:
            self.network.unsubscribe(cob_id, self._on_rpdo)
        self._rpdo_subscriptions, self._rpdo_maps, self._tpdo_maps = [], {}, []

    def _reset_application(self) -> None:
        for index in [i for i in self.node.data_store if i >= 0x2000]:
            del self.node.data_store[index]
        self.params: dict[int, int] = {}
        for index in (c.CONTROLWORD, c.MODE, c.TARGET_POSITION, c.TARGET_VELOCITY, c.PROFILE_VELOCITY,
                      c.PROFILE_ACCELERATION, c.PROFILE_DECELERATION, c.QUICK_STOP_DECELERATION,
                      c.POSITION_WINDOW, c.POSITION_WINDOW_TIME, c.FOLLOWING_ERROR_WINDOW,
                      c.FOLLOWING_ERROR_TIMEOUT, c.HOMING_METHOD, c.HOMING_ACCELERATION, c.HOME_OFFSET,
                      c.ABORT_CONNECTION):
            self.params[index] = self.node.object_dictionary[index].default
        self.jerk = 0
        self.homing_speed = 0
        self.state = PowerState.SWITCH_ON_DISABLED
        self.mode_display = 0
        self.error_code = 0
        self.servo.hold()
        self.target = self.servo.x  # internal (unbounded) target of profile position
        self.setpoint_ack = False
        self.demand_done = True
        self.in_window_since: float | None = None
        self.fe_since: float | None = None
        self.following_error = False
        self.homing_attained = False
        self.homing_active = False
        self.limit_switch = False
        self._last_controlword = 0
        self.connection_lost = False
        self._emcy: list[tuple[int, int]] = []
        self.ip_buffer: collections.deque[float] = collections.deque()
        """Interpolated-position set-points received, in the drive's internal (unbounded) counts."""
        self.ip_active = False
        self.ip_late_points = 0
        """Set-points that arrived after they were due (the FIFO had run dry: the table held, then caught up)."""
        self._ip_start = 0.0
        self._ip_taken = 0
        self._ip_last = 0.0
        self._ip_step = 0.0

    def _set_heartbeat(self, period_ms: int) -> None:
        """Replaces LocalNode's wall-clock producer: record the period, produce it on the sim clock."""
        self.heartbeat_period = period_ms / 1000.0
        self._next_heartbeat = self._now + self.heartbeat_period if period_ms else math.inf

    def _on_nmt(self, can_id: int, data: bytearray, timestamp: float) -> None:
        self._written = True
        command, node_id = struct.unpack_from("BB", data)
        if node_id not in (0, self.node.id) or self.silent:
            return
        if command == 0x81:
            self._reset_application()
        if command in (0x81, 0x82):
            self._reset_communication()
            self._boot_pending = True
        elif command == 0x01:
            self._read_pdo_configuration()

    # --- object dictionary hooks -----------------------------------------------------------------
    def _on_write(self, index: int, subindex: int, od, data: bytes) -> None:
        self._written = True
        if index == c.MODE:
            mode = od.decode_raw(data)
            if mode not in (0, c.PROFILE_POSITION, c.PROFILE_VELOCITY_MODE, c.HOMING, c.INTERPOLATED_POSITION):
                raise SdoAbortedError(0x06090030)  # value range of parameter exceeded
        if index == c.CONSUMER_HEARTBEAT and subindex == 1:
            self._consume(od.decode_raw(data))
        if index == c.IP_DATA_RECORD and subindex == 1:
            self._buffer_point(od.decode_raw(data))
        if index == c.HOMING_SPEEDS and subindex == 2:
            self.homing_speed = od.decode_raw(data)
        elif index == c.PROFILE_JERK and subindex == 1:
            self.jerk = od.decode_raw(data)
        elif index in self.params:
            self.params[index] = od.decode_raw(data)
            if index in (c.MODE, c.CONTROLWORD):
                self._apply_controlword()  # a drive reacts within its own cycle, not at the next step

    def _on_read(self, index: int, subindex: int, od):
        if index == c.STATUSWORD:
            return self.statusword()
        if index == c.POSITION_ACTUAL:
            return self.position_actual
        if index == c.VELOCITY_ACTUAL:
            return int(round(self.servo.xd))
        if index == c.MODE_DISPLAY:
            return self.mode_display
        if index == c.ERROR_CODE:
            return self.error_code
        if index == c.TIME_STAMP:
            return round(self._now * 1e6) & 0xFFFFFFFF
        if index == c.IP_BUFFER and subindex == 2:
            return len(self.ip_buffer)
        if index == 0x1001:
            return 1 if self.state in (PowerState.FAULT, PowerState.FAULT_REACTION_ACTIVE) else 0
        return None

    # --- supervision of the master (consumer heartbeat) ----------------------------------------------
    def _consume(self, entry: int) -> None:
        """0x1016:1 written: watch node ``entry >> 16``'s heartbeat, time-out ``entry & 0xFFFF`` ms (0: off).
        Monitoring starts with the first heartbeat received (CiA 301)."""
        producer = getattr(self, "_producer", None)
        if producer is not None:
            self.network.unsubscribe(0x700 + producer, self._on_master_heartbeat)
        self._producer = (entry >> 16) & 0x7F if entry & 0xFFFF else None
        self._consumer_timeout = (entry & 0xFFFF) / 1000.0
        self._master_seen: float | None = None
        if self._producer is not None:
            self.network.subscribe(0x700 + self._producer, self._on_master_heartbeat)

    def _on_master_heartbeat(self, can_id: int, data: bytearray, timestamp: float) -> None:
        self._master_seen = time.monotonic()

    def supervise_master(self) -> None:
        """Called on the station's own timer (:class:`~bench.sim.table.table.SimulatedTable`), table lock held: a
        master heard once and then silent past the time-out is lost; the drive does what 0x6007 says (3 quick stop,
        2 disable voltage, 1 fault) and sends EMCY 0x8130 at once, as a drive does, not at the next SYNC (which would
        be the next master's, and block its start with an emergency of the last session)."""
        seen = self._master_seen
        if self._producer is None or seen is None or time.monotonic() - seen <= self._consumer_timeout:
            return
        self._master_seen = None  # one reaction per loss; a heartbeat again re-arms it
        self.connection_lost = True  # the last controlword no longer counts: a new master starts with shutdown
        option = self.params.get(c.ABORT_CONNECTION, 0)
        if not self.silent:
            self.node.emcy.send(0x8130, 0x11)  # life guard / heartbeat error; communication + generic
        self._written = True
        if option == 1:
            self.raise_fault(0x8130, emcy=False)
        elif option == 2:
            self.state = PowerState.SWITCH_ON_DISABLED
        elif option == 3 and self.state == PowerState.OPERATION_ENABLED:
            self.state = PowerState.QUICK_STOP_ACTIVE
        elif option == 3 and self.state != PowerState.QUICK_STOP_ACTIVE:
            self.state = PowerState.SWITCH_ON_DISABLED

    # --- PDOs ----------------------------------------------------------------------------------
    def _mapping(self, map_index: int) -> list[tuple[int, int, int]]:
        count = self.node.sdo.upload(map_index, 0)[0]
        entries = []
        for sub in range(1, count + 1):
            value, = struct.unpack("<L", self.node.sdo.upload(map_index, sub))
            entries.append((value >> 16, (value >> 8) & 0xFF, value & 0xFF))
        return entries

    def _read_pdo_configuration(self) -> None:
        """On NMT start: adopt the PDO mapping the master wrote (whatever it is)."""
        for n in range(PDO_COUNT):
            cob, = struct.unpack("<L", self.node.get_data(0x1400 + n, 1))
            if not cob & _PDO_DISABLED and cob & 0x7FF not in self._rpdo_subscriptions:
                self._rpdo_maps[cob & 0x7FF] = self._mapping(0x1600 + n)
                self._rpdo_subscriptions.append(cob & 0x7FF)
                self.network.subscribe(cob & 0x7FF, self._on_rpdo)
        self._tpdo_maps = []
        for n in range(PDO_COUNT):
            cob, = struct.unpack("<L", self.node.get_data(0x1800 + n, 1))
            trans_type = self.node.get_data(0x1800 + n, 2)[0]
            if not cob & _PDO_DISABLED and 1 <= trans_type <= 240:
                self._tpdo_maps.append((cob & 0x7FF, trans_type, self._mapping(0x1A00 + n)))

    def _on_rpdo(self, can_id: int, data: bytearray, timestamp: float) -> None:
        if self.silent or self.node.nmt.state != "OPERATIONAL":
            return
        self._written = True
        offset = 0
        for index, subindex, bits in self._rpdo_maps.get(can_id, []):
            size = bits // 8
            self.node.set_data(index, subindex, bytes(data[offset:offset + size]))
            offset += size
        self._apply_controlword()  # state machine and set-point handshake within the drive's cycle

    def transmit(self, sync_count: int) -> None:
        """After a SYNC: EMCYs and heartbeat first, then the synchronous TPDOs."""
        if self.silent:
            return
        if self._boot_pending:
            self._boot_pending = False
            self.node.nmt.send_command(0x81)  # INITIALISING: LocalNode sends the boot-up frame
            self.node.nmt.send_command(0x80)  # then PRE-OPERATIONAL (starts our heartbeat from 0x1017)
        for code, register in self._emcy:
            self.node.emcy.send(code, register)
        self._emcy.clear()
        if self._now >= self._next_heartbeat:
            self.network.send_message(0x700 + self.node.id, bytes([_NMT_CODES[self.node.nmt.state]]))
            while self._next_heartbeat <= self._now:
                self._next_heartbeat += self.heartbeat_period
        if self.node.nmt.state != "OPERATIONAL":
            return
        for cob_id, trans_type, entries in self._tpdo_maps:
            if sync_count % trans_type == 0:
                payload = b"".join(self.node.get_data(i, s)[:bits // 8] for i, s, bits in entries)
                self.network.send_message(cob_id, payload)

    # --- CiA 402 behaviour -------------------------------------------------------------------------
    @property
    def position_actual(self) -> int:
        noise = self.rng.normal(0.0, self.noise_counts) if self.noise_counts else 0.0
        return wrap_int32(round(self.servo.x + noise))

    def statusword(self) -> int:
        word = self.state.bits | c.SW_REMOTE
        if self.state in (PowerState.READY_TO_SWITCH_ON, PowerState.SWITCHED_ON,
                          PowerState.OPERATION_ENABLED, PowerState.QUICK_STOP_ACTIVE):
            word |= 0x0010  # voltage enabled
        if self.limit_switch:
            word |= c.SW_INTERNAL_LIMIT
        mode = self.mode_display
        if mode == c.PROFILE_POSITION:
            word |= (c.SW_SETPOINT_ACK if self.setpoint_ack else 0) | (c.SW_FOLLOWING_ERROR if self.following_error else 0)
            word |= c.SW_TARGET_REACHED if self._position_reached() else 0
        elif mode == c.PROFILE_VELOCITY_MODE:
            target = self.params[c.TARGET_VELOCITY] if not self._halted() else 0
            word |= c.SW_SETPOINT_ACK if abs(self.servo.xd) < 10.0 else 0  # speed = 0
            reached = self.demand_done and abs(self.servo.xd - target) <= max(10.0, 1e-4 * abs(target))
            word |= c.SW_TARGET_REACHED if reached else 0
        elif mode == c.INTERPOLATED_POSITION:
            word |= (c.SW_SETPOINT_ACK if self.ip_active else 0) | (c.SW_FOLLOWING_ERROR if self.following_error else 0)
            word |= c.SW_TARGET_REACHED if self.ip_active and not self.ip_buffer and self.demand_done else 0
        elif mode == c.HOMING:
            word |= (c.SW_SETPOINT_ACK if self.homing_attained else 0)
            word |= c.SW_TARGET_REACHED if self.homing_attained or self._halted() and self.demand_done else 0
        return word

    def _position_reached(self) -> bool:
        window_time = self.params[c.POSITION_WINDOW_TIME] / 1000.0
        return self.in_window_since is not None and self._now - self.in_window_since >= window_time

    def _halted(self) -> bool:
        return bool(self.params[c.CONTROLWORD] & c.CW_HALT)

    def raise_fault(self, code: int, *, emcy: bool = True) -> None:
        if self.state not in (PowerState.FAULT, PowerState.FAULT_REACTION_ACTIVE):
            self.state = PowerState.FAULT
            self.error_code = code
            if emcy:
                self._emcy.append((code, 0x01))  # error register: generic error

    def _apply_controlword(self) -> None:
        word = self.params[c.CONTROLWORD]
        rising = word & ~self._last_controlword
        self._last_controlword = word
        s = self.state
        if self.connection_lost:
            if word & 0x0087 != 0x0006 and not rising & c.CW_FAULT_RESET:
                return  # the lost master's "enable operation" is not a command: keep stopping
            self.connection_lost = False
        if s == PowerState.FAULT:
            if rising & c.CW_FAULT_RESET and not (self.servo.disturbance or self.limit_switch):
                self.state, self.error_code = PowerState.SWITCH_ON_DISABLED, 0
                self.following_error = False
                self._emcy.append((0x0000, 0))
            return
        if word & 0x0082 == 0x0000:  # disable voltage (bits 1 and 7 clear)
            self.state = PowerState.SWITCH_ON_DISABLED
        elif word & 0x0086 == 0x0002:  # quick stop
            if s == PowerState.OPERATION_ENABLED:
                self.state = PowerState.QUICK_STOP_ACTIVE
            elif s != PowerState.QUICK_STOP_ACTIVE:
                self.state = PowerState.SWITCH_ON_DISABLED
        elif word & 0x0087 == 0x0006:  # shutdown
            if s in (PowerState.SWITCH_ON_DISABLED, PowerState.SWITCHED_ON, PowerState.OPERATION_ENABLED):
                self.state = PowerState.READY_TO_SWITCH_ON
        elif word & 0x008F == 0x0007:  # switch on / disable operation
            if s in (PowerState.READY_TO_SWITCH_ON, PowerState.OPERATION_ENABLED):
                self.state = PowerState.SWITCHED_ON
        elif word & 0x008F == 0x000F:  # enable operation
            if s == PowerState.SWITCHED_ON:
                self.state = PowerState.OPERATION_ENABLED
                self.servo.hold()
                self.target = self.servo.x
            elif s == PowerState.QUICK_STOP_ACTIVE:
                self.state = PowerState.OPERATION_ENABLED
        if self.state == PowerState.OPERATION_ENABLED:
            self._apply_mode_bits(word, rising)
        if not word & c.CW_NEW_SETPOINT:
            self.setpoint_ack = False

    def _apply_mode_bits(self, word: int, rising: int) -> None:
        mode = self.params[c.MODE]
        if mode != self.mode_display:
            self.mode_display = mode
            self.demand_done = True
            self.homing_attained = self.homing_active = False
            self.ip_active = False
            self.ip_buffer.clear()
        if mode == c.INTERPOLATED_POSITION and bool(word & c.CW_NEW_SETPOINT) != self.ip_active:
            self._enable_ip(bool(word & c.CW_NEW_SETPOINT))
        if rising & c.CW_NEW_SETPOINT and mode == c.PROFILE_POSITION:
            value = self.params[c.TARGET_POSITION]
            if word & c.CW_RELATIVE:
                self.target += value
            else:  # linear positioning: the register value's distance from the register, as it stands
                self.target = self.servo.p + (value - wrap_int32(round(self.servo.p)))
            self.setpoint_ack, self.demand_done, self.in_window_since = True, False, None
        elif rising & c.CW_NEW_SETPOINT and mode == c.HOMING:
            self._start_homing()

    def _start_homing(self) -> None:
        method = self.params[c.HOMING_METHOD]
        counts_per_index = self.counts_per_rev  # one index pulse per revolution, at encoder zero
        if method in (35, 37):
            self.target = self.servo.p
        else:
            step = math.ceil if method == 34 else math.floor
            self.target = step(self.servo.p / counts_per_index) * counts_per_index
        self.homing_attained, self.homing_active, self.demand_done = False, True, False

    def step(self, now: float, dt: float) -> None:
        """Advance the drive and its axis by ``dt`` ending at simulated time ``now``."""
        self._begin_step(now)
        self._move(now, dt)

    def advance(self, times: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """The steps ending at ``times`` (``dt`` each, nothing arriving between them); the platform's x and xd
        after each. A trajectory's steps (mode 7, nothing else going on) run as one compiled block; a drive at
        rest (an axis a trajectory leaves standing) rests through the block, as the table's steady path does."""
        x, xd = np.empty(len(times)), np.empty(len(times))
        if self.quiescent():
            self.rest_until(float(times[-1]))
            x.fill(self.servo.x)
            xd.fill(self.servo.xd)
            return x, xd
        self._begin_step(float(times[0]))
        block = self.servo.block_state() if self._interpolating_alone() else None
        done = 0 if block is None else self._interpolate_block(*block, times, dt, x, xd)
        if done == 0:
            self._move(float(times[0]), dt)
            x[0], xd[0] = self.servo.x, self.servo.xd
            done = 1
        for k in range(done, len(times)):
            self.step(float(times[k]), dt)
            x[k], xd[k] = self.servo.x, self.servo.xd
        return x, xd

    def _begin_step(self, now: float) -> None:
        self._now = now
        self._written = False
        self._apply_controlword()

    def _move(self, now: float, dt: float) -> None:
        servo, p = self.servo, self.params
        interpolating = self.mode_display == c.INTERPOLATED_POSITION
        servo.set_jerk_time(p[c.PROFILE_ACCELERATION] / self.jerk if self.jerk and not interpolating else 0.0, dt)
        if self.state == PowerState.OPERATION_ENABLED and not self._halted():
            if self.mode_display == c.PROFILE_POSITION:
                self.demand_done = servo.position_step(self.target, p[c.PROFILE_VELOCITY],
                                                       p[c.PROFILE_ACCELERATION], p[c.PROFILE_DECELERATION], dt)
            elif self.mode_display == c.PROFILE_VELOCITY_MODE:
                self.demand_done = servo.velocity_step(p[c.TARGET_VELOCITY], p[c.PROFILE_ACCELERATION],
                                                       p[c.PROFILE_DECELERATION], dt)
            elif interpolating and self.ip_active:
                self._interpolate(now, dt)
            elif self.mode_display == c.HOMING and self.homing_active:
                if not self.demand_done:
                    self.demand_done = servo.position_step(self.target, self.homing_speed,
                                                           p[c.HOMING_ACCELERATION], p[c.HOMING_ACCELERATION], dt)
                elif servo.settled_command() and abs(servo.x - self.target) <= max(1, p[c.POSITION_WINDOW]):
                    self._finish_homing()
            else:
                servo.velocity_step(0.0, p[c.PROFILE_DECELERATION], p[c.PROFILE_DECELERATION], dt)
        elif self.state == PowerState.OPERATION_ENABLED:  # halt: ramp down, stay enabled
            self.demand_done = servo.velocity_step(0.0, p[c.PROFILE_DECELERATION], p[c.PROFILE_DECELERATION], dt)
            self.target = servo.p
        elif self.state in (PowerState.QUICK_STOP_ACTIVE, PowerState.FAULT) and not servo.settled_command():
            servo.velocity_step(0.0, p[c.QUICK_STOP_DECELERATION], p[c.QUICK_STOP_DECELERATION], dt)
        else:
            servo.hold()
            if self.state == PowerState.QUICK_STOP_ACTIVE:  # option 2: stopped -> switch on disabled
                self.state = PowerState.SWITCH_ON_DISABLED
        servo.follow(dt)
        self._monitor(now)

    def quiescent(self) -> bool:
        """Nothing would change over a step of any length but the time: no edge, no motion, no fault."""
        if self._written or self.silent or self.limit_switch:
            return False
        if self.state == PowerState.QUICK_STOP_ACTIVE or self.fe_since is not None:
            return False
        if self.state == PowerState.OPERATION_ENABLED:
            if self.mode_display == c.HOMING and self.homing_active:
                return False
            if self.mode_display == c.PROFILE_POSITION and not (self.demand_done and self.in_window_since is not None):
                return False
            if self.mode_display == c.INTERPOLATED_POSITION and self.ip_active and (self.ip_buffer or not self.demand_done):
                return False
        return self.servo.at_rest()

    def gliding(self, dt: float) -> bool:
        """Turning at the commanded rate in profile velocity mode, every transient gone."""
        return (not (self._written or self.silent or self.limit_switch or self._halted())
                and self.state == PowerState.OPERATION_ENABLED and self.mode_display == c.PROFILE_VELOCITY_MODE
                and self.demand_done and self.fe_since is None and self.servo.gliding(dt))

    def glide_until(self, now: float) -> None:
        """Jump a gliding drive to ``now`` (the caller checked :meth:`gliding`)."""
        self.servo.glide(now - self._now)
        self._now = now

    def rest_until(self, now: float) -> None:
        """Jump a quiescent drive to ``now`` (the caller checked :meth:`quiescent`)."""
        self.servo.rest()
        self._now = now

    # --- interpolated position mode ----------------------------------------------------------------
    def _buffer_point(self, register: int) -> None:
        """A 0x60C1:1 set-point (the register value) into the FIFO; a full buffer is a fault (CiA 402
        leaves overflow to the device: this one refuses to run on with points lost)."""
        if self.params[c.MODE] != c.INTERPOLATED_POSITION:
            return
        if len(self.ip_buffer) >= IP_BUFFER_SIZE:
            self.raise_fault(0x8600)
            return
        last = self.ip_buffer[-1] if self.ip_buffer else (self._ip_last if self.ip_active else self.servo.p)
        self.ip_buffer.append(last + wrap_int32(register - wrap_int32(round(last))))
        if self.ip_active and self._now > self.ip_buffered_until + 1e-9:
            self.ip_late_points += 1

    def _ip_period(self) -> float:
        value = self.node.get_data(c.IP_TIME_PERIOD, 1)[0]
        index = struct.unpack("b", self.node.get_data(c.IP_TIME_PERIOD, 2))[0]
        return value * 10.0 ** index

    def _enable_ip(self, enable: bool) -> None:
        """Controlword bit 4 in mode 7: interpolation starts from the profile position now, the first
        buffered point due one interpolation period later; bit 4 low stops taking points (hold)."""
        self.ip_active = enable
        self._ip_start, self._ip_taken, self._ip_last = self._now, 0, self.servo.p
        self._ip_step = self._ip_period()  # 0x60C2 as it stands when interpolation starts
        self.demand_done = not enable

    def _interpolate(self, now: float, dt: float) -> None:
        period = self._ip_step
        elapsed = now - self._ip_start
        while self.ip_buffer and elapsed >= (self._ip_taken + 1) * period - 1e-9:
            self._ip_last = self.ip_buffer.popleft()
            self._ip_taken += 1
        if self.ip_buffer:
            fraction = (elapsed - self._ip_taken * period) / period
            position = self._ip_last + (self.ip_buffer[0] - self._ip_last) * fraction
        else:
            position = self._ip_last
        self.demand_done = not self.ip_buffer
        self.servo.v = (position - self.servo.p) / dt
        self.servo.p = position
        if self.demand_done:
            self.servo.v = 0.0
        self.target = position

    @property
    def ip_buffered_until(self) -> float | None:
        """Station time the last set-point in the FIFO is due while interpolating (the demand is known up to
        there), else None."""
        if not self.ip_active:
            return None
        return self._ip_start + (self._ip_taken + len(self.ip_buffer)) * self._ip_step

    def _interpolating_alone(self) -> bool:
        """Interpolating, with nothing but the clock to change from one step to the next (a controlword
        edge or a new point arrives between advances, never within one)."""
        return (self.state == PowerState.OPERATION_ENABLED and not self._halted() and self.ip_active
                and self.mode_display == c.INTERPOLATED_POSITION)

    def _interpolate_block(self, state: np.ndarray, steady: int, times: np.ndarray, dt: float, x: np.ndarray,
                           xd: np.ndarray) -> int:
        """:meth:`step` over ``times`` in one compiled call from the servo's ``state`` (:meth:`ServoAxis.block_state`);
        returns the steps done (fewer after a following-error fault: the per-step path goes on from there)."""
        servo, p = self.servo, self.params
        done, taken_now, self._ip_taken, self._ip_last, steady, in_window, fe_since, tripped = interpolate_block(
            times, dt, state, np.array(self.ip_buffer, dtype=float), self._ip_start, self._ip_step, self._ip_taken,
            self._ip_last, steady, servo.omega, float(p[c.POSITION_WINDOW]), float(p[c.FOLLOWING_ERROR_WINDOW]),
            float(p[c.FOLLOWING_ERROR_TIMEOUT]), _nan_for_none(self.in_window_since), _nan_for_none(self.fe_since),
            x, xd)
        servo.load_block_state(state, steady)
        for _ in range(taken_now):
            self.ip_buffer.popleft()
        self.demand_done = not self.ip_buffer
        self.target = servo.p
        self._now = float(times[done - 1])
        self.in_window_since = None if math.isnan(in_window) else in_window
        self.fe_since = None if math.isnan(fe_since) else fe_since
        if tripped:
            self.following_error = True
            self.raise_fault(0x8611)
        return done

    def _finish_homing(self) -> None:
        self.servo.shift(self.params[c.HOME_OFFSET] - self.servo.p)
        self.target = self.servo.p
        self.homing_attained, self.homing_active = True, False

    def _monitor(self, now: float) -> None:
        servo, p = self.servo, self.params
        window = p[c.POSITION_WINDOW]
        if self.demand_done and servo.settled_command() and abs(servo.x - self.target) <= window:
            if self.in_window_since is None:
                self.in_window_since = now
        else:
            self.in_window_since = None
        fe_window = p[c.FOLLOWING_ERROR_WINDOW]
        enabled = self.state == PowerState.OPERATION_ENABLED
        if enabled and fe_window and abs(servo.cmd - servo.x) > fe_window:
            if self.fe_since is None:
                self.fe_since = now
            if now - self.fe_since > p[c.FOLLOWING_ERROR_TIMEOUT] / 1000.0:
                self.following_error = True
                self.raise_fault(0x8611)
        else:
            self.fe_since = None

    # --- fault injection -------------------------------------------------------------------------
    def inject(self, kind: str) -> None:
        """Make this drive misbehave the way ``kind`` says (one of :data:`INJECTABLE`)."""
        if kind == "emcy":
            self._emcy.append((0x4310, 0x09))  # over-temperature warning; the drive keeps running
        elif kind == "drive_fault":
            self.raise_fault(0x2310, emcy=False)  # visible in the statusword only
        elif kind == "heartbeat_loss":
            self.silent = True
            self.network.unsubscribe(self.node.sdo.rx_cobid, self.node.sdo.on_request)
        elif kind == "following_error":
            self.servo.disturbance = -math.copysign(self.counts_per_rev / 360.0, self.servo.cmd - self.servo.x)
        elif kind == "limit_switch":
            self.limit_switch = True
            self.raise_fault(0x8612)
        elif kind == "sdo_timeout":
            self.network.unsubscribe(self.node.sdo.rx_cobid, self.node.sdo.on_request)
        elif kind == "reboot":  # a power glitch: the drive boots again, unconfigured, its motor off
            self._reset_application()
            self._power_on()
        elif kind == "sdo_abort":
            self.network.unsubscribe(self.node.sdo.rx_cobid, self.node.sdo.on_request)
            self.network.subscribe(self.node.sdo.rx_cobid, self._refuse_sdo)
        else:
            raise ValueError(f"unknown fault {kind!r}; expected one of {', '.join(INJECTABLE)}")

    def _refuse_sdo(self, can_id: int, data: bytearray, timestamp: float) -> None:
        index, subindex = struct.unpack_from("<HB", data, 1)
        self.network.send_message(self.node.sdo.tx_cobid, struct.pack("<BHBL", 0x80, index, subindex, _REFUSED))


def _nan_for_none(value: float | None) -> float:
    return math.nan if value is None else value
