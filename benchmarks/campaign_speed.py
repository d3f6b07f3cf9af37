"""Benchmark: simulated campaigns with default parameters, wall time and speed-up.

The sim-paper unit on the embedded default station, through the real CAN and serial paths:
the acceptance campaign (targets, issue 5: <= 10 minutes on the CI machine, >= 300x; issue 18:
<= 30 s on the 2-core machine) and the calibration campaign. Prints wall time and the process's CPU
time (on a shared machine the wall time measures the neighbours too). Prints figures; asserts nothing. The simulated unit's memory goes to a
temporary folder, so no coefficients are left behind.
Run: .venv/bin/python benchmarks/campaign_speed.py [acceptance] [calibration]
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


def headline(results: dict) -> str:
    if "static_characteristic" in results:
        return (f"static max |heading error| {results['static_characteristic']['max_abs_heading_error_deg']:.3f} deg, "
                f"run-to-run sigma {results['run_to_run']['sigma_heading_deg']:.4f} deg")
    calibration = results["calibration"]
    return (f"gyro bias u {max(calibration['gyro_bias_u_dph']):.4f} deg/h, accel bias u "
            f"{max(calibration['accel_bias_u_ug']):.2f} ug, azimuth offset u {results['table']['azimuth_offset_u_deg']:.4f} deg")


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
            print(f"  unit time {outcome.unit_seconds / 3600:.1f} h in {wall:.0f} s wall ({cpu:.0f} s CPU): "
                  f"{outcome.unit_seconds / wall:.0f}x real time per wall s, {outcome.unit_seconds / cpu:.0f}x per CPU s")
            if results:
                print(f"  {headline(results)}")


if __name__ == "__main__":
    main(sys.argv[1:] or ["acceptance", "calibration"])
