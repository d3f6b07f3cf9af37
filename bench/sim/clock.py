"""Simulated time: the clock a simulated station runs on, advanced by whoever paces the station."""

from __future__ import annotations

import threading
from collections.abc import Callable

AdvanceListener = Callable[[float, float], None]


class SimClock:
    """Simulated seconds since the station started; listeners hear every advance (t0, t1]."""

    def __init__(self) -> None:
        self._now = 0.0
        self._listeners: list[AdvanceListener] = []
        self._lock = threading.Lock()

    @property
    def now(self) -> float:
        return self._now

    def subscribe(self, listener: AdvanceListener) -> None:
        with self._lock:
            self._listeners.append(listener)

    def unsubscribe(self, listener: AdvanceListener) -> None:
        with self._lock:
            self._listeners.remove(listener)

    def advance(self, t: float) -> None:
        """Move the clock to ``t`` (never backwards) and tell every listener."""
        if t < self._now:
            raise ValueError(f"simulated time cannot go backwards ({t} < {self._now})")
        t0, self._now = self._now, t
        with self._lock:
            listeners = list(self._listeners)
        for listener in listeners:
            listener(t0, t)
