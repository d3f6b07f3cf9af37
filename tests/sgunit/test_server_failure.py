"""A simulated unit whose computer fails says why, instead of only falling silent."""

from __future__ import annotations

import logging
import time

from fake_core import FakeCore

from bench.sim.unit.core_interface import OutputConfig
from bench.sim.unit.serial_server import SerialServer


class FailingCore(FakeCore):
    def advance(self) -> list:
        raise ValueError("serial 'SIM-A-SERIAL-TOO-LONG' is longer than 16 characters")


def test_a_failing_simulated_unit_logs_its_error_and_keeps_it(caplog):
    server = SerialServer(FailingCore(), baudrate=921_600, output=OutputConfig(attitude_rate_hz=10))
    with caplog.at_level(logging.ERROR, logger="bench.sim.unit.serial_server"):
        server.start()
        deadline = time.monotonic() + 5.0
        while server.error is None and time.monotonic() < deadline:
            time.sleep(0.01)
        server.stop()
    assert isinstance(server.error, ValueError)
    assert any("the simulated unit stopped" in r.getMessage() and "longer than 16" in r.getMessage()
               for r in caplog.records)
