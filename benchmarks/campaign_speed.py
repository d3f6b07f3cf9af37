"""Benchmark: the full simulated acceptance campaign with default parameters, wall time and speed-up.

The sim-paper unit on the embedded default station, through the real CAN and serial paths.
Prints figures; asserts nothing. Targets (issue 5): <= 10 minutes on the CI machine, >= 300x.
Run: .venv/bin/python benchmarks/campaign_speed.py
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from bench.campaign.runner import run_campaign
from bench.station import DEFAULT_STATION


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        outcome = run_campaign("acceptance", DEFAULT_STATION, out=Path(tmp) / "record",
                               history=Path(tmp) / "history.sqlite")
        wall = time.perf_counter() - start
    results = outcome.results or {}
    print(f"acceptance on {DEFAULT_STATION.name}: verdict {results.get('verdict', 'unfinished')}")
    print(f"  unit time {outcome.unit_seconds / 3600:.1f} h in {wall:.0f} s wall: {outcome.unit_seconds / wall:.0f}x real time")
    if results:
        print(f"  static max |heading error| {results['static_characteristic']['max_abs_heading_error_deg']:.3f} deg, "
              f"run-to-run sigma {results['run_to_run']['sigma_heading_deg']:.4f} deg")


if __name__ == "__main__":
    main()
