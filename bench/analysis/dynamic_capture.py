"""The unit's output while the table ran a trajectory: what every dynamic procedure measures on.

:func:`bench.campaign.capture.capture` takes it on the station; the estimators here read it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bench.turntable.interpolation import TrajectoryRun


@dataclass(frozen=True)
class Capture:
    """The table's run and the unit's outputs around it."""

    run: TrajectoryRun
    attitude_times: np.ndarray
    """(N,) unit time, s."""
    headings: np.ndarray
    """(N,) the unit's heading, rad, unwrapped."""
    quaternions: np.ndarray
    """(N, 4) body -> NED, scalar first."""
    stages: np.ndarray
    raw_times: np.ndarray
    """(M,) unit time of each raw period's middle, s."""
    gyro_rates: np.ndarray
    """(M, 3) mean body rate over each raw period, rad/s."""
