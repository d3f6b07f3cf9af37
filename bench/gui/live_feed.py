"""The unit's live data, taken off the reader thread cheaply and handed to the GUI in batches.

The listener runs on the unit driver's reader thread: it only converts a message to a tuple and
appends it to a bounded buffer (the reference attitude, 2 ms to compute, is refreshed at most
every ``REFERENCE_INTERVAL_S`` of wall time and only when the table has moved). The GUI drains the
buffers on a timer, never per message. A campaign's child process runs a feed of its own and sends
what it drains over its pipe; the GUI's feed takes those rows in with :meth:`LiveFeed.extend`.
"""

from __future__ import annotations

import collections
import math
import threading
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from bench.sgunit.messages import Attitude, RawData

REFERENCE_INTERVAL_S = 0.05
MOVED_RAD = 1e-5
"""Table angles that changed by less than this (about 2 arcsec) keep the reference as it is."""
BUFFER = 50_000
ATTITUDE_COLUMNS = ("time_s", "heading_deg", "pitch_deg", "roll_deg", "stage", "flags", "heading_error_deg",
                    "table_moving")
"""``table_moving``: 1 while the table's angles change (the error is then no measurement: the reference lags)."""
RAW_COLUMNS = ("time_s", "gx_deg_s", "gy_deg_s", "gz_deg_s", "ax_mps2", "ay_mps2", "az_mps2")


@dataclass(frozen=True)
class AttitudeSample:
    time_s: float
    heading_deg: float
    pitch_deg: float
    roll_deg: float
    stage: int
    flags: int
    heading_error_deg: float
    """Unit heading minus the reference heading from the table angles, wrapped to (-180, 180]."""


class LiveFeed:
    """Buffers of the unit's attitude (with its heading error) and raw data, from any unit attached."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._attitude: collections.deque[tuple[float, ...]] = collections.deque(maxlen=BUFFER)
        self._raw: collections.deque[tuple[float, ...]] = collections.deque(maxlen=BUFFER)
        self._generation = 0
        self.latest: AttitudeSample | None = None
        self.messages = 0

    def attach(self, table: Any, unit: Any) -> None:
        """Listen to ``unit`` (any thread); a unit attached before falls silent for this feed."""
        with self._lock:
            self._generation += 1
            generation = self._generation
        reference = _Reference(table)

        def listen(message: object) -> None:
            if self._generation != generation:
                return
            if isinstance(message, Attitude):
                error = math.remainder(message.heading_deg - reference.heading_deg(), 360.0)
                sample = AttitudeSample(message.time_s, message.heading_deg, message.pitch_deg, message.roll_deg,
                                        int(message.stage), int(message.flags), error)
                self.latest = sample
                self._attitude.append((message.time_s, message.heading_deg, message.pitch_deg, message.roll_deg,
                                       sample.stage, sample.flags, error, float(reference.moving)))
                self.messages += 1
            elif isinstance(message, RawData):
                period = message.period_us * 1e-6 or 1.0
                g, a = message.delta_angle_rad, message.delta_velocity_mps
                self._raw.append((message.time_s, math.degrees(g[0]) / period, math.degrees(g[1]) / period,
                                  math.degrees(g[2]) / period, a[0] / period, a[1] / period, a[2] / period))
                self.messages += 1

        unit.add_listener(listen)

    def drain(self) -> tuple[np.ndarray, np.ndarray]:
        """What arrived since the last drain: attitude rows (``ATTITUDE_COLUMNS``), raw rows (``RAW_COLUMNS``)."""
        return _rows(_take(self._attitude), len(ATTITUDE_COLUMNS)), _rows(_take(self._raw), len(RAW_COLUMNS))

    def extend(self, attitude: np.ndarray, raw: np.ndarray) -> None:
        """Rows drained by another feed (a campaign's child process), as if they had arrived here (any thread)."""
        if len(attitude):
            self._attitude.extend(attitude.tolist())
            t, heading, pitch, roll, stage, flags, error = attitude[-1].tolist()[:7]
            self.latest = AttitudeSample(t, heading, pitch, roll, int(stage), int(flags), error)
        if len(raw):
            self._raw.extend(raw.tolist())
        self.messages += len(attitude) + len(raw)


def _rows(rows: list, columns: int) -> np.ndarray:
    return np.array(rows, dtype=float) if rows else np.empty((0, columns))


def _take(buffer: collections.deque) -> list:
    out = []
    pop = buffer.popleft
    try:
        for _ in range(len(buffer)):
            out.append(pop())
    except IndexError:
        pass
    return out


class _Reference:
    """``table.reference(table.read().angles)``, refreshed only when due and only when the table moved."""

    def __init__(self, table: Any) -> None:
        self.table = table
        self._angles: np.ndarray | None = None
        self._heading = 0.0
        self._when = 0.0
        self.moving = False
        """The table's angles changed at the last refresh (it is moving)."""

    def heading_deg(self) -> float:
        now = time.monotonic()
        if self._angles is not None and now - self._when < REFERENCE_INTERVAL_S:
            return self._heading
        self._when = now
        angles = np.array([axis.angle() for axis in self.table.axes.values()])
        self.moving = self._angles is not None and bool(np.max(np.abs(angles - self._angles)) > MOVED_RAD)
        if self._angles is None or self.moving:
            self._angles = angles
            self._heading = math.degrees(self.table.reference(self.table.read().angles).attitude[0])
        return self._heading
