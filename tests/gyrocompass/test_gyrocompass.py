"""The error-free unit, tumbling, the Schuler period and run-to-run statistics of the model."""

import copy
import math

import numpy as np
import pytest
from scipy.linalg import logm
from scipy.spatial.transform import Rotation

from bench.gyrocompass.output import AlignmentStage
from bench.physics import attitude as att
from bench.physics.earth import DEG_PER_HOUR, EARTH_RATE, STANDARD_GRAVITY, Site
from bench.sensors.error_model import TriadErrors
from bench.sim.unit.definition import UnitDefinition
from bench.sim.unit.model import SimulatedUnit
from bench.sim.unit.motion import Static, Tumbling
from bench.sim.unit.static_run import azimuth_error, simulate

LATITUDE = math.radians(51.53)
SITE = Site(LATITUDE, STANDARD_GRAVITY)
IDEAL = UnitDefinition(serial="IDEAL")


def random_attitudes(n: int, seed: int) -> list[tuple[float, float, float]]:
    rng = np.random.default_rng(seed)
    attitudes = [(rng.uniform(0, 360), rng.uniform(-85, 85), rng.uniform(-180, 180)) for _ in range(n)]
    return attitudes + [(rng.uniform(0, 360), 85.0, rng.uniform(-180, 180)),
                        (rng.uniform(0, 360), -85.0, rng.uniform(-180, 180))]


@pytest.mark.parametrize("attitude", random_attitudes(6, seed=5))
def test_error_free_unit_is_exact(attitude):
    latitude = LATITUDE if attitude[0] < 180 else math.radians(-33.9)
    result = simulate(IDEAL, *np.radians(attitude), latitude)
    for key in ("heading_error_deg", "pitch_error_deg", "roll_error_deg", "latitude_error_deg"):
        assert abs(getattr(result, key)) < 0.005, key
    assert result.stage == AlignmentStage.OPERATIONAL


@pytest.mark.parametrize("axis", [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)])
def test_tumbling_keeps_the_quaternion_and_the_heading(axis):
    start = Rotation.from_euler("ZYX", np.radians([40.0, 10.0, -20.0]))
    aligned = IDEAL.algorithm.coarse_alignment_s + IDEAL.algorithm.fine_alignment_s
    motion = Tumbling(start, np.array(axis), math.radians(10.0), aligned)
    unit = SimulatedUnit(IDEAL, SITE, motion)
    outputs = [o for o in unit.run(aligned + 600.0) if o.time > aligned]
    truths = motion.body_to_ned(np.array([o.time for o in outputs]))
    assert max(abs(att.norm(unit.computer.q) - 1.0), max(abs(att.norm(o.attitude) - 1.0) for o in outputs)) < 1e-9
    errors = [abs(azimuth_error(o, truths[i])) for i, o in enumerate(outputs)]
    assert max(errors) < math.radians(0.05)
    turned = (truths[0].inv() * truths[-1]).magnitude()
    assert turned > math.radians(10.0)   # the body really tumbled (600 s at 10 deg/s, modulo 360)


def operational_computer():
    unit = SimulatedUnit(IDEAL, SITE, Static(Rotation.from_euler("ZYX", np.radians([20.0, 0.0, 0.0]))))
    aligned = IDEAL.algorithm.coarse_alignment_s + IDEAL.algorithm.fine_alignment_s
    unit.run(aligned + 10.0)
    block = unit.motion.increments(SITE, 0.0, unit.computer.per_block, unit.dt)
    return unit.computer, block


def channel_state(computer, reference_q):
    """(tilt about the frame's y axis, V_x, I_y): one horizontal channel of the level loop."""
    error = att.multiply(computer.q, att.conjugate(reference_q))
    tilt_y = 2.0 * error[2] / error[0]
    return np.array([tilt_y, computer.velocity[0], computer.integral[1]])


def perturbed(computer, dx):
    c = copy.deepcopy(computer)
    c.q = att.multiply(att.from_rotation_vector(0.0, dx[0], 0.0), c.q)
    c.velocity = [c.velocity[0] + dx[1], c.velocity[1]]
    c.integral = [c.integral[0], c.integral[1] + dx[2]]
    return c


def test_operational_level_loop_is_schuler_tuned():
    """Linearise the model's own update map; the loop's stiffness gives its undamped period."""
    computer, block = operational_computer()
    assert computer.stage is AlignmentStage.OPERATIONAL
    reference = copy.deepcopy(computer)
    reference.process(*block)
    x0 = channel_state(reference, reference.q)
    steps = np.array([1e-6, 1e-3, 1e-10])
    jacobian = np.zeros((3, 3))
    for j in range(3):
        dx = np.zeros(3)
        dx[j] = steps[j]
        c = perturbed(computer, dx)
        c.process(*block)
        jacobian[:, j] = (channel_state(c, reference.q) - x0) / steps[j]
    continuous = logm(jacobian).real / computer.dt
    coefficients = np.poly(continuous)  # s^3 + a2 s^2 + a1 s + a0
    period = 2 * math.pi / math.sqrt(coefficients[2])
    assert period / 60.0 == pytest.approx(84.4, rel=0.01)
    assert np.all(np.linalg.eigvals(continuous).real < 0.0)   # and it is damped


def test_run_to_run_sigma_follows_turn_on_repeatability():
    repeatability = np.array([0.006, 0.010, 0.004]) * DEG_PER_HOUR
    unit = UnitDefinition(serial="REP", gyro=TriadErrors(bias_repeatability=repeatability))
    attitude = np.radians([60.0, 10.0, 5.0])
    headings = [simulate(unit, *attitude, LATITUDE, seed=seed).heading_error_deg for seed in range(26)]
    east_row = Rotation.from_euler("ZYX", attitude).as_matrix()[1]
    east_sigma = np.linalg.norm(east_row * repeatability)
    expected = math.degrees(east_sigma / (EARTH_RATE * math.cos(LATITUDE)))
    assert np.std(headings, ddof=1) == pytest.approx(expected, rel=0.35)
