"""Parameters of the unit's algorithm: stage durations, loop design, filtering."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class AlgorithmConfig:
    """Durations in seconds of unit time; see docs/gyrocompass.md for how the defaults were chosen."""

    update_rate_hz: float = 10.0
    """Attitude and correction update rate (the sample rate must be a multiple of it)."""
    coarse_alignment_s: float = 120.0
    """Stage 1: averaging time of the trigonometric (analytic) alignment."""
    fine_alignment_s: float = 480.0
    """Stage 2: accelerated alignment with high-gain horizontal correction."""
    fine_settling_period_s: float = 200.0
    """Stage 2 loop: damped period T_d of the pole placement."""
    fine_damping: float = 0.707
    moving_average_s: float = 300.0
    """Length of the moving average of the correction rates that give the heading."""
    motion_threshold_dps: float = 0.05
    """A block rate above this during stage 1 means the base moves: coarse alignment restarts."""
