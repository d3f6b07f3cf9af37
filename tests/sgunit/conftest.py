"""Fixtures: a simulated unit (test core) on a real pty, and the bench's driver on its slave path."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from fake_core import FakeCore  # noqa: E402

from bench.sgunit.driver import UnitDriver  # noqa: E402
from bench.sim.unit.core_interface import OutputConfig  # noqa: E402
from bench.sim.unit.serial_server import SerialServer  # noqa: E402

BAUD = 921_600


@pytest.fixture
def core() -> FakeCore:
    return FakeCore()


@pytest.fixture
def server(core: FakeCore) -> Iterator[SerialServer]:
    srv = SerialServer(core, baudrate=BAUD, output=OutputConfig(attitude_rate_hz=100, raw_rate_hz=100),
                       keep_sent=True)
    srv.start()
    yield srv
    srv.stop()
    assert srv.error is None, f"server thread failed: {srv.error!r}"


@pytest.fixture
def driver(server: SerialServer, tmp_path: Path) -> Iterator[UnitDriver]:
    drv = UnitDriver(server.url, BAUD, record_to=tmp_path / "session.sgraw")
    drv.open()
    yield drv
    drv.shutdown()
