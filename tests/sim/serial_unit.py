"""Helpers: a simulated unit core served on a real pseudo-terminal, read by the bench's driver."""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator

import numpy as np

from bench.sgunit.driver import UnitDriver
from bench.sgunit.messages import Attitude
from bench.sim.unit.core import SimulatedUnitCore
from bench.sim.unit.serial_server import SerialServer


@contextlib.contextmanager
def served(core: SimulatedUnitCore) -> Iterator[UnitDriver]:
    with SerialServer(core) as server, UnitDriver(server.url, 921_600) as driver:
        yield driver


def attitudes_between(driver: UnitDriver, start_s: float, end_s: float) -> list[Attitude]:
    """Attitude messages with unit time in (start_s, end_s], read through the port."""
    with driver.subscribe([Attitude]) as subscription:
        driver.clock.wait_until(end_s + 0.2)
        messages = []
        while True:
            message = subscription.get(timeout=5.0)
            if message.time_s > end_s + 1e-6:
                return messages
            if message.time_s > start_s + 1e-6:
                messages.append(message)


def mean_heading_deg(messages: list[Attitude]) -> float:
    h = np.radians([m.heading_deg for m in messages])
    return math.degrees(math.atan2(np.sin(h).mean(), np.cos(h).mean())) % 360.0
