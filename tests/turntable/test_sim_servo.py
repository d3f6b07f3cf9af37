"""The simulated axis mechanics: limits honoured, exact end point, small following error."""

from __future__ import annotations

import numpy as np
import pytest

from bench.sim.table.servo import ServoAxis

DT = 1e-3
COUNTS_PER_DEG = 2**23 / 360


@pytest.mark.parametrize("jerk_deg_s3", [None, 1200.0])
def test_profile_honours_rate_acceleration_and_jerk_and_ends_exactly(jerk_deg_s3):
    rate, accel = 60 * COUNTS_PER_DEG, 120 * COUNTS_PER_DEG
    servo = ServoAxis(15.0)
    if jerk_deg_s3:
        servo.set_jerk_time(120 / jerk_deg_s3, DT)
    target = 90 * COUNTS_PER_DEG
    command, error = [], []
    for _ in range(4000):
        servo.position_step(target, rate, accel, accel, DT)
        servo.follow(DT)
        command.append(servo.cmd)
        error.append(servo.cmd - servo.x)
    v = np.diff(command) / DT
    a = np.diff(v) / DT
    assert np.abs(v).max() <= rate * 1.0001
    assert np.abs(a).max() <= accel * 1.01
    if jerk_deg_s3:
        assert np.abs(np.diff(a) / DT).max() <= jerk_deg_s3 * COUNTS_PER_DEG * 1.01
    else:
        assert np.abs(np.diff(a) / DT).max() > 10 * 1200 * COUNTS_PER_DEG  # a trapezoid jumps
    assert servo.x == pytest.approx(target, abs=1e-6) and servo.cmd == target
    assert np.abs(error).max() / COUNTS_PER_DEG < 0.03  # following error well inside 0.05 deg


def test_velocity_mode_reaches_the_rate_with_no_steady_error():
    servo = ServoAxis(15.0)
    servo.set_jerk_time(0.1, DT)
    for _ in range(3000):
        servo.velocity_step(30 * COUNTS_PER_DEG, 120 * COUNTS_PER_DEG, 120 * COUNTS_PER_DEG, DT)
        servo.follow(DT)
    assert servo.xd == pytest.approx(30 * COUNTS_PER_DEG, rel=1e-9)
    assert abs(servo.cmd - servo.x) < 1e-6
