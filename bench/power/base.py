"""What a power source does for the bench: switch the unit off, then on, and say how long it was off."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

from bench.errors import BenchError
from bench.unit_interface.config import PowerConfig


class PowerError(BenchError):
    """The power source failed (a supply that does not answer or reports an error, an operator who declined)."""


@dataclass(frozen=True)
class PowerCycle:
    """One power cycle as it happened (wall clock: the unit's own time stops while it is off)."""

    source: str
    off_at: float
    """time.time() when the unit was switched off."""
    on_at: float

    @property
    def off_s(self) -> float:
        return self.on_at - self.off_at


class PowerSource(Protocol):
    config: PowerConfig
    name: str
    description: str
    """One line for a record: the source and, for a supply, its identity and resource."""

    def cycle(self, switched_off: SwitchedOff = lambda earliest_on: None) -> PowerCycle:
        """Switch the unit off, keep it off, switch it on; blocks until power is back. ``switched_off``
        is called once the unit is off (again, if it is switched off again), with the earliest wall time
        power may be back: output received before then is from before the switch-off."""
        ...

    def close(self) -> None:
        ...


SwitchedOff = Callable[[float], None]


def wall() -> float:
    return time.time()
