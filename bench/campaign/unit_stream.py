"""The unit's attitude stream as one procedure reads it: once, in order, with every wait and window placed on
its time line.

A simulated unit runs as fast as the bench reads, so when the bench looks (its clock's newest time stamp)
depends on the machine's load: seconds of unit time on a loaded one. A window that started "now" after an
alignment would average a heading that is still settling from a load-dependent point on, and two campaigns of
the same power-ons would differ by tenths of a degree. Here a window starts where the procedure's previous
event ended on the stream itself (an alignment's first operational message, a wait's end), or, after a table
command, at the unit time the session caught up to (:meth:`UnitDriver.catch_up`): the same data time on any
machine. The anchor lives within a step (:meth:`Session.step` clears it): a step starts when it starts.
"""

from __future__ import annotations

import itertools
import queue
from collections.abc import Callable

from bench.errors import ProcedureError
from bench.sgunit.messages import Attitude

FEED_SIZE = 1_000_000
"""Messages the stream holds unread (over a day of 10-Hz attitude): a session that falls further behind fails."""
GET_TIMEOUT_S = 30.0
"""Wall seconds without an attitude before the stream gives up (the unit's silence is caught sooner)."""


class UnitStream:
    """One subscription to the unit's attitude, read forward by a cursor, and the anchor of the next window."""

    def __init__(self, unit: object) -> None:
        self._unit = unit
        self._feed = None
        self._held: Attitude | None = None
        self.anchor: float | None = None
        """Unit time the next wait or window counts from; None: from the newest time the bench has seen."""

    def open(self) -> None:
        """Start reading (before a command whose effect is to be seen on the stream)."""
        if self._feed is None:
            self._feed = self._unit.subscribe([Attitude], maxsize=FEED_SIZE)

    def start(self) -> float:
        """Where the next wait or window starts, unit time, s."""
        return self.anchor if self.anchor is not None else (self._unit.clock.now() or 0.0)

    def next(self) -> Attitude:
        """The next attitude on the stream (one put back by :meth:`hold` first)."""
        self.open()
        if self._held is not None:
            message, self._held = self._held, None
            return message
        message = self._feed.get(timeout=GET_TIMEOUT_S)
        if self._feed.dropped:
            raise ProcedureError(f"{self._feed.dropped} attitude messages were lost: the procedure fell more than "
                                 f"{FEED_SIZE} messages behind the unit")
        return message

    def hold(self, message: Attitude) -> None:
        """Put ``message`` back: it belongs to whatever reads next."""
        self._held = message

    def skip_to(self, end: float, check: Callable[[], None], every: int = 100) -> None:
        """Read past every message up to unit time ``end`` (the first one after it is kept for the next reader)."""
        for n in itertools.count(1):
            message = self.next()
            if message.time_s > end + 1e-6:
                self.hold(message)
                break
            if n % every == 0:
                check()
        self.anchor = end

    def window(self, start: float, seconds: float, check: Callable[[], None], every: int = 100) -> list[Attitude]:
        """The messages in (start, start + seconds]; the next wait or window counts from its end."""
        taken: list[Attitude] = []
        while True:
            message = self.next()
            if message.time_s <= start + 1e-6:
                continue
            if message.time_s > start + seconds + 1e-6:
                self.hold(message)
                break
            taken.append(message)
            if len(taken) % every == 0:
                check()
        self.anchor = start + seconds
        return taken

    def drain(self) -> None:
        """Forget the attitude queued so far: a raw record does not read it, and hours of it would pile up."""
        if self._feed is None:
            return
        self._held = None
        while True:
            try:
                self._feed.queue.get_nowait()
            except queue.Empty:
                return
