"""Benchmark: unit seconds simulated per wall second by the unit model at 100 Hz, on one core.

Prints figures; asserts nothing. Target (issue 2): >= 1000x real time.
Run: .venv/bin/python benchmarks/model_speed.py
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from bench.physics.earth import STANDARD_GRAVITY
from bench.sim.unit.definition import load_unit
from bench.sim.unit.model import SimulatedUnit
from bench.sim.unit.motion import Site, Static, Tumbling

ROOT = Path(__file__).parents[1]


def speed(unit: SimulatedUnit, seconds: float) -> float:
    start = time.perf_counter()
    unit.run(seconds)
    return seconds / (time.perf_counter() - start)


def main() -> None:
    definition = load_unit(ROOT / "fixtures" / "units" / "sim-paper.toml")
    site = Site(math.radians(51.53), STANDARD_GRAVITY)
    attitude = Rotation.from_euler("ZYX", np.radians([30.0, 5.0, -3.0]))
    print(f"unit {definition.serial}, {definition.sample_rate_hz:g} Hz samples, "
          f"{definition.algorithm.update_rate_hz:g} Hz updates")
    for name, motion in (("static base", Static(attitude)),
                         ("tumbling 10 deg/s", Tumbling(attitude, np.array([0.0, 1.0, 0.0]), math.radians(10), 0.0))):
        figures = [speed(SimulatedUnit(definition, site, motion, seed=s), 3600.0) for s in range(3)]
        print(f"{name:>18}: {np.median(figures):7.0f} x real time (median of 3 one-hour runs; "
              f"min {min(figures):.0f}, max {max(figures):.0f})")


if __name__ == "__main__":
    main()
