"""The unit's output while the table runs a trajectory: what every dynamic procedure measures on.

The unit's attitude and raw outputs are subscribed to before the trajectory starts and kept until
``after_s`` of unit time past its end (data time: the unit's own clock), so the record holds the rest
before, the motion and the settling after. The table's samples come with the run (every SYNC).
"""

from __future__ import annotations

import numpy as np

from bench.analysis.dynamic_capture import Capture
from bench.campaign.session import ATTITUDE_RATE_HZ
from bench.errors import ProcedureError
from bench.sgunit.messages import Attitude, RawData
from bench.turntable.interpolation import run_trajectory
from bench.turntable.trajectory import Trajectory, check_trajectory

POLL_S = 30.0
"""Wall seconds to wait for the unit's next message before the capture fails."""


def capture(session, trajectory: Trajectory, before_s: float, after_s: float, raw_rate_hz: int = 10,
            attitude_rate_hz: int = 10) -> Capture:
    """Run ``trajectory`` on the session's table with the unit's outputs recorded ``before_s`` before it
    (unit time) and ``after_s`` after it."""
    unit = session.unit
    unit.set_output(attitude_rate_hz=attitude_rate_hz, raw_rate_hz=raw_rate_hz)
    attitude: list[Attitude] = []
    raw: list[RawData] = []
    try:
        with unit.subscribe([Attitude, RawData]) as subscription:
            session.wait(before_s)
            run = run_trajectory(session.table, trajectory)
            session.guard()
            end = session.now() + after_s
            while True:
                message = subscription.get(timeout=POLL_S)
                (attitude if isinstance(message, Attitude) else raw).append(message)
                if message.time_s > end:
                    break
            if subscription.dropped:
                raise ProcedureError(f"{subscription.dropped} unit messages were lost during the trajectory")
    finally:
        unit.set_output(attitude_rate_hz=ATTITUDE_RATE_HZ, raw_rate_hz=0)
    session.guard()
    if len(attitude) < 4 or len(raw) < 4:
        raise ProcedureError("the unit sent too little output during the trajectory to measure on")
    return Capture(run, np.array([m.time_s for m in attitude]),
                   np.unwrap(np.radians([m.heading_deg for m in attitude])),
                   np.array([m.quaternion for m in attitude], dtype=float), np.array([m.stage for m in attitude]),
                   np.array([m.time_s - 0.5e-6 * m.period_us for m in raw]),
                   np.array([np.asarray(m.delta_angle_rad, dtype=float) / (m.period_us * 1e-6) for m in raw]))


def precheck(session, *trajectories: Trajectory) -> None:
    """Every trajectory a campaign will run, checked against the soft limits from where the table stands now,
    before the unit is aligned (a refused one then costs no alignment; each is checked again at its start)."""
    table = session.table
    starts = [axis.position * axis.config.rad_per_count for axis in table.axes.values()]
    for trajectory in trajectories:
        check_trajectory(session.station.axes, starts, trajectory, session.station.turntable.interpolation_period)
