"""Benchmark: each dynamic procedure's simulated campaign at its default parameters, unit time against wall time.

The sim-paper unit on the embedded default station, through the real CAN and serial paths (target, issue
17: >= 300x real time). The unit time is split into the part the table moves in (the trajectories, run in
interpolated position mode with the master attending every SYNC) and the rest. Prints figures; asserts
nothing. The simulated unit's memory goes to a temporary folder.
Run: .venv/bin/python benchmarks/dynamic_speed.py [rate_of_turn] [ship_motion] [tumbling] [settling]
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

from bench.campaign.runner import run_campaign
from bench.sim.station import NVM_DIRECTORY_ENV
from bench.station import DEFAULT_STATION

PROCEDURES = ("rate_of_turn", "ship_motion", "tumbling", "settling")


def main(procedures: list[str]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        os.environ[NVM_DIRECTORY_ENV] = str(Path(tmp) / "sim-nvm")
        for procedure in procedures:
            start, cpu = time.perf_counter(), time.process_time()
            outcome = run_campaign(procedure, DEFAULT_STATION, out=Path(tmp) / procedure,
                                   history=Path(tmp) / "history.sqlite")
            wall, cpu = time.perf_counter() - start, time.process_time() - cpu
            results = outcome.results or {}
            print(f"{procedure} on {DEFAULT_STATION.name}: verdict {results.get('verdict', 'unfinished')}")
            print(f"  unit time {outcome.unit_seconds / 60:.1f} min in {wall:.0f} s wall ({cpu:.0f} s CPU): "
                  f"{outcome.unit_seconds / wall:.0f}x real time per wall s, {outcome.unit_seconds / cpu:.0f}x per CPU s")
            section = results.get(procedure, {})
            records = section.get("turns", []) or section.get("motions", [])  # tumbling and settling keep no series
            moving = sum(r["series"]["time_s"][-1] - r["series"]["time_s"][0] for r in records)
            if records:
                print(f"  of which about {moving / 60:.1f} min in the trajectories' records (the table moving, or "
                      "at rest within them)")


if __name__ == "__main__":
    main(sys.argv[1:] or list(PROCEDURES))
