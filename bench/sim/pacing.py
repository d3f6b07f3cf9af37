"""The simulation's pacing of the CAN master (injected into it; the hardware master knows none of these)."""

from __future__ import annotations

from bench.turntable.pacing import Pacing


def lockstep(sync_period: float, speed: float) -> Pacing:
    """A simulated table stepped by SYNC: wait for the drives' TPDOs, ``speed`` x real time (0: unthrottled);
    station time is SYNC count x period, the table's own clock."""
    return Pacing(sync_period / speed if speed > 0 else 0.0, lockstep=True, clock="sync_count")


def sampled() -> Pacing:
    """A simulated station paced by its unit: SYNC as fast as the TPDOs answer, time from the drives."""
    return Pacing(0.0, lockstep=True, clock="drive")
