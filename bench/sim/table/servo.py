"""One axis's mechanics: a profile generator (the drive's demand) and a servo loop that follows it.

All in encoder counts and seconds. The profile (p, v) is time-optimal under the rate
and acceleration limits (a trapezoid, computed online so a new set-point can arrive at
any time). A moving average over A/J seconds then limits the jerk to J, the usual FIR
jerk filter of motion controllers: it keeps the end point and lengthens the move by
A/J. The platform follows that command through a critically damped loop (its derivative
term acts on the velocity error, a velocity feed-forward), which leaves the small
following error of a real table during acceleration and a quick settling at the end.
"""

from __future__ import annotations

import collections
import math

import numpy as np


class ServoAxis:
    """Integrates demand (p, v) and true platform motion (x, xd) on a fixed step."""

    def __init__(self, bandwidth_hz: float) -> None:
        self.omega = 2.0 * math.pi * bandwidth_hz
        self.p = 0.0  # profile position, counts
        self.v = 0.0  # profile velocity, counts/s
        self.cmd = 0.0  # jerk-limited position command, counts
        self.cmd_v = 0.0  # its velocity, counts/s
        self.a = 0.0  # its acceleration over the last step, counts/s^2
        self._window: collections.deque[float] = collections.deque([0.0])
        self._window_sum = 0.0
        self._steady = 0  # steps the profile position has not changed
        self.x = 0.0  # true platform position, counts (unbounded: no INT32 wrap here)
        self.xd = 0.0  # true platform velocity, counts/s
        self.e = 0.0  # tracking error p - x and its rate: the loop's state
        self.ed = 0.0
        self.disturbance = 0.0  # counts/s the platform is pushed at, beyond the servo's authority

    def position_step(self, target: float, vmax: float, accel: float, decel: float, dt: float) -> bool:
        """Demand toward ``target``; True once the demand sits on it."""
        d = target - self.p
        if abs(d) <= 0.5 * decel * dt * dt and abs(self.v) <= decel * dt:
            self.p, self.v = target, 0.0
            return True
        # Fastest speed from which the remaining distance can still be stopped in, for
        # discrete steps (v dt + ... stopping distance v^2/2a + v dt/2).
        braking = decel * (math.sqrt(0.25 * dt * dt + 2.0 * abs(d) / decel) - 0.5 * dt)
        v_stop = math.copysign(min(vmax, braking), d)
        limit = (accel if abs(v_stop) > abs(self.v) and v_stop * self.v >= 0.0 else decel) * dt
        self.v += max(-limit, min(limit, v_stop - self.v))
        p_next = self.p + self.v * dt
        if (target - p_next) * d < 0.0:  # would pass the target within this step
            p_next, self.v = target, 0.0
        self.p = p_next
        return False

    def velocity_step(self, target: float, accel: float, decel: float, dt: float) -> bool:
        """Demand velocity toward ``target``; True once it is there."""
        rate = (accel if abs(target) > abs(self.v) and target * self.v >= 0.0 else decel) * dt
        self.v += max(-rate, min(rate, target - self.v))
        self.p += self.v * dt
        return self.v == target

    def set_jerk_time(self, seconds: float, dt: float) -> None:
        """Moving-average length A/J; changed only while the command stands still."""
        length = max(1, round(seconds / dt))
        if length != len(self._window) and self.settled_command():
            self._window = collections.deque([self.p] * length)
            self._window_sum = self.p * length

    def settled_command(self) -> bool:
        """True when the command has caught up with the profile and stands still."""
        return self.v == 0.0 and self.cmd_v == 0.0 and self.cmd == self.p

    def shift(self, delta: float) -> None:
        """Move every position by ``delta`` (homing redefines the zero)."""
        self.p += delta
        self.cmd += delta
        self.x += delta
        self._window = collections.deque(value + delta for value in self._window)
        self._window_sum = sum(self._window)

    def at_rest(self, tolerance: float = 1e-9) -> bool:
        """Profile, jerk filter and loop all still (to ``tolerance`` counts): a step changes nothing."""
        return (self.settled_command() and self._steady >= len(self._window) and not self.disturbance
                and abs(self.e) < tolerance and abs(self.ed) < tolerance)

    def gliding(self, dt: float, tolerance: float = 1e-6) -> bool:
        """At a constant rate with every transient gone: a step of any length just moves everything on."""
        w = self._window
        return (self.v != 0.0 and not self.disturbance and abs(self.cmd_v - self.v) < tolerance * (1 + abs(self.v))
                and abs(self.e) < tolerance and abs(self.ed) < tolerance
                and abs((w[-1] - w[0]) - self.v * dt * (len(w) - 1)) < tolerance * (1 + abs(self.v)))

    def glide(self, seconds: float) -> None:
        """Move profile, jerk filter, command and platform on at the constant rate (see :meth:`gliding`)."""
        shift = self.v * seconds
        self.p += shift
        self.cmd += shift
        self.x += shift
        self._window = collections.deque(value + shift for value in self._window)
        self._window_sum += shift * len(self._window)

    def rest(self) -> None:
        """Settle the residue of the loop exactly (it is below a nano-count): the platform sits on the command."""
        self.e = self.ed = self.xd = self.a = 0.0
        self.x = self.cmd

    def hold(self) -> None:
        """Brakes on, drive disabled: profile and command follow the platform, which stops."""
        self.p = self.cmd = self.x
        self.v = self.cmd_v = self.a = self.xd = self.e = self.ed = 0.0
        self._window = collections.deque([self.x] * len(self._window))
        self._window_sum = self.x * len(self._window)

    def block_state(self) -> tuple[np.ndarray, int] | None:
        """The loop's state as :func:`interpolate_block` takes it (and the steady count), or None unless the
        jerk filter is off (a one-sample window, as in interpolated position mode) and nothing pushes."""
        if len(self._window) != 1 or self.disturbance:
            return None
        return np.array([self.p, self.v, self.cmd, self.cmd_v, self.a, self._window_sum, self._window[0],
                         self.x, self.xd, self.e, self.ed]), self._steady

    def load_block_state(self, state: np.ndarray, steady: int) -> None:
        """Take back the state :func:`interpolate_block` left (the layout of :meth:`block_state`)."""
        (self.p, self.v, self.cmd, self.cmd_v, self.a, self._window_sum, window, self.x, self.xd, self.e,
         self.ed) = state.tolist()
        self._window[0], self._steady = window, steady

    def _smooth(self, dt: float) -> None:
        """The jerk filter: command = mean of the profile over the window."""
        self._steady = self._steady + 1 if self.p == self._window[-1] else 0
        self._window_sum += self.p - self._window.popleft()
        self._window.append(self.p)
        cmd = self._window_sum / len(self._window)
        if self._steady >= len(self._window):
            cmd = self.p  # drained: no rounding residue of the running sum
        cmd_v = (cmd - self.cmd) / dt
        self.a = (cmd_v - self.cmd_v) / dt
        self.cmd, self.cmd_v = cmd, cmd_v

    def follow(self, dt: float) -> None:
        """One step of the jerk filter and the servo loop, integrated on the tracking error.

        e = cmd - x; e'' = a - 2 w e' - w^2 e: zero error at constant rate, a/w^2 while accelerating.
        """
        self._smooth(dt)
        if self.disturbance:
            self.xd = self.disturbance
            self.x += self.xd * dt
            self.e, self.ed = self.cmd - self.x, self.cmd_v - self.xd
            return
        self.ed += (self.a - 2.0 * self.omega * self.ed - self.omega * self.omega * self.e) * dt
        self.e += self.ed * dt
        self.x, self.xd = self.cmd - self.e, self.cmd_v - self.ed
