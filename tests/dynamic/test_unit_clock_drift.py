"""The simulated unit's clock drift (``[unit] clock_drift_ppm``): its stamps count samples at the nominal rate
while it samples the true motion ``1 + drift`` times as often; a bad value is refused naming the key."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bench.checked_toml import ConfigError
from bench.physics.earth import Site
from bench.sim.unit.definition import load_unit
from bench.sim.unit.model import SimulatedUnit
from bench.sim.unit.motion import Static

PAPER = Path(__file__).parents[2] / "fixtures" / "units" / "sim-paper.toml"


def unit_file(tmp_path: Path, value: str) -> Path:
    path = tmp_path / "unit.toml"
    path.write_text(PAPER.read_text().replace("[unit]\n", f"[unit]\nclock_drift_ppm = {value}\n", 1))
    return path


class Sampled(Static):
    """At rest, remembering the true instants the unit asked the motion for."""

    def __init__(self) -> None:
        super().__init__(Rotation.identity())
        object.__setattr__(self, "asked", [])

    def increments(self, site: Site, t0: float, n: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
        self.asked.append((t0, n, dt))
        return super().increments(site, t0, n, dt)


def test_a_fast_unit_clock_samples_the_true_motion_more_often_than_its_stamps_say(tmp_path: Path):
    definition = load_unit(unit_file(tmp_path, "20.0"))
    assert definition.clock_drift == pytest.approx(20e-6)
    motion = Sampled()
    unit = SimulatedUnit(definition, Site(math.radians(51.5)), motion)
    for _ in range(3):
        unit.step(100)
    assert unit.time == pytest.approx(3.0)  # its own clock: 300 samples at 100 Hz
    t0, n, dt = motion.asked[-1]
    assert dt == pytest.approx(0.01 / (1 + 20e-6), rel=1e-12) and t0 + n * dt == pytest.approx(3.0 / (1 + 20e-6))


@pytest.mark.parametrize("value", ["5000.0", '"fast"'])
def test_a_bad_clock_drift_is_refused_naming_the_key(tmp_path: Path, value: str):
    with pytest.raises(ConfigError, match=r"unit\.clock_drift_ppm"):
        load_unit(unit_file(tmp_path, value))
