"""The reference heading's error as components with their geometry: each input of the table's reference
attitude with its signed sensitivity at each position.

The azimuth offset adds to every position's reference heading alike, but a level error enters a tilted
position's heading through its tilt, with a sign that follows the tilt (at middle ±60° the level-roll term
changes sign): the errors of two positions are correlated as their sensitivities say, neither fully nor
not at all. The installation and the mount are one rotation for the whole campaign (common to every position);
a table angle's error (encoder accuracy and resolution) is that angle's own, independent between positions.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from bench.metrology.components import Component
from bench.station import Station
from bench.turntable.reference import body_to_ned, euler

_STEP = 1e-6  # rad, central differences


def heading_components(station: Station, angles_deg: list[tuple[float, float, float]]) -> list[Component]:
    """The reference heading's error components at the table ``angles_deg`` (outer, middle, inner); inputs with
    no uncertainty are left out."""
    inst, mount = station.installation, station.mount
    angles = np.radians(np.asarray(angles_deg, dtype=float).reshape(-1, 3))
    nominal = Rotation.from_euler("ZYX", mount.nominal)
    install, misalignment = np.asarray(inst.euler, float), np.asarray(mount.misalignment, float)

    def heading(d_install: np.ndarray, d_angles: np.ndarray, d_mount: np.ndarray) -> np.ndarray:
        rotation = body_to_ned(install + d_install, angles + d_angles, Rotation.from_rotvec(misalignment + d_mount)
                               * nominal)
        return euler(rotation)[:, 0]

    def sensitivity(group: int, j: int) -> np.ndarray:
        delta = [np.zeros(3), np.zeros(3), np.zeros(3)]
        delta[group][j] = _STEP
        plus = heading(*delta)
        delta[group][j] = -_STEP
        return (np.remainder(plus - heading(*delta) + math.pi, 2 * math.pi) - math.pi) / (2 * _STEP)

    resolution = [axis.rad_per_count / math.sqrt(12.0) for axis in station.axes]
    inputs = [("azimuth offset (table zero from north)", 0, 0, inst.u_azimuth, True),
              ("level pitch of the table", 0, 1, inst.u_level, True),
              ("level roll of the table", 0, 2, inst.u_level, True),
              ("outer angle (encoder accuracy and step)", 1, 0, math.hypot(inst.u_axis, resolution[0]), False),
              ("middle angle (encoder accuracy and step)", 1, 1, math.hypot(inst.u_axis, resolution[1]), False),
              ("inner angle (encoder accuracy and step)", 1, 2, math.hypot(inst.u_axis, resolution[2]), False),
              *((f"mount misalignment {axis}", 2, j, mount.u_misalignment, True) for j, axis in enumerate("xyz"))]
    return [Component(name, math.degrees(u), sensitivity(group, j), common)
            for name, group, j, u, common in inputs if u > 0.0]
