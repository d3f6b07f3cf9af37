"""The reference attitude in motion: at each unit output time, from the table's samples and the clock relation.

A unit output stamped ``t`` on the unit's clock describes the table at ``t_table = relation.to_reference(t)``
(:mod:`bench.analysis.timing`); the axis angles there are interpolated between the table's SYNC samples
(linear: at 10 ms the chord error of a 10 deg, 6 s oscillation is 0.5 arcsec), and the attitude follows as
at rest (:mod:`bench.turntable.reference`). Its standard uncertainty is the static one (installation,
mount, encoder resolution) combined with the timing term: the attitude's rate times the standard
uncertainty of ``t_table`` (offset and drift of the relation), which dominates in a fast turn
(20 deg/s x 1 ms = 0.02 deg).

Errors against the reference are given two ways: the Euler-angle differences (heading, pitch, roll, as
the standards state them) and the error rotation vector in NED, whose down component is the heading
error that stays defined through pitch ±90 deg (tumbling).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from bench.analysis.timing import TimeRelation
from bench.station import Station
from bench.turntable.reference import reference_uncertainty


@dataclass(frozen=True)
class MovingReference:
    """The reference at the unit's output times (rad, rad/s, s)."""

    times: np.ndarray
    """(N,) the unit's output times, its own clock."""
    table_times: np.ndarray
    """(N,) the same instants on the table's clock."""
    angles: np.ndarray
    """(N, 3) the table's (outer, middle, inner) at those instants, multi-turn."""
    rotation: Rotation
    """N body -> NED rotations."""
    attitude: np.ndarray
    """(N, 3) heading [0, 2 pi), pitch, roll."""
    rates: np.ndarray
    """(N, 3) d/dt of (heading, pitch, roll)."""
    u_static: np.ndarray
    """(N, 3) standard uncertainty from the installation, mount and encoders."""
    u_timing: np.ndarray
    """(N, 3) |rate| x u(t_table)."""
    u_track: np.ndarray
    """(N, 3) the track's interpolation between set-points: the chords' sag as a bound (rectangular), on each of
    heading, pitch and roll (the axes' sags combined: conservative away from pitch ±90 deg)."""

    @property
    def u(self) -> np.ndarray:
        return np.sqrt(self.u_static ** 2 + self.u_timing ** 2 + self.u_track ** 2)

    def errors(self, quaternions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The unit's attitude error at each output: (N, 3) Euler differences (heading wrapped to
        (-pi, pi]) and (N, 3) error rotation vectors in NED (unit = exp(e) * reference). ``quaternions``:
        (N, 4) body -> NED, scalar first (the unit's output)."""
        q = np.asarray(quaternions, dtype=float)
        unit = Rotation.from_quat(q[:, [1, 2, 3, 0]])
        heading, pitch, roll = unit.as_euler("ZYX").T
        euler = np.column_stack([np.remainder(heading - self.attitude[:, 0] + math.pi, 2.0 * math.pi) - math.pi,
                                 pitch - self.attitude[:, 1], roll - self.attitude[:, 2]])
        return euler, (unit * self.rotation.inv()).as_rotvec()


def moving_reference(station: Station, table_times: np.ndarray, table_angles: np.ndarray, unit_times: np.ndarray,
                     relation: TimeRelation, sag: np.ndarray | None = None) -> MovingReference:
    """The reference at ``unit_times`` from the table's samples (``table_angles`` (M, 3) rad, multi-turn, at
    ``table_times`` on the table's clock) through ``relation`` (unit clock = measured); ``sag`` (M, 3) rad the
    bound of the angles' interpolation error there (a trajectory's ``TrajectoryRun.track_sag``; none for
    samples taken every integration step). Outputs outside the table's record are refused (no extrapolation)."""
    unit_times = np.asarray(unit_times, dtype=float)
    back = relation.to_reference(unit_times)
    if back.min() < table_times[0] - 1e-9 or back.max() > table_times[-1] + 1e-9:
        raise ValueError(f"unit outputs at table times [{back.min():.3f}, {back.max():.3f}] s outside the table's "
                         f"record [{table_times[0]:.3f}, {table_times[-1]:.3f}] s")
    angles = np.column_stack([np.interp(back, table_times, table_angles[:, k]) for k in range(3)])
    inst, mount = station.installation, station.mount
    mount_rotation = Rotation.from_rotvec(mount.misalignment) * Rotation.from_euler("ZYX", mount.nominal)
    rotation = Rotation.from_euler("ZYX", inst.euler) * Rotation.from_euler("ZYX", angles) * mount_rotation
    heading, pitch, roll = rotation.as_euler("ZYX").T
    attitude = np.column_stack([np.remainder(heading, 2.0 * math.pi), pitch, roll])
    unwrapped = np.column_stack([np.unwrap(heading), pitch, np.unwrap(roll)])
    rates = np.column_stack([np.gradient(unwrapped[:, k], back) for k in range(3)]) if len(back) > 1 \
        else np.zeros((len(back), 3))
    u_static = _static_on_stride(station, angles)
    u_t = np.sqrt(relation.u_offset_s ** 2 + ((back - relation.epoch_s) * relation.u_drift) ** 2)
    bound = np.zeros(len(back)) if sag is None else \
        np.linalg.norm(np.column_stack([np.interp(back, table_times, sag[:, k]) for k in range(3)]), axis=1)
    return MovingReference(unit_times, back, angles, rotation, attitude, rates, u_static,
                           np.abs(rates) * u_t[:, None], np.repeat(bound[:, None] / math.sqrt(3.0), 3, axis=1))


def _static_on_stride(station: Station, angles: np.ndarray, points: int = 200) -> np.ndarray:
    """The static uncertainty computed at ``points`` outputs (at every one of fewer) and held to the next (it
    varies slowly with the attitude: the sensitivities of the installation and mount terms)."""
    points = min(points, len(angles))
    index = np.linspace(0, len(angles) - 1, points).round().astype(int)
    computed = reference_uncertainty(station, angles[index])
    nearest = np.searchsorted(index, np.arange(len(angles)), side="right") - 1
    return computed[np.clip(nearest, 0, points - 1)]
