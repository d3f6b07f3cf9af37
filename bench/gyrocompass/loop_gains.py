"""Gains of the horizontal-correction loop, per stage, from natural periods and damping.

Each horizontal channel of the modelled horizon frame is a third-order loop

    V' = f_h - k1 (V - V_ref)            (velocity-like state, m/s)
    I' = k3 (V - V_ref) / R              (integral: the horizontal Earth rate in the frame)
    omega_c = V / R + k2 (V - V_ref) / R + I

whose tilt obeys s^3 + k1 s^2 + (1 + k2) w_s^2 s + k3 w_s^2 = 0, w_s^2 = g / R. The loop is
Schuler-tuned when k2 = 0: its undamped natural frequency is then w_s (period 84.4 min) and a
horizontal acceleration, correctly referenced, leaves the frame level.

The frame's azimuth is left free (no slaving to north): slaving through this loop was tried
and, with Schuler tuning kept, its slowest pole cannot be made faster than about 6700 s at
damping 0.6, against 1390 s for the free frame (docs/gyrocompass.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class LoopGains:
    """k1 (1/s), k2 (-), k3 (1/s)."""

    k1: float
    k2: float
    k3: float


def alignment_gains(settling_period: float, damping: float, schuler_frequency: float) -> LoopGains:
    """Accelerated alignment: poles (s + sigma)(s^2 + 2 sigma s + sigma^2 / xi^2).

    sigma = 2 pi xi / (T_d sqrt(1 - xi^2)) for the damped period T_d; the tilt and the
    correction rates settle to 1 % in about 4.6 / sigma.
    """
    sigma = 2.0 * math.pi * damping / (settling_period * math.sqrt(1.0 - damping**2))
    a2 = 3.0 * sigma
    a1 = 2.0 * sigma**2 + sigma**2 / damping**2
    a0 = sigma**3 / damping**2
    ws2 = schuler_frequency**2
    return LoopGains(k1=a2, k2=a1 / ws2 - 1.0, k3=a0 / ws2)


def operational_gains(schuler_frequency: float) -> LoopGains:
    """Operational mode: Schuler-tuned (k2 = 0) with a triple pole at -p, 3 p^2 = w_s^2.

    That is the fastest critically damped loop the Schuler constraint allows: time constant
    1 / p = sqrt(3) / w_s, about 1390 s.
    """
    p = schuler_frequency / math.sqrt(3.0)
    return LoopGains(k1=3.0 * p, k2=0.0, k3=p**3 / schuler_frequency**2)
