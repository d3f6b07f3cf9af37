"""How the master paces its SYNC cycles and where its station time comes from.

The hardware master knows one pacing, :meth:`Pacing.hardware`: SYNC on a fixed wall period and
station time from the host's monotonic clock at each TPDO's reception (or the drives' own 0x1013
time stamps where they send them), never the SYNC count, which stretches with a loaded host or bus.
A simulation injects its own pacing.
"""

from __future__ import annotations

from dataclasses import dataclass

IDLE_WALL_PERIOD = 0.005
"""Wall time between SYNCs in lockstep while no drive sends PDOs yet (start-up), s."""

SAMPLED_IDLE_WALL_PERIOD = 0.05
"""Wall time between SYNCs of a drive-time (sampled) station while no procedure waits on the table, s."""

SAMPLED_COMMAND_WALL_PERIOD = 0.001
"""Wall time from a command sent while nobody waits to a sampled station's next SYNC, s: the table attends from
the command until a SYNC, so the SYNC follows soon, once a wait the command may precede has begun."""

CLOCKS = ("reception", "drive", "sync_count")


@dataclass(frozen=True)
class Pacing:
    """``wall_period``: minimum wall time per cycle (0: none); ``lockstep``: wait for the drives' TPDOs;
    ``clock``: station time from the host's monotonic clock at reception (hardware), from the drives'
    0x1013 time stamps mapped in TPDO 2 (``drive``), or SYNC count x period (a table stepped by SYNC)."""

    wall_period: float
    lockstep: bool
    lockstep_timeout: float = 0.25
    """Wall time to wait for a drive's TPDO before not waiting for it any more (it is then
    caught by heartbeat supervision, in station time)."""
    clock: str = "reception"

    def __post_init__(self) -> None:
        if self.clock not in CLOCKS:
            raise ValueError(f"pacing clock {self.clock!r}; expected one of {', '.join(CLOCKS)}")

    @property
    def drive_time(self) -> bool:
        """Station time from the drives' time stamps (0x1013 in TPDO 2): SYNC then only samples."""
        return self.clock == "drive"

    @classmethod
    def hardware(cls, sync_period: float) -> "Pacing":
        return cls(sync_period, lockstep=False, clock="reception")
