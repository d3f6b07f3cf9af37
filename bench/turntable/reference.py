"""The reference attitude: what the table says the unit's true heading, pitch and roll are.

body -> NED = R_install * Rz(outer) * Ry(middle) * Rx(inner) * R_mount, with
R_install = Rz(azimuth offset) * Ry(level pitch) * Rx(level roll) from the station's
``[installation]`` and R_mount from ``[mount]``. The uncertainty is propagated to
first order (GUM): each input's standard uncertainty times a numerically computed
sensitivity, combined in quadrature. See docs/reference.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from bench.station import Station

_STEP = 1e-6  # rad, for the numerical sensitivities


@dataclass(frozen=True)
class BudgetLine:
    name: str
    u: float
    """Standard uncertainty of the input, rad."""
    contribution: np.ndarray
    """|sensitivity| * u on (heading, pitch, roll), rad."""


@dataclass(frozen=True)
class ReferenceAttitude:
    attitude: np.ndarray
    """(heading, pitch, roll), rad; heading in [0, 2 pi)."""
    u: np.ndarray
    """Combined standard uncertainties (k = 1) of (heading, pitch, roll), rad."""
    budget: list[BudgetLine]

    def as_degrees(self) -> dict[str, float]:
        h, p, r = np.degrees(self.attitude)
        uh, up, ur = np.degrees(self.u)
        return {"heading_deg": h, "pitch_deg": p, "roll_deg": r,
                "u_heading_deg": uh, "u_pitch_deg": up, "u_roll_deg": ur}


def body_to_ned(install: np.ndarray, angles: np.ndarray, mount: Rotation) -> Rotation:
    """``install`` = (azimuth offset, level pitch, level roll), ``angles`` = (outer, middle, inner), rad."""
    return Rotation.from_euler("ZYX", install) * Rotation.from_euler("ZYX", angles) * mount


def euler(rotation: Rotation) -> np.ndarray:
    """(heading in [0, 2 pi), pitch, roll) of a body -> NED rotation."""
    heading, pitch, roll = rotation.as_euler("ZYX")
    return np.array([heading % (2.0 * math.pi), pitch, roll])


def reference_attitude(station: Station, angles: np.ndarray) -> ReferenceAttitude:
    inst, mount = station.installation, station.mount
    nominal = Rotation.from_euler("ZYX", mount.nominal)
    x0 = np.concatenate([inst.euler, np.asarray(angles, float),
                         mount.misalignment])
    resolution = [axis.rad_per_count / math.sqrt(12.0) for axis in station.axes]
    u_axes = [math.hypot(inst.u_axis, q) for q in resolution]
    inputs = [("azimuth offset", inst.u_azimuth), ("level pitch", inst.u_level), ("level roll", inst.u_level),
              ("outer angle", u_axes[0]), ("middle angle", u_axes[1]), ("inner angle", u_axes[2]),
              ("mount misalignment x", mount.u_misalignment), ("mount misalignment y", mount.u_misalignment),
              ("mount misalignment z", mount.u_misalignment)]

    def attitude(x: np.ndarray) -> np.ndarray:
        return euler(body_to_ned(x[0:3], x[3:6], Rotation.from_rotvec(x[6:9]) * nominal))

    centre = attitude(x0)
    budget = []
    for k, (name, u) in enumerate(inputs):
        dx = np.zeros(9)
        dx[k] = _STEP
        diff = attitude(x0 + dx) - attitude(x0 - dx)
        diff[0] = math.remainder(diff[0], 2.0 * math.pi)
        budget.append(BudgetLine(name, u, np.abs(diff / (2.0 * _STEP)) * u))
    combined = np.sqrt(sum(line.contribution ** 2 for line in budget))
    return ReferenceAttitude(centre, combined, budget)
