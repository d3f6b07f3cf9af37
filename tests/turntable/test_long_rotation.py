"""A long one-way rotation on the simulated station: past the drive's INT32 register, then back."""

from __future__ import annotations

import math

import pytest

from bench.backends import open_table

from turntable_helpers import edited_station

ARCSEC = math.radians(1.0 / 3600.0)


def test_thirty_minutes_one_way_at_60_deg_s_then_back_the_right_way_round(tmp_path):
    # 100 ms SYNC keeps 1800 station seconds to 18 000 lockstep cycles; the motion is the same
    station = edited_station(tmp_path, replace={"sync_period_ms = 10": "sync_period_ms = 100",
                                                "heartbeat_period_ms = 100": "heartbeat_period_ms = 500",
                                                "interpolation_period_ms = 50": "interpolation_period_ms = 100"})
    with open_table(station, tmp_path / "can.asc") as table:
        outer = table.axes["outer"]
        truth = table.simulation
        table.run_rate("outer", math.radians(60.0))
        start = outer.position  # from the reached rate on: the ramp and the rate check are not the 1800 s
        until = table.time + 1800.0
        table.master.wait_until(lambda: table.time >= until, 1900.0, lambda: "1800 s not reached")
        turned = (outer.position - start) * outer.config.rad_per_count
        table.stop("outer")
        assert math.degrees(turned) == pytest.approx(60.0 * 1800.0, rel=1e-3)  # one way, ~300 revolutions
        assert abs(outer.position) > 2**31 and -2**31 <= outer._raw < 2**31  # the register wrapped
        before = truth.axis_motion([truth.clock.now])[0][0, 0]
        result = table.move_by(outer=math.radians(-90.0))
        after = truth.axis_motion([truth.clock.now])[0][0, 0]
        assert math.degrees(after - before) == pytest.approx(-90.0, abs=1e-3)  # back 90 deg, not on 270
        assert result.settled and table.master.fault is None
        table.move_to(outer=0.0)
        assert math.remainder(truth.axis_motion([truth.clock.now])[0][0, 0], 2 * math.pi) == pytest.approx(0.0, abs=5 * ARCSEC)
        assert table.master.fault is None
