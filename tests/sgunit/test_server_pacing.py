"""Back-pressure on the pty: unthrottled the unit waits for the bench; paced in real time it drops bytes."""

from __future__ import annotations

import time

from fake_core import FakeCore

from bench.sgunit.driver import UnitDriver
from bench.sgunit.messages import Attitude
from bench.sim.unit.core_interface import OutputConfig
from bench.sim.unit.serial_server import SerialServer


def test_unthrottled_unit_stands_still_while_nobody_reads() -> None:
    core = FakeCore()
    with SerialServer(core, output=OutputConfig(100, 100, 0)) as srv:
        time.sleep(0.3)  # the kernel buffer fills, the write blocks, the unit's time stops
        stalled = core.index
        time.sleep(0.3)
        assert core.index == stalled and srv.stats.bytes_dropped == 0
        with UnitDriver(srv.url, 921_600) as drv:
            drv.clock.sleep(5.0)  # reading again lets it run on
        assert core.index > stalled + 400


def test_real_time_unit_runs_on_and_drops_what_the_line_cannot_hold() -> None:
    core = FakeCore()
    speed = 20.0
    with SerialServer(core, speed=speed, output=OutputConfig(100, 100, 0)) as srv:
        time.sleep(0.8)  # about 16 unit seconds, 200 kB: more than a pty holds
        assert srv.stats.bytes_dropped > 0
        assert core.index / core.sample_rate_hz > 0.5 * 0.8 * speed
        with UnitDriver(srv.url, 921_600) as drv, drv.subscribe([Attitude]) as sub:
            drv.clock.sleep(8.0)  # past what the pty had buffered (at most a few unit seconds)
            t0 = drv.clock.sleep(0.0)
            w0 = time.monotonic()
            drv.clock.sleep(4.0)  # 4 unit s at 20x real time: 0.2 s, never less
            assert time.monotonic() - w0 > 0.1  # runs on at its pace, not faster
            assert time.monotonic() - w0 < 2.0  # a hang guard only, 10x the expected time
            assert isinstance(sub.get(1.0), Attitude)
            assert drv.clock.now() >= t0 + 4.0
