"""What the unit's computer outputs each update: attitude, stage, latitude, status."""

from __future__ import annotations

import enum
from dataclasses import dataclass

from bench.physics.attitude import Quaternion


class AlignmentStage(enum.IntEnum):
    COARSE_ALIGNMENT = 1
    FINE_ALIGNMENT = 2
    OPERATIONAL = 3


class Status(enum.IntFlag):
    NONE = 0
    ATTITUDE_VALID = 1
    """Stage 1 has produced an attitude; before that the angles are zeros."""
    ALIGNED = 2
    """Alignment finished: the operational mode runs."""
    GIMBAL_LOCK = 4
    """|pitch| > 89.94 deg: heading and roll are not separable (roll reported as 0)."""
    MOTION_DETECTED = 8
    """The base moved during stage 1, which then restarted."""


@dataclass(frozen=True, init=False)
class Output:
    """One update of the unit (angles in rad).

    Frozen, with an ``__init__`` that fills the instance's dict in one call: the generated one's nine
    ``object.__setattr__`` calls were a tenth of the simulated unit's time (ten outputs a unit second).
    """

    time: float
    """Unit time at the end of the update, s since power-on."""
    heading: float
    pitch: float
    roll: float
    attitude: Quaternion
    """q_nb, body to NED."""
    latitude: float
    stage: AlignmentStage
    status: Status
    frame_azimuth: float
    """Psi_K: azimuth of the modelled horizon frame from north, clockwise, rad."""

    def __init__(self, time: float, heading: float, pitch: float, roll: float, attitude: Quaternion,
                 latitude: float, stage: AlignmentStage, status: Status, frame_azimuth: float) -> None:
        self.__dict__.update(time=time, heading=heading, pitch=pitch, roll=roll, attitude=attitude,
                             latitude=latitude, stage=stage, status=status, frame_azimuth=frame_azimuth)
