"""Data time: a clock driven by the unit's own time stamps, for procedures to wait on.

A procedure that says "wait 600 s" means 600 s of the unit's data, not of the PC's
clock: on hardware that is ten minutes, on an unthrottled simulated station a few
seconds. A wall-clock watchdog turns total silence into an error instead of a hang.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from bench.sgunit.errors import UnitError, UnitSilent

EPOCH_RESET_US = 1_000_000
"""A time stamp this far behind the last one means the unit's clock restarted (power loss)."""


class DataClock:
    """Monotonic unit time across unit power losses; ``update`` is fed by the driver's reader."""

    def __init__(self, watchdog_s: float = 5.0) -> None:
        self.watchdog_s = watchdog_s
        self.epochs = 0
        """How often the unit's own clock went back to zero (each adds the old time as offset)."""
        self._cond = threading.Condition()
        self._now_us: int | None = None
        self._last_raw_us: int | None = None
        self._offset_us = 0
        self._last_update = time.monotonic()
        self._failure: UnitError | None = None
        self._targets: list[int] = []
        self.explain_silence: Callable[[], str] = lambda: ""
        """The driver's reason why no time stamps come ("" if it knows none): said instead of the bare silence."""

    def update(self, time_us: int) -> None:
        with self._cond:
            last = self._last_raw_us
            if last is not None and time_us < last - EPOCH_RESET_US:
                self._offset_us += last
                self.epochs += 1
            self._last_raw_us = time_us
            t = time_us + self._offset_us
            if self._now_us is None or t > self._now_us:
                self._now_us = t
            self._last_update = time.monotonic()
            if self._targets and self._now_us >= min(self._targets):
                self._cond.notify_all()

    def now(self) -> float | None:
        """Unit time in seconds, None before the first time stamp."""
        with self._cond:
            return None if self._now_us is None else self._now_us * 1e-6

    def fail(self, error: UnitError) -> None:
        """Wake every waiter with ``error`` (the link is gone)."""
        with self._cond:
            self._failure = error
            self._cond.notify_all()

    def clear_failure(self) -> None:
        with self._cond:
            self._failure = None
            self._last_update = time.monotonic()

    def wait_until(self, unit_time_s: float) -> float:
        """Block until the unit's data reaches ``unit_time_s``; returns the unit time reached."""
        target = round(unit_time_s * 1e6)
        with self._cond:
            self._targets.append(target)
            try:
                while self._now_us is None or self._now_us < target:
                    self._raise_if_stuck(unit_time_s)
                    self._cond.wait(timeout=0.05)
                return self._now_us * 1e-6
            finally:
                self._targets.remove(target)

    def sleep(self, unit_seconds: float) -> float:
        """Wait ``unit_seconds`` of unit time from now (from the first time stamp if none yet)."""
        with self._cond:
            while self._now_us is None:
                self._raise_if_stuck(unit_seconds)
                self._cond.wait(timeout=0.05)
            start = self._now_us * 1e-6
        return self.wait_until(start + unit_seconds)

    def _raise_if_stuck(self, target_s: float) -> None:
        if self._failure is not None:
            raise self._failure
        silent = time.monotonic() - self._last_update
        if silent > self.watchdog_s:
            reason = self.explain_silence()
            if reason:
                raise UnitSilent(reason)
            now = "none yet" if self._now_us is None else f"{self._now_us * 1e-6:.3f} s"
            raise UnitSilent(f"no unit time stamps for {silent:.1f} s of wall time while waiting for unit "
                             f"time {target_s:.3f} s (unit time: {now})")
