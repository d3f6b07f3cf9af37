"""The simulated 3-axis table: three simulated drives on a virtual CAN bus, on a simulated clock.

Pacing: the bench's master sends SYNC; each SYNC advances the table's clock by one SYNC
period (``advance_to``), after which every drive sends its EMCYs, its heartbeat if due
and its synchronous TPDOs. The master sends the next SYNC once those TPDOs arrived, so
the simulation runs in lockstep with the master, as fast as both sides go (or paced to
``[simulation] speed``), with nothing queueing up.
"""

from __future__ import annotations

import math
import threading
import time

import can
import canopen
import numpy as np
from scipy.spatial.transform import Rotation

from bench.sim.clock import SimClock
from bench.sim.table.drive import SimulatedDrive
from bench.sim.virtual_bus import INTERFACE
from bench.station import AXIS_NAMES, Station

INTERNAL_PERIOD = 1e-3
"""Fixed integration step of the servo dynamics, s."""

MASTER_GONE_S = 0.5
"""Wall seconds without any frame from the master after which a waiting master is taken to have left."""

SUPERVISION_PERIOD = 0.02
"""Wall seconds between the drives' checks of the master's heartbeat (their consumer heartbeat timer)."""

STALLED_TIMER = 0.25
"""Wall seconds the supervision timer may wake late before the station's own process counts as stalled: its drives
were not running either, so they re-arm instead of blaming the master (a bench with the station in its process)."""

HISTORY_SECONDS = 30.0
"""How far back the true platform motion can be asked for, s."""


TRAJECTORY_SAMPLE_LEAD = 0.5
"""Longest a unit may run the table past an attentive master's last sample in a trajectory, s."""

FIFO_MARGIN = 0.25
"""Station time of set-points every interpolating drive must still hold beyond where the longer lead takes the
table, s."""


class SimulatedTable:
    """Simulated CiA 402 turntable; the source of truth about the platform's orientation.

    Interface for the simulated unit (all times are simulated seconds on ``clock``, which
    equal the bench's station time):

    - ``clock``: the :class:`SimClock` the table runs on; ``clock.subscribe(f)`` calls
      ``f(t0, t1)`` after each advance, in the simulator's thread, while the next SYNC
      waits (so a slow listener slows the station instead of queueing data; a listener
      must therefore never wait for the master or the turntable API);
    - ``advance_to(t)``: integrate to ``t`` on the fixed ``INTERNAL_PERIOD`` (1 ms)
      and make heartbeats due; in a station the master's SYNC calls it (one SYNC
      period per SYNC), call it yourself only for a table with no master;
    - ``platform_to_ned(times)``: true inner-platform -> NED ``Rotation``, with the
      ``[simulation]`` installation errors, for times within the last ``HISTORY_SECONDS``
      up to ``clock.now``; angles are linear within each 1 ms step;
    - ``platform_rate(times)``: (N, 3) angular rate of the platform relative to NED, in
      platform axes, rad/s; constant within each step, so its integral matches
      ``platform_to_ned`` exactly;
    - ``mount`` (true body -> platform) and ``body_to_ned(times)``;
    - ``axis_motion(times)``: true (outer, middle, inner) angles and rates;
    - ``advance_at_least(t)``: whole SYNC periods up to ``t``, for a table no master paces;
    - ``paced_externally``: set it when something else (a simulated unit) advances the clock;
      SYNC then only samples; ``last_sync`` and ``master_waiting`` tell when it last did and
      whether the master attends to the table;
    - ``inject(axis, kind)``: a fault at the next step (``drive.INJECTABLE``);
      ``injected`` lists what was injected when.
    """

    def __init__(self, station: Station, channel: str) -> None:
        sim = station.simulation
        if sim is None:
            raise ValueError(f"{station.source}: no [simulation] section, this station drives hardware")
        self.station = station
        self.clock = SimClock()
        self.sync_period = station.turntable.sync_period
        self.install = sim.installation.base_to_ned()
        self.mount = sim.true_mount(station.mount)
        self.rad_per_count = np.array([axis.rad_per_count for axis in station.axes])
        self._lock = threading.RLock()
        self._sampled = threading.Condition(self._lock)
        """Notified when a SYNC is answered: a unit held at the master's last sample waits on it."""
        self._pending: list[tuple[str, str]] = []
        self._scheduled = sim.fault
        self.injected: list[tuple[float, str, str]] = []
        """(simulated time, axis, kind) of every fault injected so far."""
        rng = np.random.default_rng(sim.seed)
        self.network = canopen.Network(can.Bus(interface=INTERFACE, channel=channel, ignore_config=True))
        self.network.NOTIFIER_CYCLE = 0.05  # s; quick disconnect
        self.drives = {
            axis.name: SimulatedDrive(self.network, axis.node_id, axis.counts_per_rev, sim.servo_bandwidth,
                                      sim.position_noise / axis.rad_per_count, rng)
            for axis in station.axes
        }
        self._servos = [self.drives[name].servo for name in AXIS_NAMES]
        self._scale = [float(x) for x in self.rad_per_count]
        self._sync_count = 0
        self.paced_externally = False
        """True when something else advances the clock (``advance_at_least``): SYNC only samples."""
        self.last_sync = 0.0
        """Simulated time of the last SYNC answered (the master's latest sample)."""
        self.last_heard = time.monotonic()
        """Host monotonic time of the master's last SYNC or command."""
        self.last_sync_heard = -math.inf
        """Host monotonic time of the master's last SYNC."""
        self.sample_lead = 0.2
        """How far (s) the unit may take the table past an attentive master's last sample (and its longest step)."""
        self.trajectory_sample_lead = TRAJECTORY_SAMPLE_LEAD
        """The same while a drive interpolates from its set-point FIFO (see :meth:`attentive_lead`)."""
        self.held_to_samples = False
        """Keep the table near the master's samples whenever a master is there (a served station, whose
        hardware-paced client sends no SYNC counter byte): its sample gaps then stay small in station time."""
        self.master_waiting = False
        """The master attends to the table: its last SYNC carried the counter byte (``bench.sim.pacing.sampled``), or
        it addressed a drive (NMT, RPDO, SDO request) since."""
        size = int(2 * HISTORY_SECONDS / INTERNAL_PERIOD)
        self._history = np.zeros((size, 7))  # t, three angles, three rates
        self._filled = 0
        self._still: tuple[float, tuple[float, float, float]] | None = None
        """(time of the first step, angles) of the stand-still the table is in, None while it moves."""
        self._record(0.0)
        self._received = 0  # frames put on the simulator's receive queue, and dispatched from it
        self._dispatched = 0
        self._count_frames()
        self._closing = threading.Event()
        self._connect()

    def _connect(self) -> None:
        """On the bus: SYNC answered, the master's commands to our drives heard, and the drives' supervision of
        the master's heartbeat started on the station's own clock."""
        self.network.subscribe(0x80, self._on_sync)
        for cob_id in [0x000] + [base + axis.node_id for axis in self.station.axes for base in (0x200, 0x300, 0x600)]:
            self.network.subscribe(cob_id, self._on_command)
        self.network.connect()
        self._supervision = threading.Thread(target=self._supervise_master, name="sim-drive-supervision", daemon=True)
        self._supervision.start()

    def _supervise_master(self) -> None:
        """The drives' consumer heartbeat on the station's own wall clock, every ``SUPERVISION_PERIOD``: a real-time
        guard, so it runs whatever paces the table (a client reading SDOs can hold the table's clock for ever)."""
        due = time.monotonic() + SUPERVISION_PERIOD
        while not self._closing.wait(max(0.0, due - time.monotonic())):
            late = time.monotonic() - due
            due = time.monotonic() + SUPERVISION_PERIOD
            with self._lock:
                for drive in self.drives.values():
                    drive.supervise_master(stalled=late > STALLED_TIMER)

    # --- pacing ---------------------------------------------------------------------------------
    def _on_sync(self, can_id: int, data: bytearray, timestamp: float) -> None:
        with self._lock:
            self._sync_count += 1
            if not self.paced_externally:
                self.advance_to(self.clock.now + self.sync_period)
            self.master_waiting = len(data) > 0
            self.last_heard = self.last_sync_heard = time.monotonic()
            self.last_sync = self.clock.now
            for drive in self.drives.values():
                drive.transmit(self._sync_count)
            self._sampled.notify_all()

    def _on_command(self, can_id: int, data: bytearray, timestamp: float) -> None:
        self.master_waiting = True  # until a SYNC says otherwise: the master waits on what it commanded
        self.last_heard = time.monotonic()

    def master_attentive(self) -> bool:
        """The master waits on the table (or the table is ``held_to_samples``) and is still there: a client
        that left (or died) mid-wait sends no SYNC to clear ``master_waiting``, so silence for
        ``MASTER_GONE_S`` ends the wait. So does a master that sends no SYNC for that long (stalled, or a client
        that only reads SDOs): no sample will come to hold the table to (a status display's reads once held a
        served table at a stalled bench's last sample, its drives quick-stopping in a clock that did not run)."""
        waiting = self.master_waiting or self.held_to_samples
        now = time.monotonic()
        return waiting and now - self.last_heard < MASTER_GONE_S and now - self.last_sync_heard < MASTER_GONE_S

    def attentive_lead(self) -> float:
        """How far the unit may take the table past an attentive master's last sample now: ``sample_lead``; in a
        trajectory (a drive interpolating) up to ``trajectory_sample_lead``, as far as every drive's FIFO still
        holds ``FIFO_MARGIN`` of set-points beyond.

        Each sample costs a SYNC, six TPDOs and the master's dispatch, so a longer lead saves time: a 300-s
        Scorsby motion ran at 72-85x real time at 0.2 s, 96-109x at 0.4-0.8 s. Why the FIFOs bound it: the
        master tops a drive's FIFO up when it takes a sample, but the unit may run the table on from that sample
        before the top-up arrives, so the drives then hold only what the previous sample's top-up sent. At a
        flat 0.5 s and the master's 1 s of set-points (``bench.turntable.interpolation.LEAD``) that left no
        margin: on a loaded host a FIFO ran dry between two samples, unseen by the master, and the table jerked
        (0.15 deg of pitch against the reference in one campaign of some twenty)."""
        covers = [c for c in (drive.ip_buffered_until for drive in self.drives.values()) if c is not None]
        if not covers:
            return self.sample_lead
        return max(self.sample_lead, min(self.trajectory_sample_lead, min(covers) - FIFO_MARGIN - self.last_sync))

    def wait_for_sample(self, after: float, timeout: float) -> None:
        """Wait until the master samples the table after station time ``after`` (a SYNC answered), at most
        ``timeout`` wall seconds: a unit held at the last sample goes on the moment the next one is taken, instead of
        waking every 0.2 ms to look (some 45 000 times in the default acceptance campaign)."""
        with self._sampled:
            self._sampled.wait_for(lambda: self.last_sync > after, timeout)

    def _count_frames(self) -> None:
        """Count frames into the virtual bus's queue and out of the network's dispatch, which is made
        atomic with the clock: an advance then never overtakes a command already sent."""
        inbox = self.network.bus.queue
        put, notify = inbox.put, self.network.notify

        def counted_put(*args, **kwargs) -> None:
            with self._frames:
                self._received += 1
            self.last_heard = time.monotonic()  # on arrival: a master is there even while dispatch lags
            put(*args, **kwargs)

        def locked_notify(*args) -> None:
            with self._lock:
                try:
                    notify(*args)
                finally:
                    with self._frames:
                        self._dispatched += 1

        self._frames = threading.Lock()
        inbox.put = counted_put
        self.network.notify = locked_notify

    def advance_when_idle(self, t: float) -> bool:
        """Advance to at least ``t`` (whole SYNC periods) unless a frame to the drives is still in flight."""
        with self._lock:
            if self._in_flight():
                return False
            self.advance_at_least(t)
            return True

    def advance_unattended(self, t: float) -> bool:
        """Advance towards ``t`` (whole SYNC periods) while no frame to the drives is in flight and the master does
        not attend; False if a frame or the master's attention stopped it.

        A table at rest or gliding, no fault due, goes to ``t`` in one exact step, which costs microseconds of wall
        time: a frame arriving meanwhile waits no longer than for a small step. A table in motion integrates in
        steps of at most ``sample_lead``, each of which a frame stops before the next (a frame is dispatched, a SYNC
        answered, a fault injected under this lock, so nothing else changes between them)."""
        with self._lock:
            while self.clock.now < t - 1e-9:
                if self._in_flight() or self.master_attentive():
                    return False
                steady = self._steady_until(t) is not None
                self.advance_at_least(t if steady else min(t, self.clock.now + self.sample_lead))
            return True

    def _in_flight(self) -> bool:
        """A frame to the drives is on the simulator's queue, not yet dispatched."""
        with self._frames:
            return self._received != self._dispatched

    def advance_at_least(self, t: float) -> None:
        """Advance in whole SYNC periods until the clock reaches ``t`` (for a table no master paces)."""
        with self._lock:
            if self.clock.now < t - 1e-9:
                periods = math.ceil((t - self.clock.now) / self.sync_period - 1e-9)
                self.advance_to(self.clock.now + periods * self.sync_period)

    def advance_to(self, t: float) -> None:
        """Integrate every axis in equal steps of about ``INTERNAL_PERIOD`` up to exactly ``t``."""
        with self._lock:
            start = self.clock.now
            if t - start < 1e-9:  # nothing to integrate (rounding of the callers' sums)
                return
            resting = self._steady_until(t)
            if resting is not None:  # at rest or at a constant rate: one exact step
                for drive, rests in zip(self.drives.values(), resting):
                    if rests:
                        drive.rest_until(t)
                    else:
                        drive.glide_until(t)
                self._record(t)
                self.clock.advance(t)
                return
            steps = max(1, round((t - start) / INTERNAL_PERIOD))
            dt = (t - start) / steps  # equal steps: the servo's filters assume a steady step
            if self._pending or (self._scheduled is not None and self._scheduled.at <= t):
                for k in range(1, steps + 1):  # a fault lands within the block: every drive step by step
                    now = t if k == steps else start + k * dt
                    self._apply_faults(now)
                    for drive in self.drives.values():
                        drive.step(now, dt)
                    self._record(now)
            else:  # the drives are independent between two frames: each runs the whole block (mode 7 compiled)
                times = start + dt * np.arange(1, steps + 1)
                times[-1] = t
                self._record_block(times, [self.drives[name].advance(times, dt) for name in AXIS_NAMES])
            self.clock.advance(t)

    def _steady_until(self, t: float) -> list[bool] | None:
        """Every drive at rest or gliding at a constant rate, no fault due before ``t`` (one step will do): which
        drives rest (the others glide); None otherwise. Each drive is asked once a step: this runs every step."""
        if self._pending or (self._scheduled is not None and self._scheduled.at <= t):
            return None
        resting = []
        for drive in self.drives.values():
            rests = drive.quiescent()
            if not (rests or drive.gliding(INTERNAL_PERIOD)):
                return None
            resting.append(rests)
        return resting

    def inject(self, axis: str, kind: str) -> None:
        """Inject ``kind`` into ``axis``'s drive at the next simulation step."""
        if axis not in self.drives:
            raise ValueError(f"unknown axis {axis!r}; expected one of {', '.join(AXIS_NAMES)}")
        with self._lock:
            self._pending.append((axis, kind))

    def _apply_faults(self, now: float) -> None:
        if self._scheduled is not None and now >= self._scheduled.at:
            self._pending.append((self._scheduled.axis, self._scheduled.kind))
            self._scheduled = None
        for axis, kind in self._pending:
            self.drives[axis].inject(kind)
            self.injected.append((now, axis, kind))
        self._pending.clear()

    # --- truth ----------------------------------------------------------------------------------
    def _record(self, t: float) -> None:
        """One step's row: the servos as they stand now."""
        (outer, middle, inner), (k0, k1, k2) = self._servos, self._scale  # spelt out: the unit asks it every block
        self._write_rows(np.array([[t, outer.x * k0, middle.x * k1, inner.x * k2,
                                    outer.xd * k0, middle.xd * k1, inner.xd * k2]]))

    def rest_angles(self, t0: float) -> tuple[float, float, float] | None:
        """The (outer, middle, inner) angles, rad, if the table has stood still at them from before ``t0`` up to
        its clock (every recorded step since: zero rates, the same angles); else None.

        :meth:`axis_motion` over any times in (``t0``, ``clock.now``] would give exactly these angles and zero
        rates: this is that answer for a table at rest without the interpolation (the unit asks it every block)."""
        still = self._still
        return still[1] if still is not None and still[0] < t0 else None

    def _record_block(self, times: np.ndarray, tracks: list[tuple[np.ndarray, np.ndarray]]) -> None:
        """:meth:`_record` of every step of a block at once: ``tracks`` the (x, xd) of each axis, counts."""
        self._write_rows(np.column_stack([times] + [x * scale for (x, _), scale in zip(tracks, self._scale)]
                                         + [xd * scale for (_, xd), scale in zip(tracks, self._scale)]))

    def _write_rows(self, rows: np.ndarray) -> None:
        """Rows (t, three angles, three rates) into the history, its older half dropped when it is full, and the
        stand-still marker kept: the one way every step is recorded."""
        self._note_stand_still(rows)
        half = len(self._history) // 2
        rows = rows[-half:]
        if self._filled + len(rows) > len(self._history):
            self._history[:half] = self._history[self._filled - half:self._filled]
            self._filled = half
        self._history[self._filled:self._filled + len(rows)] = rows
        self._filled += len(rows)

    def _note_stand_still(self, rows: np.ndarray) -> None:
        """The stand-still the rows (t, angles, rates) end in, from their first still step at the final angles (or
        from before, if they continue one); None if they end moving."""
        _, outer, middle, inner, *rates = rows[-1].tolist()  # floats: a step's row costs no numpy call
        if any(rates):
            self._still = None
            return
        angles = (outer, middle, inner)
        first = 0
        if len(rows) > 1:  # a block: from its first step still at the final angles
            same = np.all(rows[:, 4:7] == 0.0, axis=1) & np.all(rows[:, 1:4] == rows[-1, 1:4], axis=1)
            first = len(rows) - int(np.argmax(~same[::-1])) if not same.all() else 0
        if first > 0 or self._still is None or self._still[1] != angles:
            self._still = (float(rows[first, 0]), angles)

    def axis_motion(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """True (outer, middle, inner) angles and rates, rad and rad/s, shape (N, 3) each.

        Angles are linear between integration steps and the rate is the step's own
        (constant) rate, so integrating the rate gives exactly the angle change.
        """
        times = np.atleast_1d(np.asarray(times, dtype=float))
        with self._lock:
            recorded = self._history[:self._filled, 0]
            first, last = recorded[0], recorded[-1]
            low = max(int(np.searchsorted(recorded, times.min())) - 1, 0)
            high = int(np.searchsorted(recorded, times.max(), side="right")) + 1
            history = self._history[low:min(high, self._filled)].copy()
        if times.min() < first - 1e-9 or times.max() > last + 1e-9:
            raise ValueError(f"times outside the simulated history [{first:.6f}, {last:.6f}] s")
        angles = np.column_stack([np.interp(times, history[:, 0], history[:, k]) for k in range(1, 4)])
        step = np.clip(np.searchsorted(history[:, 0], times, side="left"), 0, len(history) - 1)
        return angles, history[step, 4:7]

    def platform_to_ned(self, times: np.ndarray) -> Rotation:
        angles, _ = self.axis_motion(times)
        return self.install * Rotation.from_euler("ZYX", angles)

    def platform_rate(self, times: np.ndarray) -> np.ndarray:
        (outer, middle, inner), (outer_rate, middle_rate, inner_rate) = (a.T for a in self.axis_motion(times))
        zeros = np.zeros_like(outer)
        about_inner = Rotation.from_euler("X", inner[:, None]).inv()
        about_middle = Rotation.from_euler("Y", middle[:, None]).inv()
        rate = np.column_stack([inner_rate, zeros, zeros])
        rate += about_inner.apply(np.column_stack([zeros, middle_rate, zeros])
                                  + about_middle.apply(np.column_stack([zeros, zeros, outer_rate])))
        return rate

    def body_to_ned_at(self, angles: np.ndarray) -> Rotation:
        """The unit's body -> NED with the axes at (outer, middle, inner) ``angles``, rad."""
        return self.install * Rotation.from_euler("ZYX", angles) * self.mount

    def body_to_ned(self, times: np.ndarray) -> Rotation:
        return self.platform_to_ned(times) * self.mount

    def close(self) -> None:
        self._closing.set()
        self._supervision.join(timeout=1.0)
        self.network.disconnect()

