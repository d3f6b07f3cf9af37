"""Protocol units <-> SI: the documented factors, and a round trip."""

from __future__ import annotations

import math

import numpy as np
import pytest
from samples import CALIBRATION

from bench.sgunit.si import triad_from_si, triad_to_si


def test_documented_factors() -> None:
    bias, scale, mis = triad_to_si(CALIBRATION.gyro, "gyro")
    assert bias[0] == pytest.approx(CALIBRATION.gyro.bias[0] * math.pi / 180.0 / 3600.0, rel=1e-14)
    assert scale[0] == pytest.approx(CALIBRATION.gyro.scale_ppm[0] * 1e-6, rel=1e-14)
    assert mis[0, 1] == pytest.approx(CALIBRATION.gyro.misalignment_mrad[0][1] * 1e-3, rel=1e-14)
    accel_bias = triad_to_si(CALIBRATION.accel, "accel")[0]
    assert accel_bias[0] == pytest.approx(CALIBRATION.accel.bias[0] * 9.80665e-6, rel=1e-14)


def test_round_trip() -> None:
    for sensor, triad in (("gyro", CALIBRATION.gyro), ("accel", CALIBRATION.accel)):
        back = triad_from_si(*triad_to_si(triad, sensor), sensor)
        np.testing.assert_allclose(back.bias, triad.bias, rtol=1e-12)
        np.testing.assert_allclose(back.scale_ppm, triad.scale_ppm, rtol=1e-12)
        np.testing.assert_allclose(back.misalignment_mrad, triad.misalignment_mrad, rtol=1e-12)
        back.check()
