"""``bench simulate``: one unit, full alignment then operational mode, on a base at rest (or tumbling)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from bench.gyrocompass.output import Output
from bench.physics.attitude import wrap_pi
from bench.physics.earth import STANDARD_GRAVITY, Site
from bench.sim.unit.definition import UnitDefinition
from bench.sim.unit.model import SimulatedUnit
from bench.sim.unit.motion import Motion, Static, Tumbling


@dataclass(frozen=True)
class Tumble:
    """A constant body rate (rad/s) about a body axis during the operational mode."""

    axis: np.ndarray
    rate: float


@dataclass(frozen=True)
class SimulationResult:
    """Means over the averaging window, in degrees; errors are output minus truth."""

    heading_deg: float
    pitch_deg: float
    roll_deg: float
    latitude_deg: float
    heading_error_deg: float
    pitch_error_deg: float
    roll_error_deg: float
    latitude_error_deg: float
    max_abs_heading_error_deg: float
    stage: int
    sim_seconds: float
    wall_seconds: float

    def as_dict(self) -> dict[str, float | int]:
        return dict(self.__dict__)


def alignment_seconds(definition: UnitDefinition) -> float:
    a = definition.algorithm
    return a.coarse_alignment_s + a.fine_alignment_s


def euler_errors(output: Output, truth: Rotation) -> np.ndarray:
    """Heading, pitch, roll errors (rad) of one output: output minus truth, heading and roll wrapped."""
    true_heading, true_pitch, true_roll = truth.as_euler("ZYX")
    return np.array([wrap_pi(output.heading - true_heading), output.pitch - true_pitch,
                     wrap_pi(output.roll - true_roll)])


def azimuth_error(output: Output, truth: Rotation) -> float:
    """The azimuth part (about down) of the attitude error rotation, rad.

    Unlike the Euler heading difference it is defined at every attitude, so it measures the
    heading channel through pitch +-90 deg while the unit tumbles.
    """
    w, x, y, z = output.attitude
    return float((Rotation.from_quat([x, y, z, w]) * truth.inv()).as_rotvec()[2])


def simulate(definition: UnitDefinition, heading: float, pitch: float, roll: float, latitude: float,
             duration: float | None = None, average: float = 60.0, seed: int = 0,
             gravity: float = STANDARD_GRAVITY, tumble: Tumble | None = None,
             power_on: int = 0) -> SimulationResult:
    """Run the unit at a true attitude (rad) and latitude (rad); average the last ``average`` s.

    ``power_on`` selects which power cycle of the seeded unit runs (0: the first).
    """
    aligned_at = alignment_seconds(definition)
    duration = aligned_at + average if duration is None else duration
    start = Rotation.from_euler("ZYX", [heading, pitch, roll])
    motion: Motion = Static(start) if tumble is None else Tumbling(start, tumble.axis, tumble.rate, aligned_at)
    unit = SimulatedUnit(definition, Site(latitude, gravity), motion, seed, power_ons=power_on)
    wall = time.perf_counter()
    outputs = unit.run(duration)
    wall = time.perf_counter() - wall
    window = [o for o in outputs if o.time > duration - average + 1e-9]
    truths = motion.body_to_ned(np.array([o.time for o in window]))
    errors = np.array([euler_errors(o, truths[i]) for i, o in enumerate(window)])
    if tumble is not None:
        errors[:, 0] = [azimuth_error(o, truths[i]) for i, o in enumerate(window)]
    headings = np.array([o.heading for o in window])
    mean_heading = math.atan2(np.sin(headings).mean(), np.cos(headings).mean()) % (2 * math.pi)
    return SimulationResult(
        heading_deg=math.degrees(mean_heading),
        pitch_deg=math.degrees(np.mean([o.pitch for o in window])),
        roll_deg=math.degrees(math.atan2(np.mean([math.sin(o.roll) for o in window]),
                                         np.mean([math.cos(o.roll) for o in window]))),
        latitude_deg=math.degrees(window[-1].latitude),
        heading_error_deg=math.degrees(errors[:, 0].mean()),
        pitch_error_deg=math.degrees(errors[:, 1].mean()),
        roll_error_deg=math.degrees(errors[:, 2].mean()),
        latitude_error_deg=math.degrees(window[-1].latitude - latitude),
        max_abs_heading_error_deg=math.degrees(np.abs(errors[:, 0]).max()),
        stage=int(window[-1].stage),
        sim_seconds=duration,
        wall_seconds=wall,
    )
