"""The one event stream a run publishes; the CLI, the recorder and the GUI are its subscribers."""

from __future__ import annotations

import enum
import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from bench.outcome import Outcome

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
    """Steps done, those recorded by an earlier attempt included."""
    total: int
    """Steps in the procedure's plan: exact from the start, and after a resume."""
    unit_seconds_left: float | None
    """Estimated unit time to the end (None until a step has run in this attempt)."""
    wall_seconds_left: float | None
    phase: str = ""
    """The step running or last done."""


PASS, FAIL, INFO = Outcome.PASS, Outcome.FAIL, Outcome.INFO
"""A measurement's verdict; INFO: a figure with no limit, which decides nothing."""


@dataclass(frozen=True)
class Measurement(Event):
    """A measured value with its limits and its verdict: the unit of the record.

    The verdict is decided once, when the measurement is made (from its limits and decision rule);
    the campaign's verdict, results.json, the history, the GUI and the
    report all read it from here.
    """

    name: str
    value: float
    unit: str
    low: float | None = None
    high: float | None = None
    verdict: str = ""
    """PASS, FAIL or INFO; decided from the limits when not given."""
    step: str | None = None
    """The step it was taken in (None: outside a recorded step)."""
    uncertainty: float | None = None
    """Standard uncertainty (k = 1) where known, in ``unit``."""
    rule: str = ""
    """The decision rule."""
    doc: str = ""
    section: str | None = None
    """The results section it belongs to (its verdict is that of its measurements)."""
    figure: str | None = None
    """Its key among the history's key figures (several sharing one: the largest magnitude)."""
    acceptance_low: float | None = None
    acceptance_high: float | None = None
    """The acceptance limits the decision rule applied (equal to the limits under simple acceptance)."""
    risk: float | None = None
    """Specific risk of the verdict for this result (false accept for a PASS, false reject for a FAIL)."""
    expanded_uncertainty: float | None = None
    """U where the result states it (its budget's coverage interval), in ``unit``."""
    risk_kind: str | None = None
    """What ``risk`` is the probability of: "false accept" (a PASS) or "false reject" (a FAIL)."""
    statement: str | None = None
    """ILAC-G8's non-binary statement beside the verdict: pass, conditional pass, conditional fail or fail."""
    interval: list[float] | None = None
    """The 95.45 % coverage interval of the true value (both ends: asymmetric where the distribution is)."""
    distribution: str | None = None
    """The distribution the interval, the acceptance limits and the risk are computed on."""

    def __post_init__(self) -> None:
        if not self.verdict:
            judged = self.low is not None or self.high is not None
            low = self.low if self.acceptance_low is None else self.acceptance_low
            high = self.high if self.acceptance_high is None else self.acceptance_high
            passed = (low is None or self.value >= low) and (high is None or self.value <= high)
            object.__setattr__(self, "verdict", (PASS if passed else FAIL) if judged else INFO)

    @property
    def passed(self) -> bool:
        return self.verdict != FAIL

    def to_dict(self) -> dict:
        """The measurement as the record keeps it (no wall time: it is in events.jsonl)."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "wall_time"}

    @classmethod
    def from_dict(cls, data: dict) -> Measurement:
        return cls(**{f.name: data[f.name] for f in fields(cls) if f.name in data and f.name != "wall_time"})


def verdict(measurements: list[Measurement]) -> str:
    """PASS when every judged measurement passed and at least one was judged; otherwise FAIL.

    The one place a verdict is decided from measurements: the campaign's, and each results section's."""
    judged = [m for m in measurements if m.verdict != INFO]
    return PASS if judged and all(m.verdict == PASS for m in judged) else FAIL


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
