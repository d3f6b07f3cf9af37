"""The simulated unit tumbling through pitch ±90 deg at 10 deg/s (the paper's unlimited turning), against the
truth: an ideal unit's error model predicts no error, so the attitude error must stay at the algorithm's
numerical floor through every attitude, with no jump where the Euler heading is singular and no fault
(the unit stays aligned; only its gimbal-lock flag tells where heading and roll are not separable)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from bench.gyrocompass.output import AlignmentStage, Status
from bench.physics.earth import Site
from bench.sensors.error_model import TriadErrors
from bench.sim.unit.definition import UnitDefinition
from bench.sim.unit.model import SimulatedUnit
from bench.sim.unit.motion import increments_from_attitudes

START_S = 1200.0
"""After the alignment (600 s) and one moving average: the unit is operational, its heading settled."""
RATE = math.radians(10.0)
MIDDLE_AMPLITUDE = math.radians(100.0)
MIDDLE_PERIOD = 2.0 * math.pi * MIDDLE_AMPLITUDE / RATE  # peak middle rate 10 deg/s


@dataclass(frozen=True)
class Tumble:
    """At rest until ``start``, then outer and inner at 10 deg/s while the middle sweeps ±100 deg: the table's
    Rz(outer) Ry(middle) Rx(inner), so the pitch passes ±90 deg twice a sweep."""

    start: float

    def body_to_ned(self, times: np.ndarray) -> Rotation:
        t = np.clip(np.asarray(times, float) - self.start, 0.0, None)
        middle = MIDDLE_AMPLITUDE * np.sin(2.0 * math.pi * t / MIDDLE_PERIOD)
        return Rotation.from_euler("ZYX", np.column_stack([RATE * t, middle, RATE * t]))

    def increments(self, site: Site, t0: float, n: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
        return increments_from_attitudes(self.body_to_ned(t0 + dt * np.arange(n + 1)), site, dt)


def test_tumbling_through_pitch_90_leaves_no_jump_and_no_fault():
    motion = Tumble(START_S)
    unit = SimulatedUnit(UnitDefinition(serial="TUMBLE", gyro=TriadErrors(), accel=TriadErrors()),
                         Site(math.radians(55.0)), motion)
    outputs = [o for o in unit.run(START_S + 1.2 * MIDDLE_PERIOD) if o.time > START_S - 60.0]
    times = np.array([o.time for o in outputs])
    truth = motion.body_to_ned(times)
    estimated = Rotation.from_quat([[o.attitude[1], o.attitude[2], o.attitude[3], o.attitude[0]] for o in outputs])
    error = np.degrees((estimated * truth.inv()).as_rotvec())
    moving = times > START_S
    assert all(o.stage == AlignmentStage.OPERATIONAL and o.status & Status.ALIGNED for o in outputs)  # no fault, no restart
    pitch = np.degrees(truth[moving].as_euler("ZYX")[:, 1])
    assert pitch.max() > 89.5 and pitch.min() < -89.5  # the tumble did pass through pitch ±90
    assert any(o.status & Status.GIMBAL_LOCK for o, m in zip(outputs, moving) if m)
    before = np.abs(error[~moving]).max()
    during = np.abs(error[moving]).max()
    steps = np.abs(np.diff(error[moving], axis=0)).max()
    # the ideal unit's error model predicts zero: whatever the algorithm leaves stays at its floor
    assert during < max(10.0 * before, 0.005), (before, during)
    assert steps < 0.001  # degrees between consecutive outputs: no jump anywhere on the sphere
