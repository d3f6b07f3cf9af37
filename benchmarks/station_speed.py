"""Benchmark: a whole simulated station through the real CAN and serial paths, unit s per wall s.

The sim-paper unit on the embedded default station (fixtures/stations/sim.toml), the bench's
turntable driver on the CAN bus and its unit driver on the pseudo-terminal, unthrottled.
Prints figures; asserts nothing. Targets: issue 4 >= 300x real time, at rest and turning; issue 18 >= 2000x at rest. Speeds per wall
second and per CPU second of the process (on a shared machine the wall figure measures the neighbours too).
Run: .venv/bin/python benchmarks/station_speed.py
"""

from __future__ import annotations

import math
import tempfile
import time
from pathlib import Path

from bench.sim.station import SimulatedStation
from bench.sim.unit.definition import load_unit
from bench.station import DEFAULT_STATION, REPO_ROOT, load_station


def unit_seconds_per_wall_second(unit, seconds: float) -> tuple[float, float]:
    """Unit seconds per wall second and per CPU second of the process (every thread: unit, table, drivers)."""
    start_unit, start_wall, start_cpu = unit.clock.now(), time.perf_counter(), time.process_time()
    unit.clock.wait_until(start_unit + seconds)
    return seconds / (time.perf_counter() - start_wall), seconds / (time.process_time() - start_cpu)


def main() -> None:
    station = load_station(DEFAULT_STATION)
    definition = load_unit(REPO_ROOT / "fixtures" / "units" / "sim-paper.toml")
    with tempfile.TemporaryDirectory() as tmp, SimulatedStation(station, definition) as sim:
        unit = sim.open_unit()
        table = sim.open_turntable(Path(tmp) / "can.asc")
        try:
            unit.clock.wait_until(10.0)
            rest = unit_seconds_per_wall_second(unit, 3600.0)
            table.run_rate("outer", math.radians(10.0))
            turning = unit_seconds_per_wall_second(unit, 300.0)
            table.stop()
            start = time.perf_counter()
            moves = 5
            for k in range(moves):
                table.move_to(outer=math.radians(40.0 * k), middle=math.radians(10.0 * (k % 3)))
            move_wall = (time.perf_counter() - start) / moves
        finally:
            table.close()
            unit.close()
    print(f"station {station.name}, unit {definition.serial}, unthrottled, CAN + serial through the drivers")
    print(f"  table at rest:           {rest[0]:7.0f} x real time per wall s, {rest[1]:7.0f} x per CPU s "
          f"(one hour of unit time)")
    print(f"  table turning 10 deg/s:  {turning[0]:7.0f} x real time per wall s, {turning[1]:7.0f} x per CPU s "
          f"(300 s of unit time)")
    print(f"  one three-axis move:     {move_wall * 1000:7.0f} ms wall")


if __name__ == "__main__":
    main()
