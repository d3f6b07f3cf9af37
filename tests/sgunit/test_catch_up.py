"""catch_up: after it, the bench's view of unit time is at least the unit's time when it was called."""

from __future__ import annotations

from fake_core import FakeCore

from bench.sgunit.driver import UnitDriver
from bench.sim.unit.core_interface import OutputConfig
from bench.sim.unit.serial_server import SerialServer


class _Witness(FakeCore):
    """Notes the unit time at which each identity query is answered."""

    def __init__(self) -> None:
        super().__init__()
        self.answered_at: list[float] = []

    def identity(self):  # noqa: ANN201 - FakeCore's
        self.answered_at.append(self.index / self.sample_rate_hz)
        return super().identity()


def test_catch_up_brings_the_view_up_to_the_unit_time_of_the_query() -> None:
    core = _Witness()
    with SerialServer(core, output=OutputConfig(10, 0, 0)) as srv, UnitDriver(srv.url, 921_600) as drv:
        for n in range(1, 31):
            drv.clock.wait_until(n * 2.0)
            asked = len(core.answered_at)
            unit_time_before = core.index / core.sample_rate_hz
            reached = drv.catch_up()
            assert len(core.answered_at) == asked + 1 and reached >= unit_time_before - core.block_s - 1e-9
            # the reply follows every block sent before the query was answered (the block then in progress aside)
            assert reached >= core.answered_at[-1] - core.block_s - 1e-9
            assert reached == drv.clock.now()
