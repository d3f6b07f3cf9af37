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
    """(heading in [0, 2 pi), pitch, roll) of a body -> NED rotation ((N, 3) for a stack of N)."""
    angles = rotation.as_euler("ZYX")
    angles[..., 0] %= 2.0 * math.pi
    return angles


def reference_attitude(station: Station, angles: np.ndarray) -> ReferenceAttitude:
    centre, budget = _budget(station, np.asarray(angles, float)[None, :])
    return ReferenceAttitude(centre[0], np.sqrt(sum(line.contribution[0] ** 2 for line in budget)),
                             [BudgetLine(line.name, line.u, line.contribution[0]) for line in budget])


def reference_uncertainty(station: Station, angles: np.ndarray) -> np.ndarray:
    """(N, 3) combined standard uncertainties at (N, 3) table ``angles``: :func:`reference_attitude`'s ``u``
    at each, in one pass over the stack (a trajectory's record holds thousands)."""
    _, budget = _budget(station, np.asarray(angles, float).reshape(-1, 3))
    return np.sqrt(sum(line.contribution ** 2 for line in budget))


def _budget(station: Station, angles: np.ndarray) -> tuple[np.ndarray, list[BudgetLine]]:
    """The attitude and budget at each of (N, 3) ``angles``: (N, 3) and lines whose contributions are (N, 3)."""
    inst, mount = station.installation, station.mount
    nominal = Rotation.from_euler("ZYX", mount.nominal)
    resolution = [axis.rad_per_count / math.sqrt(12.0) for axis in station.axes]
    u_axes = [math.hypot(inst.u_axis, q) for q in resolution]
    inputs = [("azimuth offset", inst.u_azimuth), ("level pitch", inst.u_level), ("level roll", inst.u_level),
              ("outer angle", u_axes[0]), ("middle angle", u_axes[1]), ("inner angle", u_axes[2]),
              ("mount misalignment x", mount.u_misalignment), ("mount misalignment y", mount.u_misalignment),
              ("mount misalignment z", mount.u_misalignment)]
    # each factor of body_to_ned at its centre and with each of its three inputs perturbed (_perturbed's order);
    # installation and mount are one rotation each, the table angles a stack of N
    installs = [Rotation.from_euler("ZYX", x) for x in _perturbed(np.asarray(inst.euler, float))]
    tables = Rotation.from_euler("ZYX", np.concatenate(_perturbed(angles)))
    tables = [tables[v * len(angles):(v + 1) * len(angles)] for v in range(7)]
    mounts = [Rotation.from_rotvec(x) * nominal for x in _perturbed(np.asarray(mount.misalignment, float))]
    centre = installs[0] * tables[0]

    def attitude(factor: int, variant: int) -> np.ndarray:
        if factor == 0:
            return euler(installs[variant] * tables[0] * mounts[0])
        if factor == 1:
            return euler(installs[0] * tables[variant] * mounts[0])
        return euler(centre * mounts[variant])

    budget = []
    for k, (name, u) in enumerate(inputs):
        factor, j = divmod(k, 3)
        diff = attitude(factor, 1 + 2 * j) - attitude(factor, 2 + 2 * j)
        diff[:, 0] = _remainder(diff[:, 0])
        budget.append(BudgetLine(name, u, np.abs(diff / (2.0 * _STEP)) * u))
    return euler(centre * mounts[0]), budget


def _perturbed(x: np.ndarray) -> list[np.ndarray]:
    """``x`` (3 inputs, the last axis) as it is, then with each input +_STEP and -_STEP in turn: 7 arrays."""
    variants = [x]
    for j in range(3):
        for step in (_STEP, -_STEP):
            dx = np.zeros(3)
            dx[j] = step
            variants.append(x + dx)
    return variants


def _remainder(heading_difference: np.ndarray) -> np.ndarray:
    """``math.remainder(d, 2 pi)`` of heading differences (|d| < 2 pi): d itself within +-pi, else d -+ 2 pi,
    which is exact there (Sterbenz), as the IEEE remainder is."""
    full = 2.0 * math.pi
    return np.where(np.abs(heading_difference) > math.pi, heading_difference - np.copysign(full, heading_difference),
                    heading_difference)
