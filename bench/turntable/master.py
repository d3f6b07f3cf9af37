"""The CANopen master: SYNC cycles, station time, NMT start-up, its own heartbeat and fault supervision.

Station time comes from the injected :class:`Pacing`: on hardware the host's monotonic clock at
each TPDO's reception (a clock that does not stretch with a loaded host or bus, unlike the SYNC
count), or the drives' own time stamps where they send them. Every supervision time-out (heartbeat
loss, set-point handshake, settling) is measured in station time; the only wall-clock time-out is
the watchdog for a bus on which no cycle completes at all. NMT commands are addressed to the
bench's drives by node id, never to node 0: a lab bus carries other devices. The master produces
its own heartbeat, which every drive consumes (0x1016) to stop by itself when the bench dies.
"""

from __future__ import annotations

import contextlib
import logging
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import can
import canopen

from bench.errors import error_text
from bench.station import Station
from bench.turntable import cia402 as c
from bench.turntable.axis import Axis
from bench.turntable.dictionary import drive_dictionary
from bench.turntable.errors import OtherMasterError, TurntableFault
from bench.turntable.other_master import OtherMasterWatch
from bench.turntable.pacing import IDLE_WALL_PERIOD, SAMPLED_COMMAND_WALL_PERIOD, SAMPLED_IDLE_WALL_PERIOD, Pacing
from bench.turntable.recorder import CanRecorder, RecordingNetwork

log = logging.getLogger(__name__)

HEARTBEAT_LOSS_PERIODS = 2.5
"""A drive whose heartbeat is older than this many periods is lost (detected within three)."""

STOP_TIMEOUT = 3.0
"""Station seconds the drives get to come to rest after a quick stop, before the fault is raised."""

LISTEN_HEARTBEATS = 3
"""Before its first NMT or SYNC the master listens this many of its heartbeat periods for another master."""

BOOT_TIMEOUT = 5.0
"""Station seconds a drive may take to boot after NMT reset communication."""


class Master:
    """Owns the bus for one session; axes, procedures and the CLI go through it."""

    def __init__(self, station: Station, pacing: Pacing, log_path: Path,
                 bus_kwargs: dict[str, object] | None = None) -> None:
        self.station = station
        self.pacing = pacing
        self.sync_period = station.turntable.sync_period
        self.heartbeat_period = station.turntable.heartbeat_period
        self.silence_timeout = station.turntable.silence_timeout
        self.recorder = CanRecorder(log_path)
        self.network = RecordingNetwork(self.recorder)
        self.other_master = OtherMasterWatch({axis.node_id for axis in station.axes},
                                             station.turntable.master_node_id)
        self.network.listeners.append(self.other_master)
        self.network.on_command = self._command_sent
        self._epoch = time.monotonic()
        self._started = False
        self._heartbeat_stop = threading.Event()
        self._heartbeat_thread: threading.Thread | None = None
        self._heartbeat_sent: float | None = None
        """Host monotonic time of the master's last heartbeat sent (None before the first)."""
        self._last_stall: tuple[float, float] | None = None
        """(heartbeat gap, s; host monotonic time it ended) of the bench's last stall past the consumer time."""
        self.sync_gaps: list[float] = []
        """Wall intervals between the last SYNCs sent (hardware pacing), s: the producer's period, checked."""
        self._last_sync_wall: float | None = None
        self._next_sync: float | None = None
        self.cycle = 0
        self.completed = 0
        """The last SYNC cycle whose samples are in (``cycle`` is the last one sent)."""
        self.fault: TurntableFault | None = None
        self._fault_reported = False
        self._fault_settled = False
        """The first reporter of the latched fault has waited for the drives to stop: the others may return."""
        self._settling: int | None = None
        """The thread waiting for that (a second Ctrl-C's handler may run on it, inside its wait); None once its
        wait was cut short, until another caller takes the wait over."""
        self._cycle_done = threading.Condition()
        self._arrived: set[str] = set()
        self._first_arrival = 0.0
        self._stop = threading.Event()
        self._wake = threading.Event()
        """Set by a command to the drives (and by close): ends a sampled station's lazy wait for the next SYNC."""
        self._commanded = False
        """A command went to the drives since the last SYNC: a sampled station's table attends until a SYNC."""
        self._tripping = threading.Lock()
        self._stop_sent: set[str] = set()
        """The axes the latched fault's quick stop was sent to (its frame on the bus)."""
        self._stop_time = 0.0
        self._stop_report: str | None = None
        self._bus_gone = False
        """A quick stop's send failed on the bus itself (not on a drive not yet configured)."""
        self.clock = pacing.clock
        """Where station time comes from now: the pacing's, or "drive" once every drive is found to stamp
        its TPDOs (0x1013) with a clock that runs (checked at start)."""
        self._last_stamps: dict[str, int] = {}  # axis: its last raw 0x1013 stamp
        self._clock_axis: str | None = None  # the drive whose stamps advance station time
        self._drive_us: int | None = None
        self._waiters = 0
        self._fault_listeners: list[Callable[[TurntableFault], None]] = []
        self._sample_listeners: list[Callable[[str], None]] = []
        self.axes: dict[str, Axis] = {}
        self._connect(bus_kwargs)
        self._thread = threading.Thread(target=self._run, name="bench-sync", daemon=True)

    def _connect(self, bus_kwargs: dict[str, object] | None) -> None:
        """One remote node per axis, then the bus (``bus_kwargs``, default the station's ``[can]``); an interface
        the kernel refuses is a CAN error named with its cause, and the CAN log is closed behind it."""
        for config in self.station.axes:
            node = canopen.RemoteNode(config.node_id, drive_dictionary())
            node.sdo.RESPONSE_TIMEOUT = self.station.turntable.sdo_timeout
            self.network.add_node(node)
            self.axes[config.name] = Axis(config, node, self)
        try:
            self.network.connect(**(bus_kwargs or self.station.can.bus_kwargs()))
        except Exception as exc:
            self.recorder.stop()
            if isinstance(exc, OSError):  # the kernel refused the interface (no SocketCAN, no such device): a CAN
                raise can.CanInitializationError(error_text(exc)) from exc  # error, named with its cause (diagnose)
            raise

    @property
    def time(self) -> float:
        """Station time now, s: the drives' time stamps where they send them, else the host's monotonic
        clock (hardware) or SYNC count x period (a table stepped by SYNC)."""
        if self.clock == "drive" and self._drive_us is not None:
            return self._drive_us * 1e-6
        return self._base_time()

    def _base_time(self) -> float:
        if self.pacing.clock == "reception":
            return time.monotonic() - self._epoch
        return self.cycle * self.sync_period

    def received_time(self) -> float | None:
        """Station time of a frame received now (host monotonic clock at reception), or None when station
        time comes from the drives or the SYNC count (the sample is then stamped by those)."""
        return time.monotonic() - self._epoch if self.clock == "reception" else None

    def sync_period_check(self) -> tuple[float, float] | None:
        """(mean, largest) wall interval of the recent SYNCs, s, or None before two were sent."""
        gaps = list(self.sync_gaps)
        return (sum(gaps) / len(gaps), max(gaps)) if gaps else None

    def observe_drive_time(self, axis: str, stamp_us: int) -> None:
        """A drive's 0x1013 time stamp (UNSIGNED32 us, wraps every 71.6 min). One drive's clock advances
        station time, by its stamps' increments (never back), from where station time stood at its first
        stamp (no jump); drives' clocks are never mixed. When that drive no longer sends PDOs, the next
        drive that does takes over from the present station time."""
        with self._cycle_done:
            if self._drive_us is None:
                self._drive_us = round(self._base_time() * 1e6)
            clock = self._clock_axis
            if clock is None or (clock != axis and not self.axes[clock].pdo_live):
                self._clock_axis = clock = axis
                self._last_stamps[axis] = stamp_us  # taking over: no step from a stale stamp
            if axis == clock:
                step = (stamp_us - self._last_stamps.get(axis, stamp_us)) & 0xFFFFFFFF
                if step < 0x80000000:
                    self._drive_us += step
            self._last_stamps[axis] = stamp_us

    # --- start-up and shut-down --------------------------------------------------------------------
    def start(self) -> None:
        """Start SYNC; NMT reset communication, wait for every boot-up, configure over SDO, NMT start. The first
        start listens for another master first and refuses, sending nothing, if it hears one."""
        if not self._thread.is_alive():
            self._refuse_other_master()
            self._thread.start()
        self._started = True
        self._start_heartbeat()
        for axis in self.axes.values():
            axis.booted = False
            axis.statusword = None  # wait for fresh TPDOs after NMT start
            axis.pdo_live = False  # no PDOs outside OPERATIONAL: lockstep must not wait for them
            axis.supervise_heartbeat(None)  # a resetting drive stops its heartbeat until configured
        with self._cycle_done:
            self._cycle_done.notify_all()
        self._nmt(0x82)
        self.wait_until(lambda: all(a.booted for a in self.axes.values()), BOOT_TIMEOUT,
                        lambda: "no boot-up after NMT reset communication",
                        lambda: next((n for n, a in self.axes.items() if not a.booted), None))
        for axis in self.axes.values():
            axis.configure()
        if self.pacing.clock == "reception" and all(a.setup.time_stamped for a in self.axes.values()):
            self.clock = "drive"
        for axis in self.axes.values():
            axis.supervise_heartbeat(self.time)
        self._nmt(0x01)
        self.wait_until(lambda: all(a.statusword is not None for a in self.axes.values()), 1.0,
                        lambda: "no TPDO after NMT start",
                        lambda: next((n for n, a in self.axes.items() if a.statusword is None), None))
        if self.clock == "drive" and self.pacing.clock == "reception":
            self._check_drive_clock()

    def _refuse_other_master(self) -> None:
        """Listen (wall time) before the first frame; another master's SYNC, NMT, RPDO, SDO requests to our drives
        or a heartbeat from our own node id refuse the start (:class:`OtherMasterError`), naming what was heard."""
        listen = max(LISTEN_HEARTBEATS * self.station.turntable.master_heartbeat, 10 * self.sync_period)
        self._stop.wait(listen)
        heard = self.other_master.heard()
        self.other_master.commands()  # counted from here on: a running master's fault
        if heard is not None:
            raise OtherMasterError(f"another master is on the CAN bus of station {self.station.name}: heard {heard} "
                                   f"in {listen:g} s; the bench sends nothing while another master has the table")

    def _check_drive_clock(self) -> None:
        """Drives that map 0x1013 must show a clock that runs with the host's (within a factor of two over
        20 SYNC periods); otherwise station time stays on the host's clock at reception."""
        wall0, stamp0 = time.monotonic(), self._drive_us
        self._stop.wait(20 * self.sync_period)
        wall, stamped = time.monotonic() - wall0, ((self._drive_us or 0) - (stamp0 or 0)) * 1e-6
        if stamp0 is None or not 0.5 * wall < stamped < 2.0 * wall:
            self.clock = "reception"

    def _nmt(self, command: int) -> None:
        """An NMT command to each of the bench's drives by node id (never node 0, every node on the bus)."""
        for axis in self.axes.values():
            axis.node.nmt.send_command(command)

    def _start_heartbeat(self) -> None:
        """The master's own heartbeat (0x700 + master_node_id, state OPERATIONAL), on its own thread and the
        wall clock: the drives consume it to know the bench is alive."""
        if self._heartbeat_thread is not None:
            return
        tt = self.station.turntable
        cob_id, period = 0x700 + tt.master_node_id, tt.master_heartbeat

        def produce() -> None:
            due = time.monotonic()
            while not self._heartbeat_stop.is_set():
                self._note_stall()  # before this heartbeat: a late one must not hide that the bench stalled
                try:
                    self.network.send_message(cob_id, b"\x05")
                    self._heartbeat_sent = time.monotonic()
                except Exception as exc:  # the bus is gone: the drives will notice, and the bench stops too
                    if not self._heartbeat_stop.is_set():
                        self.trip(None, f"the master's heartbeat could not be sent: {type(exc).__name__}: {exc}")
                    return
                due = max(due + period, time.monotonic())  # a fixed schedule: no drift under load
                self._heartbeat_stop.wait(due - time.monotonic())

        self._heartbeat_thread = threading.Thread(target=produce, name="bench-heartbeat", daemon=True)
        self._heartbeat_thread.start()

    def _note_stall(self) -> None:
        """The heartbeat thread, before each heartbeat: a gap since the last one longer than the drives' consumer time
        means the bench itself stalled (SIGSTOP, a host that did not schedule it), and is kept for the fault that
        follows (the drives' EMCY 0x8130, their quick stop) to name as its cause."""
        gap = self._stall_gap()
        if gap is not None:
            self._last_stall = (gap, time.monotonic())

    def _stall_gap(self) -> float | None:
        """The heartbeat's gap now, s, if it is longer than the drives' consumer time (0: no supervision, a stall
        stops nothing), else None."""
        limit = self.station.turntable.drive_supervision
        if limit <= 0 or self._heartbeat_sent is None or self._heartbeat_stop.is_set():
            return None
        gap = time.monotonic() - self._heartbeat_sent
        return gap if gap > limit else None

    def _stall_cause(self) -> str | None:
        """Why a fault latched now is the bench's own: its heartbeat is overdue past the drives' consumer time, or
        was within the last two consumer times; else None."""
        limit = self.station.turntable.drive_supervision
        gap = self._stall_gap()
        if gap is None and self._last_stall is not None and time.monotonic() - self._last_stall[1] < 2 * limit:
            gap = self._last_stall[0]
        if gap is None:
            return None
        return (f"the bench stalled: its heartbeat went unsent for {gap:.2f} s of wall time (the drives stop after "
                f"{limit:g} s without it), so the drives stopped the table by themselves")

    def close(self) -> None:
        """Disable the drives (brakes hold), end their supervision of the master, NMT pre-operational,
        stop SYNC and the heartbeat, flush and close the log. A master that never started (a read-only
        status) sends nothing."""
        try:
            if self._started and self.fault is None and not self._stop.is_set():
                for axis in self.axes.values():
                    axis.send_controlword(c.CW_SHUTDOWN)
                self._await_disabled()
                if self.fault is None:  # a drive that stayed enabled was quick-stopped: no orderly leave
                    for axis in self.axes.values():
                        axis.pdo_live = False
                    if self.station.turntable.drive_supervision > 0:
                        for axis in self.axes.values():
                            axis.end_supervision()
                    self._nmt(0x80)
        finally:
            self._stop.set()
            self._wake.set()
            with self._cycle_done:
                self._cycle_done.notify_all()
            if self._thread.is_alive():
                self._thread.join(timeout=5.0)
            self._heartbeat_stop.set()
            if self._heartbeat_thread is not None:
                self._heartbeat_thread.join(timeout=1.0)
            # the end marker before the notifier stops (which would close the log as a plain listener)
            self.recorder.stop(f"closed{'' if self.fault is None else f' after fault: {self.fault}'}")
            self.network.disconnect()

    def _await_disabled(self) -> None:
        """Closing: every drive reports the shutdown (no torque, brakes hold) in a fresh sample before the bus
        goes quiet, so the table's last reading is the closed table's. One that does not within STOP_TIMEOUT is
        quick-stopped by the wait, and the log's end marker names the fault."""
        try:
            self.wait_until(lambda: all(a.at_rest(self.time) for a in self.axes.values()), STOP_TIMEOUT,
                            lambda: "drive still enabled after the shutdown at close",
                            lambda: next((n for n, a in self.axes.items() if not a.at_rest(self.time)), None))
        except TurntableFault:
            pass  # latched (the quick stop sent): the close skips the orderly steps, as after any fault

    # --- the SYNC cycle ----------------------------------------------------------------------------
    def add_sample_listener(self, callback: Callable[[str], None]) -> Callable[[], None]:
        """``callback(axis name)`` on the notifier thread as each drive's cycle sample is complete (its
        ``sample_time`` and ``position`` then belong together): every sample, none skipped, for a
        trajectory's record. Keep it short; returns the function that removes it."""
        self._sample_listeners = [*self._sample_listeners, callback]

        def remove() -> None:
            self._sample_listeners = [each for each in self._sample_listeners if each is not callback]
        return remove

    def tpdo_arrived(self, axis: str) -> None:
        """Called by an axis from the notifier thread when its cycle TPDO came in."""
        for listener in self._sample_listeners:
            listener(axis)
        with self._cycle_done:
            if not self._arrived:
                self._first_arrival = time.monotonic()
            self._arrived.add(axis)
            self._cycle_done.notify_all()

    def _run(self) -> None:
        try:
            while not self._stop.is_set():
                self._one_cycle()
        except Exception as exc:  # the bus failed: record it for the waiting procedure
            self.trip(None, f"SYNC cycle failed: {type(exc).__name__}: {exc}")

    def _one_cycle(self) -> None:
        started = time.monotonic()
        this_cycle = self.cycle + 1
        expected = {name for name, axis in self.axes.items() if axis.pdo_live} if self.pacing.lockstep else set()
        with self._cycle_done:
            self._arrived.clear()
        self.cycle += 1
        if not self.pacing.lockstep:
            if self._last_sync_wall is not None:
                self.sync_gaps = [*self.sync_gaps[-99:], started - self._last_sync_wall]
            self._last_sync_wall = started
        # a sampled station's SYNC carries the counter byte while a procedure waits on the table, so
        # the simulation that paces the station keeps its clock close to this master's samples
        self._commanded = False
        self.network.sync.transmit(1 if self.pacing.drive_time and self._waiters else None)
        if expected:
            self._await_tpdos(expected, started)
        wall_period = self.pacing.wall_period
        if self.pacing.lockstep and not expected:
            wall_period = max(wall_period, IDLE_WALL_PERIOD)
        lazy = self.pacing.drive_time and not self._waiters  # nobody waits on a sampled station: sample lazily
        if lazy:
            wall_period = max(wall_period, SAMPLED_IDLE_WALL_PERIOD)
        if self.pacing.lockstep:
            remaining = started + wall_period - time.monotonic()
        else:  # the SYNC producer on a fixed schedule: a late cycle is made up, so the period holds on average
            self._next_sync = max((self._next_sync or started) + wall_period, time.monotonic() - wall_period)
            remaining = self._next_sync - time.monotonic()
        if remaining > 0 and lazy:
            self._lazy_wait(started + wall_period)
        elif remaining > 0:
            self._stop.wait(remaining)
        self._supervise()
        with self._cycle_done:
            self.completed = this_cycle
            self._cycle_done.notify_all()

    def _command_sent(self) -> None:
        self._commanded = True
        self._wake.set()

    def _lazy_wait(self, until: float) -> None:
        """Until ``until`` (monotonic), or sooner after a command: a sampled station's table attends from a
        command to the next SYNC (its unit holds the clock at the last sample meanwhile), so a command sent
        outside a wait (an SDO read of a status, a controlword) must not keep it waiting the whole lazy period
        (in the default acceptance campaign such waits held the unit for about 12 s of its minute)."""
        while not self._stop.is_set():
            if self._commanded:
                until = min(until, time.monotonic() + SAMPLED_COMMAND_WALL_PERIOD)
            remaining = until - time.monotonic()
            if remaining <= 0:
                return
            self._wake.wait(remaining)
            self._wake.clear()

    def _await_tpdos(self, expected: set[str], started: float) -> None:
        """Lockstep: wait for this cycle's TPDOs. A simulation that is merely slow delays all
        drives alike, so wait as long as nobody answered (up to the silence watchdog); a drive
        that stays silent while the others answered is not waited for again until it speaks
        (its heartbeat supervision, in station time, then decides)."""
        with self._cycle_done:
            while not expected <= self._arrived and not self._stop.is_set():
                expected = {name for name in expected if self.axes[name].pdo_live}  # NMT may stop PDOs
                if not expected:
                    return
                now = time.monotonic()
                if self._arrived:
                    remaining = self._first_arrival + self.pacing.lockstep_timeout - now
                else:
                    remaining = started + self.silence_timeout - now
                if remaining <= 0:
                    break
                self._cycle_done.wait(remaining)
            silent = expected - self._arrived
        for name in silent:
            self.axes[name].pdo_live = False
        if silent == expected and not self._stop.is_set():
            self.trip(None, f"no TPDO from any drive for {self.silence_timeout:g} s of wall time (bus silent)")

    def _supervise(self) -> None:
        failure = self.network.failure()  # the CAN log (a full disk) or the receive thread
        if failure is not None:
            self.trip(None, failure)
            return
        commands = self.other_master.commands()
        if commands is not None:
            self.trip(None, f"another master on the bus commands the drives: {commands}")
            return
        now = self.time
        for name, axis in self.axes.items():
            cause = axis.check(now, HEARTBEAT_LOSS_PERIODS * self.heartbeat_period)
            if cause is not None:
                self.trip(name, cause)
                return

    # --- faults --------------------------------------------------------------------------------------
    def add_fault_listener(self, callback: Callable[[TurntableFault], None]) -> None:
        """``callback(fault)`` runs once, on the thread that latched the first fault, after the quick
        stop was sent: keep it short and never block (a station supervisor's hook)."""
        self._fault_listeners.append(callback)

    def trip(self, axis: str | None, cause: str) -> TurntableFault:
        """Quick-stop every axis and latch the first fault; later ones add nothing. The quick stop goes to every
        axis before anything else, each on its own (a send that fails skips no other axis); never raises."""
        first = False
        with self._tripping:
            if self.fault is None:
                first = True
                stalled = self._stall_cause()  # the root cause of whatever was seen after a stall
                axis, cause = (None, stalled) if stalled else (axis, cause)
                self.fault = TurntableFault(axis, cause, self.time)
                self._stop_time = self.fault.station_time
                for name, each in self.axes.items():
                    try:
                        each.send_controlword(c.CW_QUICK_STOP)
                        self._stop_sent.add(name)
                    except (OSError, can.CanError):  # a dead bus cannot carry the quick stop; the stop report says so
                        self._bus_gone = True
                    except Exception:  # a drive not yet configured (no RPDO mapped): the next axis still gets its stop
                        pass
        with self._cycle_done:
            self._cycle_done.notify_all()
        if first:
            self.recorder.mark(f"fault latched: {self.fault}")  # flushed: nothing before a crash is lost
            for listener in list(self._fault_listeners):
                try:
                    listener(self.fault)
                except Exception as exc:  # the stop is sent and the fault latched: a failed hook changes neither
                    log.error("fault listener failed after %s: %s: %s", self.fault, type(exc).__name__, exc)
        return self.fault

    def stop_report(self) -> str | None:
        """What the quick stop of the latched fault achieved, as confirmed by the drives: "quick stop sent to 3 axes,
        3 confirmed at rest" (a drive confirms in a sample taken after the stop), or "bus gone: …" when no drive
        was heard after it. None without a fault; fixed once the first reporter's wait for rest is over."""
        if self.fault is None:
            return None
        if self._stop_report is not None:
            return self._stop_report
        now, since = self.time, self._stop_time
        heard = [name for name, a in self.axes.items() if a.statusword is not None and a.sample_time > since]
        rest = [name for name in heard if self.axes[name].at_rest(now)]
        sent = f"quick stop sent to {len(self._stop_sent)} of {len(self.axes)} axes"
        if not heard:
            gone = "bus gone: " if self._bus_gone or self.network.failure() is not None else ""
            return f"{gone}the stop could not be confirmed ({sent}, no drive heard since)"
        if len(self._stop_sent) == len(self.axes):
            sent = f"quick stop sent to {len(self.axes)} axes"
        others = [name for name in self.axes if name not in rest]
        return f"{sent}, {len(rest)} confirmed at rest" + (f" (not confirmed: {', '.join(others)})" if others else "")

    def fail(self, axis: str | None, cause: str) -> TurntableFault:
        """Trip, then let the drives come to rest: the returned fault is for ``raise``."""
        self.trip(axis, cause)
        return self._settled_fault()

    def latched(self) -> TurntableFault:
        """The fault already latched (for ``raise``), after the drives came to rest."""
        return self._settled_fault()

    def _settled_fault(self) -> TurntableFault:
        """The latched fault, once the quick stop took effect on every drive still talking. Every caller waits
        for that (the one whose return ends a campaign may be any of them); the first does the waiting, under
        attention, and its deadline runs from a fresh sample as in :meth:`_wait` (a sampled station's last
        sample may stand far behind its clock, and a deadline from there would pass at the next sample)."""
        with self._cycle_done:
            first = self._claim_settling()
            if first:
                self._waiters += 1
                try:
                    self._await_rest()
                except BaseException:  # its wait cut short (a second Ctrl-C in the main thread): another takes it over
                    self._settling = None
                    self._cycle_done.notify_all()
                    raise
                finally:
                    self._waiters -= 1
        if first:
            try:
                self._add_error_code()  # SDO: outside the lock the notifier thread needs
            finally:
                fault, self._stop_report = self.fault, self.stop_report()
                self.fault = TurntableFault(fault.axis, fault.cause, fault.station_time, self._stop_report)
                with self._cycle_done:
                    self._fault_settled = True
                    self._cycle_done.notify_all()
        return self.fault

    def _claim_settling(self) -> bool:
        """Cycle lock held: True if this thread is to wait for the drives to rest, as the first to report the fault
        or in place of a first whose wait was cut short; else False once the one waiting is done (or a reset), at
        once for a signal handler nested in that one's own wait."""
        if not self._fault_reported:
            self._fault_reported = True
            self._settling = threading.get_ident()
            return True
        while self._fault_reported and not self._fault_settled:
            if self._settling is None:
                self._settling = threading.get_ident()
                return True
            if self._settling == threading.get_ident():
                return False
            self._cycle_done.wait(self.silence_timeout)
        return False

    def _await_rest(self) -> None:
        """Cycle lock held: until every drive is at rest in a sample taken after the quick stop (the one that
        confirms it), for at most STOP_TIMEOUT station seconds from a fresh sample (and STOP_TIMEOUT plus the
        silence watchdog of wall time, in case station time stalls)."""
        expired = self._fresh_deadline(STOP_TIMEOUT)
        wall_deadline = time.monotonic() + STOP_TIMEOUT + self.silence_timeout
        while not all(a.at_rest(self.time) and a.sample_time > self._stop_time for a in self.axes.values()):
            if expired():
                return
            if not self._cycle_done.wait(self.silence_timeout) or time.monotonic() > wall_deadline:
                return

    def _add_error_code(self) -> None:
        """A drive in FAULT: name its error code 0x603F (read here, never from the SYNC thread)."""
        fault = self.fault
        if fault.axis is not None and fault.cause.startswith("drive in"):
            detail = self.axes[fault.axis].error_code_text()
            if detail:
                self.fault = TurntableFault(fault.axis, f"{fault.cause}, {detail}", fault.station_time)

    def clear_fault(self) -> None:
        self.fault = self._stop_report = None
        self._stop_sent = set()
        self._bus_gone = False
        self._fault_reported = self._fault_settled = False

    @contextlib.contextmanager
    def attention(self) -> Iterator[None]:
        """A command and the waits on it: a sampled station keeps its clock close to this master's samples
        from before the first frame of the command to the end of the last wait."""
        with self._cycle_done:
            self._waiters += 1
        try:
            yield
        finally:
            with self._cycle_done:
                self._waiters -= 1

    def wait_until(self, predicate: Callable[[], bool], timeout: float, what: Callable[[], str],
                   axis: Callable[[], str | None] = lambda: None) -> None:
        """Block until ``predicate`` holds, for at most ``timeout`` station seconds.

        A time-out, a latched fault or a bus on which no cycle completes for
        ``silence_timeout`` wall seconds raises :class:`TurntableFault`.
        """
        with self._cycle_done:
            self._waiters += 1
            try:
                if self._wait(predicate, timeout, what, axis):
                    return
            finally:
                self._waiters -= 1
        raise self._settled_fault()  # outside the lock: it may need the notifier thread (SDO)

    def _wait(self, predicate: Callable[[], bool], timeout: float, what: Callable[[], str],
              axis: Callable[[], str | None]) -> bool:
        """The body of :meth:`wait_until`, cycle lock held: True once ``predicate`` holds, False on a fault.

        On a sampled (drive-time) station the last sample may be far behind the station: the time-out
        then runs from the first sample of a cycle sent after the wait began, and expires only on a
        later one.
        """
        expired = self._fresh_deadline(timeout)
        while self.fault is None:
            if predicate():
                return True
            if expired():
                self.trip(axis(), f"{what()} within {timeout:g} s")
                break
            cycle = self.cycle
            if not self._cycle_done.wait(self.silence_timeout) and self.cycle == cycle:
                self.trip(None, f"no SYNC cycle completed for {self.silence_timeout:g} s of wall time "
                                "(bus silent)")
        return False

    def _fresh_deadline(self, timeout: float) -> Callable[[], bool]:
        """Cycle lock held: a test of ``timeout`` station seconds having passed since now. On a sampled station
        the count starts at the first sample of a cycle sent after this call, and ends only on a later one."""
        start = self.cycle  # samples of cycles sent after this one were taken after the wait began
        deadline = None if self.clock == "drive" else self.time + timeout

        def expired() -> bool:
            nonlocal deadline
            if deadline is None and self.completed > start:
                deadline = self.time + timeout
            return deadline is not None and self.time >= deadline and self.completed >= start + 2
        return expired

    def fresh_sample(self) -> None:
        """Wait for a cycle sent after this call to complete. Under :meth:`attention` a sampled station's clock
        then stands within its sample lead of ``time``; before, its unit may have run the table a block or more
        past the last sample, which a trajectory's start time (``time`` when the drives start) must not miss."""
        target = self.cycle + 1
        self.wait_until(lambda: self.completed >= target, 2 * self.sync_period + 1.0,
                        lambda: "no SYNC cycle completed")

    def wait_cycles(self, n: int) -> None:
        target = self.cycle + n
        self.wait_until(lambda: self.cycle >= target, n * self.sync_period * 2 + 1.0,
                        lambda: f"{n} SYNC cycles not completed")

