"""The time relation between the table's clock and the unit's, and the unit's latency, from the same
motion seen by both: the unit's own gyros (the simulated sensors, not the estimator's model) against the
table's rates, on a Scorsby-like yaw oscillation."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bench.analysis.timing import TimeRelation, campaign_relation, estimate_time_relation
from bench.physics.earth import Site
from bench.sensors.error_model import TriadErrors
from bench.sim.unit.definition import UnitDefinition
from bench.sim.unit.model import SimulatedUnit
from bench.sim.unit.motion import increments_from_attitudes

AMPLITUDE = math.radians(10.0)
PERIOD_S = 6.0
HEADING = math.radians(90.0)
DT = 0.01


MOTION_START_S = 900.0
"""The table holds still until the unit has aligned (its coarse alignment restarts on motion)."""


def yaw(tau: np.ndarray, start: float = 0.0) -> np.ndarray:
    """True heading at physical time ``tau`` (the table's clock), rad: from ``start`` a harmonic yaw with a
    slow beat, so the signal has no single period a lag could alias onto."""
    tau = np.clip(np.asarray(tau, float) - start, 0.0, None)
    return HEADING + AMPLITUDE * np.sin(2 * math.pi * tau / PERIOD_S) * (1 + 0.3 * np.sin(2 * math.pi * tau / 47.0))


@dataclass(frozen=True)
class OnAnotherClock:
    """The yaw motion as a unit sees it whose clock reads ``t = tau + offset + drift * tau``."""

    offset: float
    drift: float
    start: float = 0.0

    def physical(self, t: np.ndarray) -> np.ndarray:
        return (np.asarray(t, float) - self.offset) / (1.0 + self.drift)

    def body_to_ned(self, times: np.ndarray) -> Rotation:
        return Rotation.from_euler("Z", yaw(self.physical(times), self.start)[:, None])

    def increments(self, site: Site, t0: float, n: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
        return increments_from_attitudes(self.body_to_ned(t0 + dt * np.arange(n + 1)), site, dt)


def table_rates(seconds: float) -> tuple[np.ndarray, np.ndarray]:
    """The table's yaw rate at its SYNC instants (its own clock), rad/s."""
    tau = np.arange(0.0, seconds, DT)
    return tau, np.gradient(yaw(tau), tau)


def unit_run(offset: float, drift: float, seconds: float, start: float = 0.0):  # noqa: ANN201
    motion = OnAnotherClock(offset, drift, start)
    unit = SimulatedUnit(UnitDefinition(serial="CLOCK", gyro=TriadErrors(), accel=TriadErrors()),
                         Site(math.radians(55.0)), motion)
    dthetas, outputs = [], []
    for _ in range(int(seconds)):
        step = unit.step(int(1 / DT))
        dthetas.append(step.raw_dtheta)
        outputs.extend(step.outputs)
    return np.concatenate(dthetas), outputs


def test_the_clock_offset_and_drift_are_recovered_within_a_millisecond():
    offset, drift, seconds = 0.037, 20e-6, 300.0
    dtheta, _ = unit_run(offset, drift, seconds)
    t_unit = DT * (np.arange(len(dtheta)) + 0.5)  # an increment is the rate at the middle of its period
    t_table, rate_table = table_rates(seconds)
    relation = estimate_time_relation(t_table, rate_table, t_unit, dtheta[:, 2] / DT)
    assert relation.offset_s == pytest.approx(offset, abs=1e-3)
    assert relation.drift == pytest.approx(drift, abs=5e-6)
    assert relation.u_offset_s < 1e-3
    worst = np.abs(relation.to_measured(t_table) - (t_table + offset + drift * t_table)).max()
    assert worst < 1e-3


@pytest.mark.parametrize("delay_s", [0.0, 0.05])
def test_a_units_output_latency_is_recovered_within_a_millisecond(delay_s):
    seconds = MOTION_START_S + 300.0
    _, outputs = unit_run(0.0, 0.0, seconds, MOTION_START_S)
    late = [o for o in outputs if o.time > MOTION_START_S + 10.0]
    assert all(o.stage == 3 for o in late)  # operational: the heading is the unit's own
    stamps = np.array([o.time for o in late]) + delay_s  # a unit that stamps its output delay_s late
    headings = np.unwrap(np.array([o.heading for o in late]))
    t_table = np.arange(MOTION_START_S - 5.0, seconds, DT)
    relation = estimate_time_relation(t_table, yaw(t_table, MOTION_START_S), stamps, headings, fit_drift=False)
    assert relation.offset_s == pytest.approx(delay_s, abs=1e-3)


def test_a_campaigns_records_give_the_clock_drift_their_own_fits_cannot():
    """Four records of two minutes, ten minutes apart: each fit with the drift fixed gives the offset at its
    epoch; the campaign's line through them recovers offset and drift, its uncertainty covering the truth."""
    offset, drift, seconds = 0.037, 20e-6, 1920.0
    dtheta, _ = unit_run(offset, drift, seconds)
    t_unit, gyro = DT * (np.arange(len(dtheta)) + 0.5), dtheta[:, 2] / DT
    t_table, rate_table = table_rates(seconds)
    records = []
    for start in (0.0, 600.0, 1200.0, 1800.0):
        table = (t_table >= start) & (t_table < start + 120.0)
        unit = (t_unit >= start) & (t_unit < start + 120.0)
        records.append(estimate_time_relation(t_table[table], rate_table[table], t_unit[unit], gyro[unit],
                                              fit_drift=False))
    # one record alone: the drift within it (20 ppm x 60 s = 1.2 ms) is absorbed into its offset at its epoch
    assert all(abs(r.offset_s - (offset + drift * r.epoch_s)) < 1e-4 for r in records)
    relation = campaign_relation(records)
    assert relation.drift == pytest.approx(drift, abs=2.0 * relation.u_drift)
    assert relation.u_drift < 2e-6
    assert relation.to_measured(np.array([0.0]))[0] == pytest.approx(offset, abs=1e-3)
    worst = np.abs(relation.to_measured(t_table) - (t_table + offset + drift * t_table)).max()
    assert worst < 1e-3


def test_a_campaign_drift_needs_two_drift_free_records():
    one = TimeRelation(0.01, 0.0, 1e-4, 0.0, 100.0, 0.0)
    with pytest.raises(ValueError, match="two records or more"):
        campaign_relation([one])
    with pytest.raises(ValueError, match="distinct instants"):
        campaign_relation([one, one])
