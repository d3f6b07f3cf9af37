"""A whole simulated station: the simulated table on a CAN bus and the simulated unit on it, one clock.

The unit paces the station: before it simulates a block of unit time it advances the table
to the end of that block, and the table's drives stamp their TPDOs with that simulated time
(CiA 301 object 0x1013), from which the bench's master takes its station time
(``bench.sim.pacing.sampled``); SYNC then only samples the table. Served unthrottled, the unit runs
as fast as the bench reads its serial port, so the bench's reader paces the whole station and
nothing queues up. While a procedure waits on the table the master samples as fast as the
drives answer and says so in its SYNC (the counter byte), and the unit holds the table within
``SimulatedTable.attentive_lead()`` of the last sample (0.2 s; up to 0.5 s in a trajectory, whose drives run
on buffered set-points), so settling and supervision are judged at a fine grain;
otherwise the table runs freely.
"""

from __future__ import annotations

import os
import threading
import time
import uuid
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from bench.physics.earth import Site
from bench.power.operator import Ask
from bench.sgunit.driver import UnitDriver
from bench.sim.table import SimulatedTable
from bench.sim.unit.core import SimulatedUnitCore, memory_file
from bench.sim.unit.definition import UnitDefinition, load_unit
from bench.sim.unit.lever_arm import with_lever_arm
from bench.sim.unit.motion import Static, increments_from_attitudes
from bench.sim.unit.serving import ServedUnit
from bench.station import REPO_ROOT, Station
from bench.sim.pacing import sampled
from bench.sim.table.connect import open_simulated_turntable
from bench.turntable.table import Turntable


class TableMotion:
    """The unit's true motion, read from the simulated table, whose clock the unit drives."""

    def __init__(self, table: SimulatedTable) -> None:
        self.table = table
        self.closed = False
        self._rest: tuple[tuple[float, float, float], Static] | None = None
        table.paced_externally = True

    def body_to_ned(self, times: np.ndarray) -> Rotation:
        return self.table.body_to_ned(times)

    def increments(self, site: Site, t0: float, n: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
        self._advance_table(t0 + n * dt)
        if self.closed:  # the station is shutting down: the table no longer advances, the unit sees it at rest
            angles, _ = self.table.axis_motion(np.array([self.table.clock.now]))
            return self._at_rest(tuple(angles[0])).increments(site, t0, n, dt)
        resting = self.table.rest_angles(t0)
        if resting is not None:  # still since before the block: what axis_motion would say, without its cost
            return self._at_rest(resting).increments(site, t0, n, dt)
        times = t0 + dt * np.arange(n + 1)
        angles, rates = self.table.axis_motion(times)
        if not np.any(rates) and not np.any(np.ptp(angles, axis=0)):  # at rest: one attitude for the block
            return self._at_rest(tuple(angles[0])).increments(site, t0, n, dt)
        return with_lever_arm(self.table, increments_from_attitudes(self.table.body_to_ned(times), site, dt), t0, dt)

    def _at_rest(self, angles: tuple[float, float, float]) -> Static:
        if self._rest is None or self._rest[0] != angles:
            self._rest = (angles, Static(self.table.body_to_ned_at(np.array(angles))))
        return self._rest[1]

    def close(self) -> None:
        self.closed = True

    def advance_to(self, t: float) -> None:
        """Bring the table to ``t`` without the unit (see :meth:`SimulatedStation._keep_table_running`)."""
        self._advance_table(t)

    def _advance_table(self, t: float) -> None:
        """Bring the table to ``t``, in steps that keep it near an attentive master's samples."""
        while self.table.clock.now < t - 1e-9 and not self.closed:
            if self.table.advance_unattended(t):  # the master does not attend: one hold of the lock
                return
            sampled_at = self.table.last_sync
            attentive = self.table.master_attentive()
            lead = self.table.attentive_lead()
            if attentive and self.table.clock.now >= sampled_at + lead - 1e-9:
                self.table.wait_for_sample(sampled_at, SAMPLE_WAIT_S)  # then look again: closed, master gone, ...
                continue
            # steps of at most the lead: a command waits for one step at most, then is seen in time
            step_to = min(t, (sampled_at if attentive else self.table.clock.now) + lead)
            if not self.table.advance_when_idle(step_to):
                time.sleep(0.0001)  # a command on its way: the drives see it before time moves
            elif attentive:
                time.sleep(0)  # let the master's threads take their sample


SAMPLE_WAIT_S = 0.01
"""Longest wall wait for an attentive master's next sample before the unit looks again (closed, master gone)."""

KEEPER_PERIOD_S = 0.01
"""Wall seconds between the table keeper's steps while the unit serves nothing."""

UNPACED_TABLE_SPEED = 10.0
"""The table's pace (x real time) without its unit, on a station whose unit is served unthrottled."""

NVM_DIRECTORY_ENV = "BENCH_SIM_NVM"
"""Environment variable naming the folder of the simulated units' memories (default reports/sim-nvm):
tests point it at a temporary folder so that a calibration written there stays there."""


def default_memory(definition: UnitDefinition) -> Path:
    """Where a simulated unit keeps its stored coefficients between commands and campaigns."""
    folder = os.environ.get(NVM_DIRECTORY_ENV) or REPO_ROOT / "reports" / "sim-nvm"
    return memory_file(Path(folder), definition.serial)  # a serial like ../../x stays inside the folder


class SimulatedStation:
    """The simulated table and unit of a ``[simulation]`` station, ready for the bench's drivers."""

    def __init__(self, station: Station, unit: UnitDefinition | None = None, *, memory: Path | None = None,
                 transport: str = "pty", port: int = 0, speed: float | None = None) -> None:
        sim = station.simulation
        if sim is None:
            raise ValueError(f"{station.source}: no [simulation] section, this station drives hardware")
        self.station = station
        self.channel = f"{station.can.channel}-{uuid.uuid4().hex[:12]}"
        self.table = SimulatedTable(station, self.channel)
        self.motion = TableMotion(self.table)
        definition = unit or load_unit(sim.unit)
        pace = speed if speed is not None else (sim.speed or None)
        # unthrottled, a whole second a block keeps the per-block overhead small; paced, 0.1 s keeps it smooth
        self.core = SimulatedUnitCore(definition, station.site, self.motion, seed=sim.seed, memory=memory,
                                      block_s=1.0 if pace is None else 0.1)
        self.served = ServedUnit(self.core, station.unit, transport=transport, speed=pace, port=port)
        self.server = self.served.server
        self.unit_url = self.served.start()
        self._keeper_stop = threading.Event()
        self._keeper = threading.Thread(target=self._keep_table_running, args=(pace or UNPACED_TABLE_SPEED,),
                                        name="sim-table-keeper", daemon=True)
        self._keeper.start()

    def _keep_table_running(self, speed: float) -> None:
        """A table does not stop because the unit on it did: while the unit serves nothing (silent,
        unplugged, its computer crashed) the table's clock goes on at ``speed`` x real time, so a quick
        stop still brings the drives to rest and supervision still sees them."""
        while not self._keeper_stop.wait(KEEPER_PERIOD_S):
            if self.server.serving:
                continue
            self.motion.advance_to(self.table.clock.now + KEEPER_PERIOD_S * speed)

    def open_turntable(self, log_path: Path | None = None, *, start: bool = True) -> Turntable:
        """The bench's turntable driver on this station's CAN channel."""
        return open_simulated_turntable(self.station, log_path, start=start, simulation=self.table,
                                        channel=self.channel, pacing=sampled())

    def open_unit(self, record_to: Path | None = None, ask: Ask | None = None) -> UnitDriver:
        """The bench's driver of the station's unit protocol on its serial port (opened); ``ask``: the
        operator prompt of a station whose power the operator switches."""
        return self.served.open_unit(record_to, ask)

    def close(self) -> None:
        self._keeper_stop.set()
        self.motion.close()
        self.served.stop()
        self._keeper.join(timeout=2.0)
        self.table.close()

    def __enter__(self) -> "SimulatedStation":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
