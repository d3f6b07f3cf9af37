"""Calibration windows made from the simulated sensors themselves (no station): fast estimator tests.

The sensors see the motion through bench.sim.unit.motion (exact increments, Earth rate included),
not through the estimator's own model, so a test that recovers the errors checks the model too.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from bench.analysis.calibration.windows import Window
from bench.sgunit.raw_window import RawWindow
from bench.physics.earth import Site
from bench.sensors.triad import SensorTriad
from bench.sim.unit.definition import UnitDefinition
from bench.sim.unit.motion import Static, Tumbling

DOWN = np.array([0.0, 0.0, 1.0])
FORWARD = np.array([1.0, 0.0, 0.0])


def sensed_windows(unit: UnitDefinition, site: Site, install: Rotation,
                   plan: list[tuple[float, float, float, float, str]], seconds: float, rate_seconds: float, seed: int,
                   raw_rate_hz: int = 10) -> list[Window]:
    """One window per (outer, middle, inner, rate, turning axis) in ``plan`` (degrees, deg/s), sensors powered once."""
    dt = 1.0 / unit.sample_rate_hz
    rngs = [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2)]
    gyro, accel = SensorTriad(unit.gyro, dt, rngs[0]), SensorTriad(unit.accel, dt, rngs[1])
    windows = []
    for outer, middle, inner, rate, axis in plan:
        angles = np.radians([outer, middle, inner])
        platform = Rotation.from_euler("ZYX", angles)
        attitude = install * platform
        duration = rate_seconds if rate else seconds
        n = int(round(duration / dt))
        about = platform.inv().apply(DOWN) if axis == "outer" else FORWARD  # the turning axis in body axes
        motion = Tumbling(attitude, about, np.radians(rate), 0.0) if rate else Static(attitude)
        true_dtheta, true_dv = motion.increments(site, 0.0, n, dt)
        dtheta, dv = gyro.measure(true_dtheta, true_dv), accel.measure(true_dv)
        per = int(round(unit.sample_rate_hz / raw_rate_hz))
        periods = n // per
        raw = RawWindow(np.arange(1, periods + 1) * per * dt, np.full(periods, per * dt),
                        dtheta[: periods * per].reshape(periods, per, 3).sum(axis=1),
                        dv[: periods * per].reshape(periods, per, 3).sum(axis=1), np.full(periods, 25.0))
        windows.append(Window.from_raw(raw, angles, np.radians(rate), axis))
    return windows
