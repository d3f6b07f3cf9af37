"""The compiled unit (numba loops) against the reference loops it replaced: the same outputs to 1e-9 deg.

The reference is the Python computer (bench.gyrocompass.reference) and the numpy sensors
(bench.sensors.reference), run from the same seed on the same motion, through alignment into the
operational mode, at rest and tumbling, with stored calibration coefficients applied.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bench.gyrocompass import increments, kernel
from bench.gyrocompass.calibration import SiCalibration, SiTriadCalibration
from bench.gyrocompass.reference import ReferenceGyrocompass
from bench.physics.earth import STANDARD_GRAVITY, Site
from bench.sensors.reference import ReferenceSensorTriad
from bench.sim.unit.model import SimulatedUnit
from bench.sim.unit.motion import Static, Tumbling
from bench.sim.unit.definition import load_unit
from bench.station import REPO_ROOT

PAPER = load_unit(REPO_ROOT / "fixtures" / "units" / "sim-paper.toml")
"""Noise, flicker, quantization, g-sensitivity: every path of the sensors."""
SITE = Site(math.radians(51.53), STANDARD_GRAVITY)
START = Rotation.from_euler("ZYX", np.radians([30.0, 5.0, -3.0]))
TOLERANCE = math.radians(1e-9)


class ReferenceUnit(SimulatedUnit):
    computer_class = ReferenceGyrocompass
    sensor_class = ReferenceSensorTriad


def rows(outputs) -> np.ndarray:  # noqa: ANN001
    return np.array([(o.time, o.heading, o.pitch, o.roll, o.latitude, o.frame_azimuth, *o.attitude,
                      int(o.stage), int(o.status)) for o in outputs])


def angles_apart(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(np.remainder(a - b + math.pi, 2 * math.pi) - math.pi).max())


@pytest.mark.parametrize("motion", [Static(START), Tumbling(START, np.array([0.2, 1.0, 0.1]), math.radians(10.0), 650.0)],
                         ids=["at rest", "tumbling"])
def test_compiled_unit_equals_the_reference(motion):
    calibration = SiCalibration(SiTriadCalibration(bias=np.array([1e-7, -2e-7, 5e-8]), scale_factor=np.array([1e-5, 0, 0])),
                              SiTriadCalibration(misalignment=np.array([[0, 1e-5, 0], [0, 0, 0], [0, 0, 0]])))
    results = []
    for cls in (ReferenceUnit, SimulatedUnit):
        unit = cls(PAPER, SITE, motion, seed=5, calibration=calibration)
        outputs = unit.run(700.0)
        unit.power_on()  # a second power-on: the streams of the next cycle too
        outputs += unit.run(130.0, chunk_seconds=0.1)  # the station's step size
        results.append(rows(outputs))
    reference, compiled = results
    assert reference.shape == compiled.shape
    assert np.array_equal(reference[:, [0, 10, 11]], compiled[:, [0, 10, 11]])  # times, stages, status flags
    assert int(reference[699 * 10, 10]) == 3  # through to the operational mode (then stage 1 anew)
    assert angles_apart(reference[:, 1:6], compiled[:, 1:6]) < TOLERANCE
    assert np.abs(reference[:, 6:10] - compiled[:, 6:10]).max() < TOLERANCE


def test_compiled_block_increments_equal_the_numpy_ones():
    rng = np.random.default_rng(3)
    dtheta, dv = rng.normal(0.0, 0.01, (200, 3)), rng.normal(0.0, 0.1, (200, 3))  # large: coning and sculling count
    for got, want in zip(kernel.block_increments(dtheta, dv, 10), increments.block_increments(dtheta, dv, 10)):
        assert np.abs(got - want).max() <= 1e-15 * np.abs(want).max()
