"""The observation model of a calibration: what each window's mean outputs should be, given the errors.

Errors are those of the unit's output as it stands (its stored coefficients applied), in the
convention ``measured = (I + K) true + b (+ G f for gyros)``, K = S + M holding the scale-factor
errors on its diagonal and the misalignments off it, plus the table's installation errors
relative to what the station file states. The Earth rate at the site and the local gravity, seen
through the table's attitude, are in the model: leaving the Earth rate out would turn U cos(phi)
into fictitious biases and U sin(phi) into a fictitious g-sensitivity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from bench.analysis.calibration.windows import Window
from bench.physics.earth import Site, earth_rate_ned, specific_force_ned

GROUPS: dict[str, int] = {
    "gyro.bias": 3, "gyro.gain": 9, "gyro.g_sensitivity": 9,
    "accel.bias": 3, "accel.gain": 9,
    "table.azimuth_offset": 1, "table.level_pitch": 1, "table.level_roll": 1,
}
"""Parameter groups in the order of the parameter vector (matrices row-major), SI units."""

SLICES: dict[str, slice] = {}
_start = 0
for _name, _size in GROUPS.items():
    SLICES[_name] = slice(_start, _start + _size)
    _start += _size
SIZE = _start

TABLE_GROUPS = ("table.azimuth_offset", "table.level_pitch", "table.level_roll")
"""The installation's three angles, in the order of its ZYX Euler angles."""

NAMES: list[str] = [name if GROUPS[name] == 1 else f"{name}[{i}]" for name in GROUPS for i in range(GROUPS[name])]
"""One name per parameter, e.g. ``gyro.gain[5]`` (row 1, column 2)."""


@dataclass(frozen=True)
class Geometry:
    """What the bench knows of the station: its site, installation and mount as the station file states."""

    site: Site
    installation: np.ndarray
    """(azimuth offset, level pitch, level roll), rad: ZYX Euler angles of the table base in NED."""
    mount: Rotation
    """Unit body -> table platform (inner axis)."""


def split(theta: np.ndarray) -> dict[str, np.ndarray]:
    """The parameter vector by group; matrices as 3x3."""
    parts = {name: theta[s] for name, s in SLICES.items()}
    for name in ("gyro.gain", "gyro.g_sensitivity", "accel.gain"):
        parts[name] = parts[name].reshape(3, 3)
    return parts


def installation(theta: np.ndarray, geometry: Geometry) -> Rotation:
    """Table base -> NED: the station file's installation plus the estimated correction."""
    correction = np.array([theta[SLICES[group]][0] for group in TABLE_GROUPS])
    return Rotation.from_euler("ZYX", geometry.installation + correction)


def true_inputs(window: Window, base: Rotation, geometry: Geometry) -> tuple[np.ndarray, np.ndarray]:
    """(angular rate, specific force) the unit's body truly senses on average over the window."""
    omega_n, force_n = earth_rate_ned(geometry.site.latitude), specific_force_ned(geometry.site.gravity)
    if not window.is_rate:
        to_body = (base * window.platform(geometry.mount)).inv()
        return to_body.apply(omega_n), to_body.apply(force_n)
    axis_body, axis_ned = window.turning_axis(base, geometry.mount)
    return (window.rate + axis_ned @ omega_n) * axis_body, (axis_ned @ force_n) * axis_body


def _inputs(theta: np.ndarray, windows: list[Window], geometry: Geometry) -> tuple[np.ndarray, np.ndarray]:
    base = installation(theta, geometry)
    pairs = [true_inputs(window, base, geometry) for window in windows]
    return np.array([omega for omega, _ in pairs]), np.array([force for _, force in pairs])


def predict(theta: np.ndarray, windows: list[Window], geometry: Geometry) -> tuple[np.ndarray, np.ndarray]:
    """(n, 3) predicted mean gyro outputs and (n, 3) mean accelerometer outputs."""
    p = split(theta)
    omega, force = _inputs(theta, windows, geometry)
    rates = omega + omega @ p["gyro.gain"].T + p["gyro.bias"] + force @ p["gyro.g_sensitivity"].T
    forces = force + force @ p["accel.gain"].T + p["accel.bias"]
    return rates, forces


_ANGLE_STEP = 1e-7
"""rad: central differences in the table's angles (the only non-linear parameters)."""


def jacobian(theta: np.ndarray, windows: list[Window], geometry: Geometry) -> np.ndarray:
    """d(prediction)/d(theta), (6 n, SIZE), rows ordered as ``hstack(predict(...)).ravel()``.

    Analytic in the sensor errors (the model is linear in them), central differences in the
    table's three small angles.
    """
    n = len(windows)
    omega, force = _inputs(theta, windows, geometry)
    rows = np.zeros((n, 6, SIZE))
    eye = np.eye(3)
    rows[:, :3, SLICES["gyro.bias"]] = eye
    rows[:, 3:, SLICES["accel.bias"]] = eye
    for i in range(3):  # row i of a matrix parameter multiplies the input vector
        rows[:, i, SLICES["gyro.gain"].start + 3 * i:SLICES["gyro.gain"].start + 3 * i + 3] = omega
        rows[:, i, SLICES["gyro.g_sensitivity"].start + 3 * i:SLICES["gyro.g_sensitivity"].start + 3 * i + 3] = force
        rows[:, 3 + i, SLICES["accel.gain"].start + 3 * i:SLICES["accel.gain"].start + 3 * i + 3] = force
    for group in TABLE_GROUPS:
        k = SLICES[group].start
        plus, minus = theta.copy(), theta.copy()
        plus[k] += _ANGLE_STEP
        minus[k] -= _ANGLE_STEP
        (r1, f1), (r0, f0) = predict(plus, windows, geometry), predict(minus, windows, geometry)
        rows[:, :3, k] = (r1 - r0) / (2 * _ANGLE_STEP)
        rows[:, 3:, k] = (f1 - f0) / (2 * _ANGLE_STEP)
    return rows.reshape(6 * n, SIZE)
