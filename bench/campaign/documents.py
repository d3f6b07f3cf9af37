"""The campaign as a stream of documents, as Bluesky's RunEngine emits them: a start, the engine's own events
(step started and finished, measurement, log line, state), a fault (the supervisor's :class:`Fault`, or the
procedure's error as one), a stop.

The runner emits; the record writer, the history and the control charts subscribe
(:mod:`bench.campaign.subscribers`), as the front ends subscribe to the engine's events. A subscriber is
any callable taking one document; they are called in the order they subscribed, on the thread that emits.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from bench.campaign.supervisor import Fault
from bench.records.record import Record


@dataclass(frozen=True)
class Start:
    """The campaign (or one more attempt at it, on a resume) begins into ``record``."""

    record: Record
    procedure: str


@dataclass(frozen=True)
class Stop:
    """The campaign's end. ``summary``: the results of a finished campaign (subscribers before the record writer
    may add their sections to it: the control charts do); None for an unfinished one."""

    record: Record
    procedure: str
    summary: dict[str, Any] | None


class Stream:
    """The campaign's documents, handed to each subscriber in turn."""

    def __init__(self, subscribers: list[Callable[[Any], None]] = ()) -> None:
        self._subscribers = list(subscribers)

    def subscribe(self, subscriber: Callable[[Any], None]) -> None:
        self._subscribers.append(subscriber)

    def emit(self, document: Any) -> None:
        for subscriber in self._subscribers:
            subscriber(document)


__all__ = ["Fault", "Start", "Stop", "Stream"]
