"""What one calibration window observed: the table's geometry and the unit's mean outputs.

A static window is the unit at rest in one table position. A rate window is one continuous axis
(outer or inner) turning at a constant rate for a whole number of revolutions with the others
fixed: over whole revolutions the Earth rate and gravity average to their components along the
turning axis, so the window's mean needs no time alignment between the table and the unit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from bench.sgunit.raw_window import RawWindow

RATE_AXES = ("outer", "inner")
"""The table's continuous axes: a rate window turns one of them whole revolutions (the middle's travel is limited)."""
DOWN = np.array([0.0, 0.0, 1.0])
FORWARD = np.array([1.0, 0.0, 0.0])


@dataclass(frozen=True)
class Window:
    outer: float
    middle: float
    inner: float
    """Table angles, rad (the turning axis's own angle is irrelevant in a rate window)."""
    rate: float
    """Rate of the turning axis, rad/s (0 for a static window)."""
    duration: float
    """Unit seconds the means cover."""
    mean_rate: np.ndarray
    """Mean gyro output, rad/s (body)."""
    mean_force: np.ndarray
    """Mean accelerometer output, m/s^2 (body)."""
    sigma_rate: np.ndarray
    """Standard uncertainty of each mean_rate component, rad/s (from the window's own noise)."""
    sigma_force: np.ndarray
    rate_axis: str = "outer"
    """The table axis that turns in a rate window: "outer" or "inner"."""

    def __post_init__(self) -> None:
        if self.rate_axis not in RATE_AXES:
            raise ValueError(f"rate_axis must be one of {', '.join(RATE_AXES)} (got {self.rate_axis!r})")

    @property
    def is_rate(self) -> bool:
        return self.rate != 0.0

    @classmethod
    def from_raw(cls, raw: RawWindow, angles: np.ndarray, rate: float = 0.0, rate_axis: str = "outer") -> Window:
        """The window's means and their noise-implied uncertainties.

        The noise of a period is estimated from second differences, which a slow signal barely
        touches: a drifting bias not at all, the Earth rate turning with the table at w by (w dt)^2
        of its size (first differences would leave w dt, at 30 deg/s and 10 Hz more than the noise).
        For white noise var(second difference) = 6 sigma^2, and the mean of n periods of equal
        length has sigma / sqrt(n).
        """
        n = raw.samples
        if n < 4:
            raise ValueError(f"a calibration window needs at least 4 raw periods (got {n})")

        def sigma_of_mean(signal: np.ndarray) -> np.ndarray:
            return np.std(np.diff(signal, n=2, axis=0), axis=0, ddof=1) / np.sqrt(6.0) / np.sqrt(n)
        return cls(float(angles[0]), float(angles[1]), float(angles[2]), rate, raw.duration_s,
                   raw.mean_rate(), raw.mean_specific_force(), sigma_of_mean(raw.rates()),
                   sigma_of_mean(raw.specific_forces()), rate_axis)

    def platform(self, mount: Rotation) -> Rotation:
        """Unit body -> table base at a static window's angles."""
        return Rotation.from_euler("ZYX", [self.outer, self.middle, self.inner]) * mount

    def turning_axis(self, base: Rotation, mount: Rotation) -> tuple[np.ndarray, np.ndarray]:
        """A rate window's turning axis as unit vectors in body and in NED (+rate turns about it).

        The outer axis is the base's z (down: +rate turns the heading clockwise); the inner axis is
        the platform's x (+rate turns the roll right side down), carried by the outer and middle angles.
        """
        if self.rate_axis == "outer":
            body = (Rotation.from_euler("ZYX", [0.0, self.middle, self.inner]) * mount).inv().apply(DOWN)
            return body, base.apply(DOWN)
        body = mount.inv().apply(FORWARD)
        return body, (base * Rotation.from_euler("ZYX", [self.outer, self.middle, 0.0])).apply(FORWARD)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready record of the window (degrees for the angles, SI otherwise)."""
        return {"outer_deg": float(np.degrees(self.outer)), "middle_deg": float(np.degrees(self.middle)),
                "inner_deg": float(np.degrees(self.inner)), "rate_deg_s": float(np.degrees(self.rate)),
                "duration_s": self.duration, "mean_rate_rad_s": self.mean_rate.tolist(),
                "mean_force_m_s2": self.mean_force.tolist(), "sigma_rate_rad_s": self.sigma_rate.tolist(),
                "sigma_force_m_s2": self.sigma_force.tolist(), "rate_axis": self.rate_axis}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Window:
        return cls(*(float(np.radians(data[k])) for k in ("outer_deg", "middle_deg", "inner_deg", "rate_deg_s")),
                   float(data["duration_s"]), *(np.asarray(data[k], float) for k in (
                       "mean_rate_rad_s", "mean_force_m_s2", "sigma_rate_rad_s", "sigma_force_m_s2")),
                   str(data["rate_axis"]))
