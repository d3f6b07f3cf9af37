"""Soft limits: every command is checked against the station file before any frame is sent."""

from __future__ import annotations

import math

from bench.station import AxisConfig
from bench.turntable.errors import SoftLimitError


def check_position(axis: AxisConfig, target: float) -> None:
    """``target`` (rad, in the axis's own multi-turn frame) must lie within the travel."""
    if not math.isfinite(target):
        raise SoftLimitError(axis.name, "target", "a finite angle", target)
    if axis.travel is None:
        return
    low, high = axis.travel
    if not low <= target <= high:
        raise SoftLimitError(axis.name, "target", f"a position within the travel "
                             f"[{math.degrees(low):g}, {math.degrees(high):g}] deg", _deg(target))


def check_rate(axis: AxisConfig, rate: float, what: str = "rate") -> None:
    if not math.isfinite(rate) or abs(rate) > axis.max_rate:
        raise SoftLimitError(axis.name, what, f"|rate| <= max_rate_deg_s = {math.degrees(axis.max_rate):g} deg/s",
                             _deg(rate))


def check_accel(axis: AxisConfig, accel: float) -> None:
    if not math.isfinite(accel) or not 0.0 < accel <= axis.max_accel:
        raise SoftLimitError(axis.name, "acceleration", f"0 < acceleration <= max_accel_deg_s2 = "
                             f"{math.degrees(axis.max_accel):g} deg/s^2", _deg(accel))


def check_continuous(axis: AxisConfig) -> None:
    if not axis.continuous:
        raise SoftLimitError(axis.name, "rate mode", "a continuous-rotation axis (this one has travel limits)",
                             0.0)


def _deg(value: float) -> float:
    """Degrees for a message, without the radian round-trip's last-digit noise."""
    return float(f"{math.degrees(value):.9g}")
