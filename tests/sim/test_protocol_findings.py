"""The simulated unit held to docs/sg-protocol.md (issue 14, findings 1-3) and to issue 11's unit items."""

import json
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bench.gyrocompass.calibration import SiCalibration
from bench.gyrocompass.calibration import SiTriadCalibration as SiTriad
from bench.physics.earth import STANDARD_GRAVITY, Site
from bench.sensors.error_model import TriadErrors
from bench.sgunit.errors import UnitRefused
from bench.sgunit.messages import (
    Attitude, Calibration, NakReason, RawData, StatusFlags, TriadCalibration, WriteCalibration,
)
from bench.sim.unit.core import SimulatedUnitCore, memory_file
from bench.sim.unit.core_interface import OutputConfig
from bench.sim.unit.definition import UnitDefinition
from bench.sim.unit.motion import Static, Tumbling
from bench.sim.unit.static_run import alignment_seconds
from tests.sim.serial_unit import served

SITE = Site(math.radians(51.53), STANDARD_GRAVITY)
IDEAL = UnitDefinition(serial="FAST")
ZERO = ((0.0, 0.0, 0.0),) * 3


def _messages(core: SimulatedUnitCore, seconds: float) -> list:
    return [m for _ in range(round(seconds / core.block_s)) for m in core.advance()]


def test_attitude_at_the_sample_rate_is_accepted_and_sent_every_sample():
    """Finding 1: 100 Hz (section 8's own SET_OUTPUT example) divides the 100 Hz sample rate: accepted."""
    with served(SimulatedUnitCore(IDEAL, SITE, Static(Rotation.identity()))) as driver:
        driver.set_output(attitude_rate_hz=100, raw_rate_hz=100)
        driver.set_output(attitude_rate_hz=50)
        driver.set_output(attitude_rate_hz=20, nmea_rate_hz=4)
        driver.set_output(attitude_rate_hz=100)
        with driver.subscribe([Attitude]) as subscription:
            stamps = [subscription.get(timeout=5.0).time_us for _ in range(300)]
    assert np.diff(stamps[-200:]).tolist() == [10_000] * 199


def test_attitude_between_updates_follows_the_motion():
    """Finding 1: between the computer's 10 Hz updates the attitude is propagated, not held."""
    aligned = alignment_seconds(IDEAL)
    rate = math.radians(5.0)  # about the body z axis, level: heading turns at 5 deg/s
    core = SimulatedUnitCore(IDEAL, SITE, Tumbling(Rotation.from_euler("ZYX", [0.5, 0.0, 0.0]),
                                                   np.array([0.0, 0.0, 1.0]), rate, aligned + 5.0))
    _messages(core, aligned + 10.0)
    core.set_output(OutputConfig(attitude_rate_hz=100))
    attitudes = [m for m in _messages(core, 2.0) if isinstance(m, Attitude)]
    assert len(attitudes) == 200
    steps = np.diff(np.unwrap(np.radians([m.heading_deg for m in attitudes])))
    np.testing.assert_allclose(np.degrees(steps), 0.05, atol=0.002)  # every 10 ms, updates or not
    assert all(abs(m.pitch_deg) < 0.05 and abs(m.roll_deg) < 0.05 for m in attitudes)


def test_calibration_from_nvm_flag_follows_the_coefficients_in_use(tmp_path):
    """Finding 2: set at power-on (factory coefficients are stored ones), cleared by a write, set by a
    store and by a restart."""
    core = SimulatedUnitCore(IDEAL, SITE, Static(Rotation.identity()), memory=tmp_path / "m.json")

    def flags() -> set[bool]:
        return {bool(m.flags & StatusFlags.CALIBRATION_FROM_NVM) for m in _messages(core, 1.0)
                if isinstance(m, Attitude)}

    assert flags() == {True}
    core.write_calibration(Calibration(TriadCalibration((0.1, 0.0, 0.0), (0.0,) * 3, ZERO), TriadCalibration()))
    assert flags() == {False}
    core.store_calibration()
    assert flags() == {True}
    core.write_calibration(Calibration())
    assert flags() == {False}
    core.restart()
    assert flags() == {True}


def test_no_raw_increment_is_lost_at_a_rate_change():
    """Finding 3: every sample's increment is in exactly one frame across rate changes (section 5.2)."""
    core = SimulatedUnitCore(IDEAL, SITE, Static(Rotation.identity()), block_s=0.1)
    core.set_output(OutputConfig(attitude_rate_hz=10, raw_rate_hz=20))
    raws = [m for m in _messages(core, 1.75) if isinstance(m, RawData)]
    core.set_output(OutputConfig(attitude_rate_hz=10, raw_rate_hz=4))  # the next 4 Hz sample is 2.00 s
    raws += [m for m in _messages(core, 1.05) if isinstance(m, RawData)]
    core.set_output(OutputConfig(attitude_rate_hz=10, raw_rate_hz=25))
    raws += [m for m in _messages(core, 0.5) if isinstance(m, RawData)]
    ends = [r.time_us for r in raws]
    starts = [r.time_us - r.period_us for r in raws]
    assert starts[1:] == ends[:-1]                     # contiguous: no gap, no overlap
    assert 2_000_000 - 250_000 in starts               # the 1.75 .. 2.00 s stretch is in a frame
    total = sum(r.period_us for r in raws)
    assert total == ends[-1] - starts[0]
    dv_z = sum(r.delta_velocity_mps[2] for r in raws)
    assert dv_z == pytest.approx(-STANDARD_GRAVITY * total * 1e-6, rel=1e-9)


def test_power_on_count_survives_in_the_memory_file_so_a_new_process_draws_new_biases(tmp_path):
    """Issue 11 item 5: a core built again on the same memory continues the power-on count."""
    unit = UnitDefinition(serial="REP", gyro=TriadErrors(bias_repeatability=np.full(3, 1e-6)))
    memory = tmp_path / "REP.json"
    biases = []
    for _ in range(3):  # three processes (a campaign killed and resumed), each with two power-ons
        core = SimulatedUnitCore(unit, SITE, Static(Rotation.identity()), seed=7, memory=memory)
        biases.append(tuple(core.unit.gyro.turn_on_bias))
        core.restart()
        biases.append(tuple(core.unit.gyro.turn_on_bias))
    assert json.loads(memory.read_text())["power_ons"] == 6
    assert len(set(biases)) == 6                        # no draw repeated
    core.write_calibration(Calibration(TriadCalibration((0.1, 0.0, 0.0), (0.0,) * 3, ZERO), TriadCalibration()))
    core.store_calibration()                            # a store keeps the count
    assert json.loads(memory.read_text())["power_ons"] == 6
    assert SimulatedUnitCore(unit, SITE, Static(Rotation.identity()), seed=7, memory=memory).unit.power_ons == 7


def test_a_singular_calibration_is_refused_with_bad_parameter_and_the_unit_goes_on(tmp_path):
    """Issue 11: WRITE_CALIBRATION with a singular I + S + M gets NAK BAD_PARAMETER; the unit keeps serving."""
    singular = Calibration(TriadCalibration((0.0,) * 3, (-1e6, 0.0, 0.0), ZERO), TriadCalibration())
    with served(SimulatedUnitCore(IDEAL, SITE, Static(Rotation.identity()), memory=tmp_path / "m.json")) as driver:
        with pytest.raises(UnitRefused) as refused:
            driver.command(WriteCalibration(singular))
        assert refused.value.reason == NakReason.BAD_PARAMETER
        assert driver.identity().serial_number == "FAST"
        assert driver.read_calibration().gyro.scale_ppm == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("gain", [np.diag([0.0, 1.0, 1.0]), np.diag([1e-3, 1.0, 1.0]),
                                  np.array([[1.0, 0.999, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 1.0]])])
def test_calibration_check_refuses_a_singular_or_ill_conditioned_gain(gain):
    misalignment = gain - np.diag(np.diag(gain))
    triad = SiTriad(np.zeros(3), np.diag(gain) - 1.0, misalignment)
    with pytest.raises(ValueError, match="singular or ill-conditioned"):
        SiCalibration(gyro=triad).check()
    SiCalibration(gyro=SiTriad(np.zeros(3), np.full(3, 1e-3), np.zeros((3, 3)))).check()  # a real one passes


@pytest.mark.parametrize("serial", ["../../x", "/etc/passwd", "..", ".", "a/b", "a\\b", "x\x00y"])
def test_a_hostile_serial_makes_a_memory_file_inside_its_folder(tmp_path, serial):
    """Issue 11 item 11: the memory file name is never built from the serial unchecked."""
    path = memory_file(tmp_path / "sim-nvm", serial)
    assert path.parent == tmp_path / "sim-nvm" and not path.name.startswith(".")
    assert memory_file(tmp_path / "sim-nvm", serial + "1") != path


def test_calibration_reads_back_bit_for_bit_and_survives_store_and_restart(tmp_path):
    """Finding 5: 27.0 deg/h written reads 27.0 (not 26.999999999999996), also once stored and restarted."""
    written = Calibration(TriadCalibration((27.0, -0.1, 1e-3), (123.4, 0.0, -7.7), ZERO),
                          TriadCalibration((512.3, 0.0, 0.0), (0.0, 3.3, 0.0), ZERO))
    core = SimulatedUnitCore(IDEAL, SITE, Static(Rotation.identity()), memory=tmp_path / "m.json")
    core.write_calibration(written)
    assert core.read_calibration() == written
    core.store_calibration()
    core.restart()
    again = core.read_calibration()
    assert (again.gyro, again.accel, again.version) == (written.gyro, written.accel, 1)
