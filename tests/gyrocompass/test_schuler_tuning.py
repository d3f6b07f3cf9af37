"""Schuler tuning in the operational mode: a base that accelerates, with the right velocity reference,
leaves the modelled frame level (no ballistic deviation) and the heading right; without it, it does not."""

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from bench.physics.earth import EARTH_RADIUS, EARTH_RATE, STANDARD_GRAVITY, Site
from bench.sim.unit.definition import UnitDefinition
from bench.sim.unit.model import SimulatedUnit
from bench.sim.unit.static_run import alignment_seconds

IDEAL = UnitDefinition(serial="IDEAL")
HEADING = math.radians(35.0)
ACCELERATION = 0.5  # m/s^2 north for 20 s, 60 s at 10 m/s, 20 s braking


@dataclass
class NorthboundVehicle:
    """A level vehicle at a fixed heading driving north over a spherical Earth after ``start`` s."""

    latitude: float
    start: float

    def velocity(self, t: float) -> float:
        s = t - self.start
        return ACCELERATION * float(np.clip(s, 0.0, 20.0) - np.clip(s - 80.0, 0.0, 20.0))

    def acceleration(self, t: float) -> float:
        s = t - self.start
        return ACCELERATION if 0.0 <= s < 20.0 else (-ACCELERATION if 80.0 <= s < 100.0 else 0.0)

    def body_to_ned(self, times: np.ndarray) -> Rotation:
        return Rotation.from_euler("ZYX", [[HEADING, 0.0, 0.0]] * len(times))

    def increments(self, site: Site, t0: float, n: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Ideal increments: Earth and transport rate; acceleration, Coriolis and centripetal terms."""
        c_bn = Rotation.from_euler("Z", HEADING).inv()
        mid = t0 + dt * (np.arange(n) + 0.5)
        v = np.array([self.velocity(t) for t in mid])
        a = np.array([self.acceleration(t) for t in mid])
        latitude = self.latitude  # 1 km of travel changes it by 1e-4 deg: negligible here
        earth = EARTH_RATE * np.array([math.cos(latitude), 0.0, -math.sin(latitude)])
        rate = earth[None, :] + np.column_stack([0 * v, -v / EARTH_RADIUS, 0 * v])
        force = np.column_stack([a, -2.0 * EARTH_RATE * math.sin(latitude) * v, v**2 / EARTH_RADIUS - site.gravity])
        return c_bn.apply(rate) * dt, c_bn.apply(force) * dt


def drive(reference: bool) -> tuple[float, float]:
    """Largest tilt (deg) and heading error (deg) during and after the drive."""
    aligned = alignment_seconds(IDEAL) + 60.0
    vehicle = NorthboundVehicle(math.radians(51.53), aligned)
    unit = SimulatedUnit(IDEAL, Site(vehicle.latitude, STANDARD_GRAVITY), vehicle)
    unit.run(aligned)
    tilt = heading = 0.0
    for _ in range(int(200.0 / 0.1)):
        v = vehicle.velocity(unit.time + 0.05)
        unit.computer.reference_velocity = (v if reference else 0.0, 0.0)
        for out in unit.step(10).outputs:
            tilt = max(tilt, abs(math.degrees(out.pitch)), abs(math.degrees(out.roll)))
            heading = max(heading, abs(math.degrees(math.remainder(out.heading - HEADING, 2 * math.pi))))
    return tilt, heading


def test_no_ballistic_deviation_with_the_right_velocity_reference():
    tilt, heading = drive(reference=True)
    assert tilt < 2e-4      # deg: 10 m/s reached at 0.5 m/s^2 leaves the frame level
    assert heading < 0.005  # and the transport rate is not taken for the Earth's


def test_without_the_velocity_reference_the_unit_is_deflected():
    tilt, heading = drive(reference=True)
    tilt_wrong, heading_wrong = drive(reference=False)
    assert tilt_wrong > 50 * tilt
    # the transport rate v/R about east is read as Earth rate: atan(v / (R U cos phi)), 2 deg at 10 m/s
    assert heading_wrong > 0.1
