"""The one event stream a run publishes; the CLI, the recorder and the GUI are its subscribers."""

from __future__ import annotations

import enum
import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

log = logging.getLogger(__name__)


class State(enum.Enum):
    IDLE = "idle"
    RUNNING = "running"
    PAUSING = "pausing"
    PAUSED = "paused"
    STOPPING = "stopping"
    """A safe stop: the current step finishes, clean-up runs, no quick stop."""
    ABORTING = "aborting"
    FINISHED = "finished"
    FAILED = "failed"


@dataclass(frozen=True)
class Event:
    wall_time: float = field(default_factory=time.time, kw_only=True)


@dataclass(frozen=True)
class StateChanged(Event):
    state: State
    detail: str = ""


@dataclass(frozen=True)
class StepStarted(Event):
    name: str
    index: int


@dataclass(frozen=True)
class StepFinished(Event):
    name: str
    index: int


@dataclass(frozen=True)
class Progress(Event):
    done: int
    total: int
    unit_seconds_left: float | None
    """Estimated unit time to the end (None until a step has finished)."""
    wall_seconds_left: float | None


@dataclass(frozen=True)
class Measurement(Event):
    """A measured value with its limits and verdict, decided once, here, for the record and report."""

    name: str
    value: float
    unit: str
    low: float | None
    high: float | None

    @property
    def passed(self) -> bool:
        return (self.low is None or self.value >= self.low) and (self.high is None or self.value <= self.high)

    @property
    def verdict(self) -> str:
        return "PASS" if self.passed else "FAIL"


@dataclass(frozen=True)
class LogLine(Event):
    level: str
    text: str


Subscriber = Callable[[Event], None]


class EventBus:
    """Delivers each event to every subscriber in the publisher's thread; a failing subscriber is
    logged and dropped from that delivery, never allowed to stop the run."""

    def __init__(self) -> None:
        self._subscribers: list[Subscriber] = []
        self._lock = threading.Lock()

    def subscribe(self, subscriber: Subscriber) -> Callable[[], None]:
        with self._lock:
            self._subscribers.append(subscriber)
        return lambda: self._unsubscribe(subscriber)

    def publish(self, event: Event) -> None:
        with self._lock:
            subscribers = list(self._subscribers)
        for subscriber in subscribers:
            try:
                subscriber(event)
            except Exception:  # a broken front end must not break a campaign
                log.exception("event subscriber %r failed on %r", subscriber, event)

    def _unsubscribe(self, subscriber: Subscriber) -> None:
        with self._lock:
            if subscriber in self._subscribers:
                self._subscribers.remove(subscriber)
