"""A unit on one serial port, whatever its protocol: the port, its reader thread, the recording of every
byte, the subscribers and listeners of its messages, and the one failure every waiter receives.

:class:`bench.sgunit.driver.UnitDriver` (the binary protocol) and :class:`bench.unit_drivers.nmea_driver.NmeaUnitDriver`
(talk-only NMEA) are links that differ in what their reader makes of the bytes (``_read_loop``).
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import serial

from bench.sgunit.clock import DataClock
from bench.sgunit.errors import UnitDisconnected, UnitError, UnitTimeout
from bench.sgunit.recorder import Recorder

READ_TIMEOUT_S = 0.02
"""Longest the reader blocks in one read: bounds command latency and shutdown time."""
READ_CHUNK = 4096


class _Feed(queue.Queue):
    """A queue whose reader can put a whole chunk's messages before it wakes the subscriber once."""

    def __init__(self, maxsize: int) -> None:
        super().__init__(maxsize)
        self.unwoken = 0
        """Messages put quietly since the last :meth:`wake`."""

    def put_quietly(self, item: Any) -> None:
        """``put_nowait`` without waking a waiting reader (:meth:`wake` does); raises queue.Full."""
        with self.mutex:
            if 0 < self.maxsize <= self._qsize():
                raise queue.Full
            self._put(item)
            self.unfinished_tasks += 1
        self.unwoken += 1

    def wake(self) -> None:
        if self.unwoken:
            with self.mutex:
                self.not_empty.notify(self.unwoken)
            self.unwoken = 0


class Subscription:
    """A queue of the link's messages (optionally of some types only).

    The reader never blocks on a slow subscriber: when the queue is full the message
    is dropped and counted in ``dropped``.
    """

    def __init__(self, link: SerialLink, types: tuple[type, ...] | None, maxsize: int) -> None:
        self._link = link
        self.types = types
        self.queue: _Feed = _Feed(maxsize)
        self.dropped = 0

    def offer(self, message: Any, wake: bool = True) -> None:
        """Queue ``message``; ``wake`` False leaves waking the subscriber to :meth:`wake`."""
        if self.types is None or isinstance(message, self.types):
            try:
                if wake:
                    self.queue.put_nowait(message)
                else:
                    self.queue.put_quietly(message)
            except queue.Full:
                self.dropped += 1

    def wake(self) -> None:
        """Wake the subscriber for the messages queued quietly."""
        self.queue.wake()

    def get(self, timeout: float | None = None) -> Any:
        """Next message; raises the link's error once the queue is drained after a failure."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            try:
                return self.queue.get(timeout=0.05)
            except queue.Empty:
                if self._link.failure is not None:
                    raise self._link.failure from None
                if deadline is not None and time.monotonic() > deadline:
                    raise UnitTimeout(f"no message from the unit within {timeout:.1f} s") from None

    def close(self) -> None:
        self._link.unsubscribe(self)

    def __enter__(self) -> Subscription:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class SerialLink:
    """Open the port (stale input discarded), run ``_read_loop(port)`` on a thread, publish, fail once."""

    reader_name = "unit-reader"

    def __init__(self, url: str, baudrate: int, *, record_to: str | Path | None, clock_watchdog_s: float,
                 write_timeout_s: float | None = None) -> None:
        self.url = url
        self.baudrate = baudrate
        self.clock = DataClock(clock_watchdog_s)
        self.recorder = Recorder(record_to) if record_to is not None else None
        self.failure: UnitError | None = None
        self._write_timeout_s = write_timeout_s
        self._serial: serial.SerialBase | None = None
        self._reader: threading.Thread | None = None
        self._stop = threading.Event()
        self._cond = threading.Condition()
        self._subscriptions: list[Subscription] = []
        self._listeners: list[Callable[[Any], None]] = []
        self._fault_listeners: list[Callable[[UnitError], None]] = []
        self._in_chunk = False

    # -- lifecycle -----------------------------------------------------------------
    def open(self) -> Any:
        try:
            port = serial.serial_for_url(self.url, baudrate=self.baudrate, timeout=READ_TIMEOUT_S,
                                         write_timeout=self._write_timeout_s)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise UnitDisconnected(f"cannot open the unit's port {self.url!r} at {self.baudrate} Bd: {exc}") from None
        port.reset_input_buffer()  # stale bytes from before we opened are not this session's
        self._serial = port
        self.failure = None
        self.clock.clear_failure()
        self._opened()
        self._stop.clear()
        self._reader = threading.Thread(target=self._read_loop, args=(port,), name=f"{self.reader_name} {self.url}",
                                        daemon=True)
        self._reader.start()
        return self

    def _opened(self) -> None:
        """A protocol's own state, reset at each open (before the reader starts)."""

    def _read_loop(self, port: serial.SerialBase) -> None:
        raise NotImplementedError

    def close(self) -> None:
        self._stop.set()
        if self._reader is not None and self._reader is not threading.current_thread():
            self._reader.join(timeout=2.0)
        self._reader = None
        if self._serial is not None:
            try:
                self._serial.close()
            except (serial.SerialException, OSError):
                pass
            self._serial = None

    def shutdown(self) -> None:
        """Close the port and the recording."""
        self.close()
        if self.recorder is not None:
            self.recorder.close()

    def __enter__(self) -> Any:
        return self.open()

    def __exit__(self, *exc: object) -> None:
        self.shutdown()

    def check(self) -> None:
        """Raise the link's error, if it has one."""
        if self.failure is not None:
            raise self.failure

    # -- subscribers ---------------------------------------------------------------
    def subscribe(self, types: Iterable[type] | None = None, maxsize: int = 100_000) -> Subscription:
        sub = Subscription(self, tuple(types) if types is not None else None, maxsize)
        with self._cond:
            self._subscriptions = [*self._subscriptions, sub]
        return sub

    def unsubscribe(self, sub: Subscription) -> None:
        with self._cond:
            self._subscriptions = [s for s in self._subscriptions if s is not sub]

    def add_listener(self, callback: Callable[[Any], None]) -> None:
        """``callback(message)`` runs on the reader thread: keep it short, never block."""
        with self._cond:
            self._listeners = [*self._listeners, callback]

    def add_fault_listener(self, callback: Callable[[UnitError], None]) -> None:
        """``callback(error)`` runs on the reader thread when the link fails (silence, a lost port):
        keep it short, never block (a station supervisor's hook)."""
        with self._cond:
            self._fault_listeners = [*self._fault_listeners, callback]

    def _fail(self, error: UnitError) -> None:
        with self._cond:
            self.failure = error
            self._cond.notify_all()
        self.clock.fail(error)
        for listener in self._fault_listeners:
            listener(error)

    def _publish(self, message: Any) -> None:
        wake = not self._in_chunk
        for sub in self._subscriptions:
            sub.offer(message, wake)
        for listener in self._listeners:
            listener(message)

    @contextmanager
    def _chunk(self) -> Iterator[None]:
        """Publish a chunk's messages with one wake-up of each subscriber at its end, not one a message: a
        fast unit sends tens of messages a read, and a subscriber woken for each costs the reader a thread switch
        each time."""
        self._in_chunk = True
        try:
            yield
        finally:
            self._in_chunk = False
            for sub in self._subscriptions:
                sub.wake()
