"""Data time: waits are in unit seconds, driven by the unit's stamps, with a wall-clock watchdog."""

from __future__ import annotations

import threading
import time

import pytest

from bench.sgunit.clock import DataClock
from bench.sgunit.driver import UnitDriver
from bench.sgunit.errors import UnitDisconnected, UnitSilent


def test_600_unit_seconds_take_far_less_wall_time_unthrottled(driver: UnitDriver) -> None:
    start = driver.clock.sleep(0.0)
    t0 = time.monotonic()
    reached = driver.clock.sleep(600.0)
    wall = time.monotonic() - t0
    assert reached >= start + 600.0 - 1e-6  # time stamps are whole microseconds
    assert wall < 60.0, f"600 unit seconds took {wall:.1f} s of wall time"
    assert driver.stats.frames >= 600 * 200 * 0.99  # 100 Hz attitude + 100 Hz raw really went over the line


def test_real_time_pacing(core) -> None:  # noqa: ANN001
    from bench.sim.unit.core_interface import OutputConfig
    from bench.sim.unit.serial_server import SerialServer

    with SerialServer(core, speed=4.0, output=OutputConfig(100, 0, 0)) as srv, UnitDriver(srv.url, 921_600) as drv:
        drv.clock.sleep(0.0)
        t0 = time.monotonic()
        drv.clock.sleep(2.0)  # 2 unit seconds at 4x real time: 0.5 s, never less (a loaded machine: more)
        wall = time.monotonic() - t0
        assert wall > 0.35  # paced: the unit's time does not run ahead of 4x real time
        assert wall < 5.0  # a hang guard only, 10x the expected time


def test_wait_wakes_on_the_stamp_that_reaches_the_target() -> None:
    clock = DataClock()
    clock.update(1_000_000)
    done = threading.Event()
    threading.Thread(target=lambda: (clock.wait_until(1.5), done.set()), daemon=True).start()
    clock.update(1_400_000)
    assert not done.wait(0.1)
    clock.update(1_500_000)
    assert done.wait(1.0)


def test_unit_power_loss_keeps_data_time_monotonic() -> None:
    clock = DataClock()
    clock.update(5_000_000)
    clock.update(10_000)  # the unit's own clock restarted
    assert clock.now() == pytest.approx(5.01) and clock.epochs == 1
    clock.update(4_990_000)  # small steps back (e.g. attitude lagging raw data) are not resets
    assert clock.epochs == 1


def test_watchdog_turns_silence_into_an_error() -> None:
    clock = DataClock(watchdog_s=0.2)
    clock.update(0)
    t0 = time.monotonic()
    with pytest.raises(UnitSilent, match="no unit time stamps"):
        clock.sleep(1.0)
    assert time.monotonic() - t0 < 2.0  # a hang guard only, 10x the watchdog


def test_link_failure_wakes_waiters() -> None:
    clock = DataClock()
    clock.update(0)
    threading.Timer(0.1, clock.fail, args=(UnitDisconnected("gone"),)).start()
    with pytest.raises(UnitDisconnected, match="gone"):
        clock.wait_until(10.0)
