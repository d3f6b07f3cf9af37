"""The unit tumbling through every attitude against the moving reference: its errors mapped over pitch and roll.

Euler angles are singular at pitch ±90 deg, so the errors are taken from the error rotation vector e
(unit = exp(e) x reference, NED): the heading error is its down component (defined at every attitude),
the pitch and roll errors its components about the reference's body y and x axes. The map bins the
outputs by the reference's pitch and roll and keeps the largest |error| of each bin; the maxima say
where they occur.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bench.analysis.dynamic_capture import Capture
from bench.analysis.dynamic_clock import clock_relation
from bench.analysis.dynamic_lever_arm import peak_horizontal_acceleration
from bench.analysis.reference_motion import moving_reference
from bench.analysis.timing import TimeRelation
from bench.station import Station

PITCH_EDGES = np.linspace(-90.0, 90.0, 13)
"""15-deg pitch bins."""
ROLL_EDGES = np.linspace(-180.0, 180.0, 13)
"""30-deg roll bins."""
NAMES = ("heading", "pitch", "roll")


@dataclass(frozen=True)
class MapResult:
    relation: TimeRelation
    maxima: dict
    """name -> {"error_deg": signed error of largest magnitude, "pitch_deg", "roll_deg": where}."""
    maps: dict
    """name -> 12 x 12 lists of max |error| per (pitch, roll) bin, None where no output fell."""
    coverage: float
    """Fraction of the (pitch, roll) bins the tumble visited."""
    u_reference_max_deg: float
    error_before_deg: float
    """Mean heading error at rest before the tumble (the unit's static error there)."""
    horizontal_accel_m_s2: float
    """Peak horizontal acceleration the tumble imposed through the mount's lever arm."""

    def to_dict(self) -> dict:
        return {"clock_offset_s": self.relation.offset_s, "u_clock_offset_s": self.relation.u_offset_s,
                "maxima": self.maxima, "maps": self.maps, "coverage": self.coverage,
                "pitch_edges_deg": PITCH_EDGES.tolist(), "roll_edges_deg": ROLL_EDGES.tolist(),
                "u_reference_max_deg": self.u_reference_max_deg, "error_before_deg": self.error_before_deg,
                "horizontal_accel_m_s2": self.horizontal_accel_m_s2}


def analyse_tumbling(station: Station, data: Capture, rest_s: float) -> MapResult:
    """``rest_s``: seconds the trajectory rests before its motion (the clock relation's rest)."""
    run = data.run
    relation = clock_relation(station, data, rest_s)
    back = relation.to_reference(data.attitude_times)
    start, end = run.start_time + rest_s, run.start_time + run.trajectory.duration
    inside = (back >= max(start, run.times[0])) & (back <= min(end, run.times[-1]))
    at_rest = (back >= max(run.start_time + 1.0, run.times[0])) & (back < start)
    if inside.sum() < 10 or not at_rest.any():
        raise ValueError("the record holds too few outputs at rest before the tumble or during it")
    rest = moving_reference(station, *run.track, data.attitude_times[at_rest], relation, run.track_sag)
    before = float(np.degrees(rest.errors(data.quaternions[at_rest])[1][:, 2].mean()))
    reference = moving_reference(station, *run.track, data.attitude_times[inside], relation, run.track_sag)
    _, rotvec = reference.errors(data.quaternions[inside])
    body = reference.rotation.inv().apply(rotvec)
    errors = np.degrees(np.column_stack([rotvec[:, 2], body[:, 1], body[:, 0]]))
    pitch, roll = np.degrees(reference.attitude[:, 1]), np.degrees(reference.attitude[:, 2])
    p_bin = np.clip(np.digitize(pitch, PITCH_EDGES) - 1, 0, len(PITCH_EDGES) - 2)
    r_bin = np.clip(np.digitize(roll, ROLL_EDGES) - 1, 0, len(ROLL_EDGES) - 2)
    maps, maxima = {}, {}
    for k, name in enumerate(NAMES):
        grid = np.full((len(PITCH_EDGES) - 1, len(ROLL_EDGES) - 1), np.nan)
        np.fmax.at(grid, (p_bin, r_bin), np.abs(errors[:, k]))
        maps[name] = [[None if np.isnan(v) else round(float(v), 5) for v in row] for row in grid]
        worst = int(np.argmax(np.abs(errors[:, k])))
        maxima[name] = {"error_deg": float(errors[worst, k]), "pitch_deg": float(pitch[worst]),
                        "roll_deg": float(roll[worst])}
    visited = np.isfinite(np.array([[np.nan if v is None else v for v in row] for row in maps["heading"]], float))
    return MapResult(relation, maxima, maps, float(visited.mean()), float(np.degrees(reference.u[:, 0].max())),
                     before, peak_horizontal_acceleration(station, *run.track))
