"""What the campaign benchmarks share: each procedure's default campaign on the embedded station, timed.

Through the real CAN and serial paths; wall time and the process's CPU time are printed (on a shared machine
the wall time measures the neighbours too). The simulated unit's memory goes to a temporary folder, so no
coefficients are left behind.
"""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

from bench.campaign.runner import run_campaign
from bench.sim.station import NVM_DIRECTORY_ENV
from bench.station import DEFAULT_STATION


def timed_campaigns(procedures: list[str], unit: tuple[float, str] = (3600.0, "h")) -> Iterator[tuple[str, dict]]:
    """Run each procedure, print its verdict and speed (unit time in ``unit``: seconds per unit, its name),
    and yield (procedure, results) for the caller's own figures."""
    with tempfile.TemporaryDirectory() as tmp:
        os.environ[NVM_DIRECTORY_ENV] = str(Path(tmp) / "sim-nvm")
        for procedure in procedures:
            start, cpu = time.perf_counter(), time.process_time()
            outcome = run_campaign(procedure, DEFAULT_STATION, out=Path(tmp) / procedure,
                                   history=Path(tmp) / "history.sqlite")
            wall, cpu = time.perf_counter() - start, time.process_time() - cpu
            results = outcome.results or {}
            print(f"{procedure} on {DEFAULT_STATION.name}: verdict {results.get('verdict', 'unfinished')}")
            print(f"  unit time {outcome.unit_seconds / unit[0]:.1f} {unit[1]} in {wall:.0f} s wall ({cpu:.0f} s CPU): "
                  f"{outcome.unit_seconds / wall:.0f}x real time per wall s, {outcome.unit_seconds / cpu:.0f}x per CPU s")
            yield procedure, results
