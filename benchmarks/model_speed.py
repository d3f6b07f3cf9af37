"""Benchmark: the unit model at 100 Hz on one core, the reference loops and the compiled ones side by side.

For each motion (a static base, a 10 deg/s tumble after alignment) and seed, one hour of unit
time is run by the reference unit (the Python computer of bench.gyrocompass.reference and the
numpy sensors of bench.sensors.reference) and by the simulated unit as it runs (compiled with
numba), from the same seed: prints both speeds, their ratio and the largest difference of any
output angle (heading, pitch, roll, latitude, frame azimuth) over the hour.
Prints figures; asserts nothing. Targets (issue 18): >= 10 000x real time at rest and tumbling,
outputs equal to 1e-9 deg. Speeds are given per wall second and per CPU second of the process: on a
shared machine the wall figure measures the neighbours as much as the code. The compile time (cached on disk after the first run) is excluded by
a warm-up run. Run: .venv/bin/python benchmarks/model_speed.py [SECONDS]
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from bench.gyrocompass.reference import ReferenceGyrocompass
from bench.physics.earth import STANDARD_GRAVITY
from bench.sensors.reference import ReferenceSensorTriad
from bench.sim.unit.definition import load_unit
from bench.sim.unit.model import SimulatedUnit
from bench.sim.unit.motion import Site, Static, Tumbling

ROOT = Path(__file__).parents[1]


class ReferenceUnit(SimulatedUnit):
    """The same unit with the reference loops."""

    computer_class = ReferenceGyrocompass
    sensor_class = ReferenceSensorTriad


def run(unit: SimulatedUnit, seconds: float) -> tuple[float, float, np.ndarray]:
    """Speeds (unit s per wall s, per CPU s of this process) and the outputs' angles (rad) as rows."""
    start, cpu = time.perf_counter(), time.process_time()
    outputs = unit.run(seconds)
    speed, cpu_speed = seconds / (time.perf_counter() - start), seconds / (time.process_time() - cpu)
    return speed, cpu_speed, np.array([(o.heading, o.pitch, o.roll, o.latitude, o.frame_azimuth) for o in outputs])


def angle_difference(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(np.remainder(a - b + math.pi, 2 * math.pi) - math.pi).max())


def main(seconds: float) -> None:
    definition = load_unit(ROOT / "fixtures" / "units" / "sim-paper.toml")
    site = Site(math.radians(51.53), STANDARD_GRAVITY)
    attitude = Rotation.from_euler("ZYX", np.radians([30.0, 5.0, -3.0]))
    aligned = definition.algorithm.coarse_alignment_s + definition.algorithm.fine_alignment_s
    SimulatedUnit(definition, site, Static(attitude)).run(aligned + 10.0)  # compile (or load the cache)
    print(f"unit {definition.serial}, {definition.sample_rate_hz:g} Hz samples, "
          f"{definition.algorithm.update_rate_hz:g} Hz updates, {seconds:g} s of unit time a run, one core")
    for name, motion in (("static base", Static(attitude)),
                         ("tumbling 10 deg/s", Tumbling(attitude, np.array([0.0, 1.0, 0.0]), math.radians(10), aligned))):
        old, new, old_cpu, new_cpu, differences = [], [], [], [], []
        for seed in range(3):
            old_speed, old_cpu_speed, old_out = run(ReferenceUnit(definition, site, motion, seed=seed), seconds)
            new_speed, new_cpu_speed, new_out = run(SimulatedUnit(definition, site, motion, seed=seed), seconds)
            old.append(old_speed)
            new.append(new_speed)
            old_cpu.append(old_cpu_speed)
            new_cpu.append(new_cpu_speed)
            differences.append(angle_difference(old_out, new_out) if old_out.shape == new_out.shape else math.inf)
        print(f"{name}: reference {np.median(old):6.0f} x, compiled {np.median(new):6.0f} x real time per wall s, "
              f"ratio {np.median(np.array(new) / np.array(old)):4.1f}; per CPU s {np.median(old_cpu):6.0f} x and "
              f"{np.median(new_cpu):6.0f} x, ratio {np.median(np.array(new_cpu) / np.array(old_cpu)):4.1f} "
              f"(medians of 3 seeds); max output difference {math.degrees(max(differences)):.1e} deg")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 3600.0)
