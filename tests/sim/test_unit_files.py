"""Unit definition files: the shipped ones load, bad ones are refused naming the file and key."""

import math
from pathlib import Path

import numpy as np
import pytest

from bench.checked_toml import ConfigError
from bench.physics.earth import DEG_PER_HOUR, MICRO_G
from bench.sim.unit.definition import load_unit

UNITS = Path(__file__).parents[2] / "fixtures" / "units"


@pytest.mark.parametrize("name", ["sim-ideal.toml", "sim-paper.toml", "sim-degraded.toml"])
def test_shipped_units_load(name):
    unit = load_unit(UNITS / name)
    assert unit.serial
    assert unit.sample_rate_hz % unit.algorithm.update_rate_hz == 0


def test_units_are_converted_to_si():
    unit = load_unit(UNITS / "sim-paper.toml")
    assert unit.gyro.bias[0] == pytest.approx(0.030 * DEG_PER_HOUR)
    assert unit.gyro.white_noise[0] == pytest.approx(0.0016 * math.radians(1) / 60)
    assert unit.accel.bias[0] == pytest.approx(40 * MICRO_G)
    assert unit.accel.misalignment[0, 1] == pytest.approx(0.05e-3)


def write(tmp_path, body: str) -> Path:
    path = tmp_path / "unit.toml"
    path.write_text('[unit]\nserial = "T-1"\n' + body)
    return path


@pytest.mark.parametrize("body, key, expected", [
    ("[gyro]\nbias_dph = [1.0, 2.0]\n", "gyro.bias_dph", "a list of 3 numbers"),
    ("[gyro]\nbias_dhp = [1.0, 2.0, 3.0]\n", "gyro.bias_dhp", "no such key"),
    ("[accel]\nbias_ug = [1.0, '2', 3.0]\n", "accel.bias_ug", "a list of 3 numbers"),
    ("[accel]\nmisalignment_mrad = [[1,0,0],[0,0,0],[0,0,0]]\n", "accel.misalignment_mrad", "zeros on the diagonal"),
    ("[gyro]\narw_deg_rth = [-1.0, 0.0, 0.0]\n", "gyro.arw_deg_rth", ">= 0"),
    ("[algorithm]\nupdate_rate_hz = 7.0\n", "algorithm.update_rate_hz", "a divisor"),
    ("[unit.extra]\nx = 1\n", "unit.extra", "no such key"),
])
def test_bad_keys_name_file_and_key(tmp_path, body, key, expected):
    path = write(tmp_path, body)
    with pytest.raises(ConfigError) as error:
        load_unit(path)
    message = str(error.value)
    assert str(path) in message and key in message and expected in message


def test_identity_fields_fit_the_protocol(tmp_path):
    path = tmp_path / "u.toml"
    path.write_text('[unit]\nserial = "A-SERIAL-NUMBER-TOO-LONG"\n')
    with pytest.raises(ConfigError, match="unit.serial.*16 printable ASCII"):
        load_unit(path)


def test_missing_serial_and_syntax_errors(tmp_path):
    path = tmp_path / "u.toml"
    path.write_text("[unit]\n")
    with pytest.raises(ConfigError, match="unit.serial"):
        load_unit(path)
    path.write_text("[unit\n")
    with pytest.raises(ConfigError, match="valid TOML"):
        load_unit(path)
    with pytest.raises(ConfigError, match="an existing TOML file"):
        load_unit(tmp_path / "absent.toml")


def test_absent_error_keys_mean_zero(tmp_path):
    unit = load_unit(write(tmp_path, ""))
    assert not np.any(unit.gyro.bias) and not np.any(unit.accel.misalignment)
