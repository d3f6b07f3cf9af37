"""How fast the simulated station runs through the real driver: prints figures, asserts nothing.

Run: .venv/bin/python benchmarks/table_speed.py
"""

from __future__ import annotations

import math
import statistics
import tempfile
import time
from pathlib import Path

from bench.station import DEFAULT_STATION, load_station
from bench.backends import open_table


def main() -> None:
    station = load_station(DEFAULT_STATION)
    with tempfile.TemporaryDirectory() as tmp:
        wall = time.perf_counter()
        table = open_table(station, Path(tmp) / "bench.asc")
        print(f"start-up (NMT, SDO configuration, enable): {time.perf_counter() - wall:.3f} s wall, "
              f"{table.time:.2f} s station")
        with table:
            sim0, wall = table.time, time.perf_counter()
            table.master.wait_cycles(1000)
            idle = (table.time - sim0) / (time.perf_counter() - wall)
            print(f"idle lockstep: {idle:.1f} simulated s per wall s ({1000 / (time.perf_counter() - wall):.0f} SYNC/s)")

            sim0, wall = table.time, time.perf_counter()
            for k in range(5):
                table.move_to(math.radians(70.0 * k), math.radians(20.0 * (-1) ** k), math.radians(-30.0 * k))
            elapsed = time.perf_counter() - wall
            print(f"5 three-axis moves: {table.time - sim0:.2f} s station in {elapsed:.2f} s wall "
                  f"({(table.time - sim0) / elapsed:.1f}x real time)")

            sim0, wall = table.time, time.perf_counter()
            table.run_rate("outer", math.radians(30.0))
            table.master.wait_cycles(1200)
            table.stop()
            elapsed = time.perf_counter() - wall
            print(f"rate mode, one revolution: {table.time - sim0:.2f} s station in {elapsed:.2f} s wall "
                  f"({(table.time - sim0) / elapsed:.1f}x real time)")

            axis = table.axes["middle"]
            rounds = []
            for _ in range(200):
                wall = time.perf_counter()
                axis.read(0x6064)
                rounds.append(time.perf_counter() - wall)
            rounds.sort()
            print(f"SDO upload round trip: median {statistics.median(rounds) * 1e3:.3f} ms, "
                  f"95th percentile {rounds[189] * 1e3:.3f} ms")

            sim = table.simulation
            times = [sim.clock.now - 1.0 + 0.01 * k for k in range(100)]
            wall = time.perf_counter()
            for _ in range(100):
                sim.platform_to_ned(times)
                sim.platform_rate(times)
            print(f"truth query (100 samples, attitude + rate): {(time.perf_counter() - wall) * 10:.3f} ms")


if __name__ == "__main__":
    main()
