"""The simulated unit behind a real pseudo-terminal: outputs, restarts and stored coefficients."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bench.gyrocompass.output import AlignmentStage
from bench.physics.earth import DEG_PER_HOUR, MICRO_G, STANDARD_GRAVITY, Site
from bench.sensors.error_model import TriadErrors
from bench.sgunit.messages import Calibration, RawData, TriadCalibration
from bench.sim.unit.core import SimulatedUnitCore
from bench.sim.unit.core_interface import OutputConfig
from bench.sim.unit.definition import UnitDefinition, load_unit
from bench.sim.unit.motion import Static
from bench.sim.unit.static_run import alignment_seconds, simulate
from tests.sim.serial_unit import attitudes_between, mean_heading_deg, served

LATITUDE = math.radians(51.53)
SITE = Site(LATITUDE, STANDARD_GRAVITY)
PAPER = load_unit("fixtures/units/sim-paper.toml")


def test_serial_output_agrees_with_the_model_run_directly():
    attitude = np.radians([217.0, -35.0, 64.0])
    core = SimulatedUnitCore(PAPER, SITE, Static(Rotation.from_euler("ZYX", attitude)), seed=9)
    end = alignment_seconds(PAPER) + 60.0
    with served(core) as driver:
        window = attitudes_between(driver, end - 60.0, end)
    direct = simulate(PAPER, *attitude, LATITUDE, seed=9)
    assert len(window) == 600
    assert abs(mean_heading_deg(window) - direct.heading_deg) < 0.001
    assert abs(np.mean([m.pitch_deg for m in window]) - direct.pitch_deg) < 0.001
    assert window[-1].stage == AlignmentStage.OPERATIONAL


def biased_unit() -> UnitDefinition:
    gyro = TriadErrors(bias=np.array([0.3, -0.2, 0.25]) * DEG_PER_HOUR, scale_factor=np.array([300e-6, 0, -200e-6]))
    accel = TriadErrors(bias=np.array([500.0, -400.0, 300.0]) * MICRO_G)
    return UnitDefinition(serial="BIASED", gyro=gyro, accel=accel)


def cancelling_coefficients() -> Calibration:
    zero = ((0.0, 0.0, 0.0),) * 3
    return Calibration(TriadCalibration((0.3, -0.2, 0.25), (300.0, 0.0, -200.0), zero),
                       TriadCalibration((500.0, -400.0, 300.0), (0.0, 0.0, 0.0), zero))


def test_coefficients_that_cancel_the_biases_survive_a_restart_and_remove_the_error(tmp_path):
    attitude = np.radians([40.0, 10.0, -5.0])
    memory = tmp_path / "nvm.json"
    core = SimulatedUnitCore(biased_unit(), SITE, Static(Rotation.from_euler("ZYX", attitude)), memory=memory)
    aligned = alignment_seconds(core.definition)
    with served(core) as driver:
        before = attitudes_between(driver, aligned, aligned + 30.0)
        driver.write_calibration(cancelling_coefficients())
        driver.store_calibration()
        driver.restart()
        restarted = driver.clock.now()
        after = [m for m in attitudes_between(driver, restarted + aligned, restarted + aligned + 40.0)
                 if m.stage == AlignmentStage.OPERATIONAL]
        stored = driver.read_calibration()
        identity = driver.identity()
    error_before = abs(mean_heading_deg(before) - 40.0)
    error_after = abs(mean_heading_deg(after) - 40.0)
    assert len(after) > 300
    assert error_before > 0.3
    assert error_after < 0.005
    assert stored.version == identity.calibration_version == 1
    assert stored.gyro.bias == pytest.approx((0.3, -0.2, 0.25))
    # a new unit on the same memory file powers on with the stored coefficients
    again = SimulatedUnitCore(biased_unit(), SITE, Static(Rotation.from_euler("ZYX", attitude)), memory=memory)
    assert again.read_calibration().accel.bias == pytest.approx((500.0, -400.0, 300.0))
    assert again.identity().calibration_version == 1


def test_restart_draws_new_turn_on_biases_and_time_keeps_counting():
    unit = UnitDefinition(serial="REP", gyro=TriadErrors(bias_repeatability=np.full(3, 0.05 * DEG_PER_HOUR)))
    core = SimulatedUnitCore(unit, SITE, Static(Rotation.identity()), seed=4)
    aligned = alignment_seconds(unit)
    headings, starts = [], []
    with served(core) as driver:
        for _ in range(3):
            start = driver.clock.now() or 0.0
            starts.append(start)
            headings.append(mean_heading_deg(attitudes_between(driver, start + aligned - 10.0, start + aligned)))
            driver.restart()
    assert starts[1] > starts[0] + aligned and starts[2] > starts[1] + aligned
    assert len({round(h, 4) for h in headings}) == 3          # each power-on drew its own biases
    assert max(abs((h + 180.0) % 360.0 - 180.0) for h in headings) < 1.0


def test_raw_data_carries_the_corrected_increments_at_the_configured_rate():
    attitude = Rotation.from_euler("ZYX", np.radians([0.0, 0.0, 0.0]))
    core = SimulatedUnitCore(UnitDefinition(serial="RAW"), SITE, Static(attitude))
    with served(core) as driver:
        driver.set_output(attitude_rate_hz=10, raw_rate_hz=50)
        with driver.subscribe([RawData]) as subscription:
            raws = [subscription.get(timeout=5.0) for _ in range(100)]
    assert all(r.period_us == 20_000 for r in raws)
    assert np.diff([r.time_us for r in raws]).tolist() == [20_000] * 99
    rate = np.sum([r.delta_angle_rad for r in raws], axis=0) / 2.0
    force = np.sum([r.delta_velocity_mps for r in raws], axis=0) / 2.0
    np.testing.assert_allclose(rate, [7.2921150e-5 * math.cos(LATITUDE), 0.0, -7.2921150e-5 * math.sin(LATITUDE)],
                               atol=1e-9)
    np.testing.assert_allclose(force, [0.0, 0.0, -STANDARD_GRAVITY], atol=1e-6)


def test_first_raw_message_after_switching_raw_on_covers_one_period():
    core = SimulatedUnitCore(UnitDefinition(serial="RAW"), SITE, Static(Rotation.identity()))
    for _ in range(30):
        core.advance()  # 3 s with raw data off
    core.set_output(OutputConfig(attitude_rate_hz=10, raw_rate_hz=20))
    raws = [m for _ in range(3) for m in core.advance() if isinstance(m, RawData)]
    assert raws and all(r.period_us == 50_000 for r in raws)


def test_two_units_of_one_definition_and_seed_draw_by_their_serials():
    """Eight fresh serials of one unit file once gave identical σ and spread: the draws were (seed, power-on)."""
    def turn_on_biases(serial: str) -> np.ndarray:
        unit = UnitDefinition(serial=serial, gyro=TriadErrors(bias_repeatability=np.full(3, 0.05 * DEG_PER_HOUR)))
        return SimulatedUnitCore(unit, SITE, Static(Rotation.identity()), seed=4).unit.gyro.turn_on_bias

    a, again, b = turn_on_biases("SG-0001"), turn_on_biases("SG-0001"), turn_on_biases("SG-0002")
    assert np.array_equal(a, again) and not np.allclose(a, b)
