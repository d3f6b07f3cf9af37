"""The session's reading of the unit's attitude: one stream, read forward, windows placed on its time line."""

from __future__ import annotations

import queue

import pytest

from bench.campaign.unit_stream import UnitStream
from bench.errors import ProcedureError
from bench.sgunit.messages import Attitude, StatusFlags


class _Feed:
    def __init__(self) -> None:
        self.queue: queue.Queue[Attitude] = queue.Queue()
        self.dropped = 0

    def get(self, timeout: float) -> Attitude:
        return self.queue.get(timeout=timeout)


class _Unit:
    """Ten attitudes a second, each heading its own time stamp in seconds (so a mean shows its window)."""

    def __init__(self, seconds: float) -> None:
        self.feed = _Feed()
        for n in range(1, round(seconds * 10) + 1):
            self.feed.queue.put(Attitude(n * 100_000, n / 10, 0.0, 0.0, (1.0, 0.0, 0.0, 0.0), 3,
                                         StatusFlags.ATTITUDE_VALID, 50.0))

    def subscribe(self, types, maxsize):  # noqa: ANN001, ANN201 - the driver's
        return self.feed


def test_a_wait_then_a_window_take_the_data_that_follows_on_the_stream_not_what_is_newest():
    stream = UnitStream(_Unit(60.0))
    stream.anchor = 10.0  # e.g. the alignment's first operational output
    stream.skip_to(stream.start() + 5.0, lambda: None)
    window = stream.window(stream.start(), 2.0, lambda: None)
    assert [m.heading_deg for m in window] == pytest.approx([15.1 + k / 10 for k in range(20)])
    assert stream.anchor == 17.0 and stream.next().time_s == pytest.approx(17.1)  # nothing of it skipped


def test_drain_forgets_what_is_queued_and_lost_messages_fail_loudly():
    unit = _Unit(5.0)
    stream = UnitStream(unit)
    stream.open()
    stream.drain()
    assert unit.feed.queue.empty()
    unit.feed.queue.put(Attitude(6_000_000, 6.0, 0.0, 0.0, (1.0, 0.0, 0.0, 0.0), 3, StatusFlags(0), 50.0))
    unit.feed.dropped = 3
    with pytest.raises(ProcedureError, match="3 attitude messages were lost"):
        stream.next()
