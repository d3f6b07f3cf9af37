"""How the master paces its SYNC cycles: fixed wall period (hardware) or lockstep (simulation)."""

from __future__ import annotations

from dataclasses import dataclass

IDLE_WALL_PERIOD = 0.005
"""Wall time between SYNCs in lockstep while no drive sends PDOs yet (start-up), s."""

SAMPLED_IDLE_WALL_PERIOD = 0.05
"""Wall time between SYNCs of a drive-time (sampled) station while no procedure waits on the table, s."""


@dataclass(frozen=True)
class Pacing:
    """``wall_period``: minimum wall time per cycle (0: none); ``lockstep``: wait for the drives' TPDOs."""

    wall_period: float
    lockstep: bool
    lockstep_timeout: float = 0.25
    """Wall time to wait for a drive's TPDO before not waiting for it any more (it is then
    caught by heartbeat supervision, in station time)."""
    drive_time: bool = False
    """Station time from the drives' time stamps (0x1013 in TPDO 2) instead of SYNC count x period:
    for a station whose clock something else paces (a simulated unit), SYNC then only samples."""

    @classmethod
    def hardware(cls, sync_period: float) -> "Pacing":
        return cls(sync_period, lockstep=False)

    @classmethod
    def simulated(cls, sync_period: float, speed: float) -> "Pacing":
        return cls(sync_period / speed if speed > 0 else 0.0, lockstep=True)

    @classmethod
    def sampled(cls) -> "Pacing":
        """A simulated station paced by its unit: SYNC as fast as the TPDOs answer, time from the drives."""
        return cls(0.0, lockstep=True, drive_time=True)
