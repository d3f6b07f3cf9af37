"""Unit definitions built in code for the model tests."""

import numpy as np

from bench.physics.earth import DEG_PER_HOUR, MICRO_G, STANDARD_GRAVITY
from bench.sensors.error_model import TriadErrors
from bench.sim.unit.definition import UnitDefinition

OFF_DIAGONAL = 1.0 - np.eye(3)


def constant_errors_unit(seed: int) -> UnitDefinition:
    """A noise-free unit with random constant errors of a navigation-grade size."""
    rng = np.random.default_rng(seed)
    gyro = TriadErrors(
        bias=rng.normal(0.0, 0.05, 3) * DEG_PER_HOUR,
        scale_factor=rng.normal(0.0, 100e-6, 3),
        misalignment=rng.normal(0.0, 0.2e-3, (3, 3)) * OFF_DIAGONAL,
        g_sensitivity=rng.normal(0.0, 0.01, (3, 3)) * DEG_PER_HOUR / STANDARD_GRAVITY,
    )
    accel = TriadErrors(
        bias=rng.normal(0.0, 100.0, 3) * MICRO_G,
        scale_factor=rng.normal(0.0, 100e-6, 3),
        misalignment=rng.normal(0.0, 0.2e-3, (3, 3)) * OFF_DIAGONAL,
    )
    return UnitDefinition(serial=f"CONST-{seed}", gyro=gyro, accel=accel)
