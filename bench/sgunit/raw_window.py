"""Windows of the unit's raw sensor data (corrected increments), as arrays for the estimators.

The unit sums its increments over each output period, so nothing is lost at a low raw rate: a
window's mean rate is the exact integral over the window divided by its length.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bench.sgunit.messages import RawData


@dataclass(frozen=True)
class RawWindow:
    """Consecutive raw-data periods in unit time (SI: rad, m/s, s)."""

    time_s: np.ndarray
    """End of each period."""
    period_s: np.ndarray
    delta_angle: np.ndarray
    """(n, 3) angle increments, body axes."""
    delta_velocity: np.ndarray
    """(n, 3) velocity increments, body axes."""
    temperature_c: np.ndarray

    @classmethod
    def from_messages(cls, messages: list[RawData]) -> RawWindow:
        if not messages:
            raise ValueError("no raw data in the window")
        return cls(np.array([m.time_s for m in messages]), np.array([m.period_us * 1e-6 for m in messages]),
                   np.array([m.delta_angle_rad for m in messages]), np.array([m.delta_velocity_mps for m in messages]),
                   np.array([m.temperature_c for m in messages]))

    @property
    def duration_s(self) -> float:
        return float(self.period_s.sum())

    @property
    def samples(self) -> int:
        return len(self.time_s)

    def mean_rate(self) -> np.ndarray:
        """Mean angular rate over the window, rad/s (body)."""
        return self.delta_angle.sum(axis=0) / self.duration_s

    def mean_specific_force(self) -> np.ndarray:
        """Mean specific force over the window, m/s^2 (body)."""
        return self.delta_velocity.sum(axis=0) / self.duration_s

    def rates(self) -> np.ndarray:
        """(n, 3) angular rate of each period, rad/s."""
        return self.delta_angle / self.period_s[:, None]

    def specific_forces(self) -> np.ndarray:
        """(n, 3) specific force of each period, m/s^2."""
        return self.delta_velocity / self.period_s[:, None]

    def to_arrays(self) -> dict[str, np.ndarray]:
        """For ``numpy.savez``: a raw window kept in the record beside the serial bytes it came from."""
        return {"time_s": self.time_s, "period_s": self.period_s, "delta_angle": self.delta_angle,
                "delta_velocity": self.delta_velocity, "temperature_c": self.temperature_c}

    @classmethod
    def from_arrays(cls, arrays) -> RawWindow:  # noqa: ANN001 - a mapping of arrays (NpzFile or dict)
        return cls(*(np.asarray(arrays[key]) for key in ("time_s", "period_s", "delta_angle", "delta_velocity",
                                                         "temperature_c")))
