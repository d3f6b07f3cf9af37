"""One axis's mechanics: a profile generator (the drive's demand) and a servo loop that follows it.

All in encoder counts and seconds. The demand is time-optimal under the rate and
acceleration limits (a trapezoid, computed online so a new set-point can arrive at any
time); the platform follows it through a critically damped loop (its derivative term acts on the
velocity error, a velocity feed-forward), which leaves the small following error of a real table during
acceleration and a quick settling at the end.
"""

from __future__ import annotations

import math


class ServoAxis:
    """Integrates demand (p, v) and true platform motion (x, xd) on a fixed step."""

    def __init__(self, bandwidth_hz: float) -> None:
        self.omega = 2.0 * math.pi * bandwidth_hz
        self.p = 0.0  # demand position, counts
        self.v = 0.0  # demand velocity, counts/s
        self.x = 0.0  # true platform position, counts (unbounded: no INT32 wrap here)
        self.xd = 0.0  # true platform velocity, counts/s
        self.a = 0.0  # demand acceleration of the last step, counts/s^2
        self.e = 0.0  # tracking error p - x and its rate: the loop's state
        self.ed = 0.0
        self.disturbance = 0.0  # counts/s the platform is pushed at, beyond the servo's authority

    def position_step(self, target: float, vmax: float, accel: float, decel: float, dt: float) -> bool:
        """Demand toward ``target``; True once the demand sits on it."""
        d = target - self.p
        if abs(d) <= 0.5 * decel * dt * dt and abs(self.v) <= decel * dt:
            self.p, self.v, self.a = target, 0.0, -self.v / dt
            return True
        # Fastest speed from which the remaining distance can still be stopped in.
        v_stop = math.copysign(min(vmax, math.sqrt(2.0 * decel * abs(d))), d)
        limit = (accel if abs(v_stop) > abs(self.v) and v_stop * self.v >= 0.0 else decel) * dt
        v_old = self.v
        self.v += max(-limit, min(limit, v_stop - self.v))
        p_next = self.p + self.v * dt
        if (target - p_next) * d < 0.0:  # would pass the target within this step
            p_next, self.v = target, 0.0
        self.p = p_next
        self.a = (self.v - v_old) / dt
        return False

    def velocity_step(self, target: float, accel: float, decel: float, dt: float) -> bool:
        """Demand velocity toward ``target``; True once it is there."""
        rate = (accel if abs(target) > abs(self.v) and target * self.v >= 0.0 else decel) * dt
        v_old = self.v
        self.v += max(-rate, min(rate, target - self.v))
        self.p += self.v * dt
        self.a = (self.v - v_old) / dt
        return self.v == target

    def hold(self) -> None:
        """Brakes on, drive disabled: the demand follows the platform, which stops."""
        self.p, self.v, self.a, self.xd, self.e, self.ed = self.x, 0.0, 0.0, 0.0, 0.0, 0.0

    def follow(self, dt: float) -> None:
        """One step of the servo loop, integrated on the tracking error e = p - x.

        e'' = a - 2 w e' - w^2 e: zero error at constant rate, a/w^2 while accelerating.
        """
        if self.disturbance:
            self.xd = self.disturbance
            self.x += self.xd * dt
            self.e, self.ed = self.p - self.x, self.v - self.xd
            return
        self.ed += (self.a - 2.0 * self.omega * self.ed - self.omega * self.omega * self.e) * dt
        self.e += self.ed * dt
        self.x, self.xd = self.p - self.e, self.v - self.ed
