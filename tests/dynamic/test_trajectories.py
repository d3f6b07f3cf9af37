"""Trajectories on the table: limits over the whole trajectory before any frame, and motion in mode 7."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from bench.station import REPO_ROOT, load_station
from bench.backends import open_table
from bench.turntable import SoftLimitError
from bench.turntable import cia402 as c
from bench.turntable.interpolation import run_trajectory
from bench.turntable.trajectory import Harmonic, RateProfile, Trajectory, check_trajectory, scorsby, tumble, turn

D = math.radians
STATION = REPO_ROOT / "fixtures" / "stations" / "sim.toml"


@pytest.fixture
def table(tmp_path: Path):
    with open_table(load_station(STATION), tmp_path / "can.asc") as opened:
        yield opened


def test_rate_profile_turns_exactly_its_angle_and_rests_at_both_ends():
    trajectory = turn(D(20), D(-360), D(60), D(600), dwell=2.0)
    t = np.linspace(0.0, trajectory.duration, 20001)
    offsets, rates = trajectory.offsets(t)[:, 0], trajectory.rates(t)[:, 0]
    assert offsets[-1] == pytest.approx(D(-360), abs=1e-9)
    assert rates[0] == rates[-1] == 0.0
    assert rates.min() == pytest.approx(D(-20), rel=1e-9)
    # the rate is the derivative of the offset (both analytic): integrate it independently
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (rates[1:] + rates[:-1]) * np.diff(t))])
    assert np.max(np.abs(integral - offsets)) < 1e-6


def test_harmonic_rate_is_the_derivative_of_its_offset():
    motion = Harmonic(D(10), 6.0, 30.0, phase=0.7)
    t = np.linspace(0.0, 30.0, 300001)
    numeric = np.gradient(motion.offset(t), t)
    assert np.max(np.abs(numeric - motion.rate(t))) < 1e-6
    assert motion.offset(np.array([0.0, 30.0])) == pytest.approx([0.0, 0.0], abs=1e-12)


@pytest.mark.parametrize(("trajectory", "message"), [
    (tumble(D(10), D(10), D(100), 36.0, 40.0, D(60), D(600)), r"middle: trajectory position: expected within the "
                                                               r"travel \[-95, 95\] deg"),
    (turn(D(70), D(360), D(60)), r"outer: trajectory rate: expected \|rate\| <= max_rate_deg_s = 60"),
    (scorsby((D(4), 1.0), (0.0, 1.0), (0.0, 1.0), 10.0), r"inner: trajectory acceleration: .*max_accel_deg_s2 = 120"),
    (Trajectory(outer=RateProfile(((D(5), 1.0),), D(110))), r"outer: trajectory jerk: .*max_jerk_deg_s3 = 1200"),
])
def test_a_trajectory_beyond_a_soft_limit_is_refused_before_any_frame(table, trajectory, message):
    heartbeat = 0x700 + table.station.turntable.master_node_id

    def commands() -> list:
        return [(m.arbitration_id, bytes(m.data)) for m in table.master.recorder.sent_frames()
                if m.arbitration_id not in (0x80, heartbeat)]

    before, cycle = commands(), table.master.cycle
    with pytest.raises(SoftLimitError, match=message):
        run_trajectory(table, trajectory)
    table.master.wait_cycles(3)  # any frame the refused trajectory might have sent reaches the log
    assert table.master.cycle > cycle
    assert commands() == before  # only SYNC and the master's heartbeat: no SDO, no RPDO, no NMT
    assert table.read().axes["middle"].position == pytest.approx(0.0, abs=1e-5)


def test_a_sync_period_no_interpolation_period_can_hold_loads_and_refuses_trajectories_only(tmp_path: Path):
    path = tmp_path / "fine-sync.toml"
    text = STATION.read_text().replace("sync_period_ms = 10\n", "sync_period_ms = 1.25\n")
    path.write_text("\n".join(line for line in text.splitlines() if not line.startswith("interpolation_period_ms")))
    station = load_station(path)  # a station that never runs a trajectory is not refused for it
    assert station.turntable.interpolation_period == station.turntable.sync_period == 0.00125
    with open_table(station, tmp_path / "can.asc") as table:
        sent = len(table.master.recorder.sent_frames())
        with pytest.raises(SoftLimitError, match=r"turntable: interpolation_period_ms: .*0x60C2 holds"):
            run_trajectory(table, turn(D(10), D(5), D(60)))
        later = table.master.recorder.sent_frames()[sent:]
        assert not [m for m in later if m.arbitration_id & 0x780 in (0x400, 0x600)]  # no set-point, no SDO
        assert math.degrees(table.move_to(outer=D(3)).angles[0]) == pytest.approx(3.0, abs=1 / 3600)


def test_the_whole_trajectory_is_checked_not_only_its_start():
    station = load_station(STATION)
    late = Trajectory(outer=RateProfile(((D(30), 5.0), (D(61), 1.0)), D(60), D(600)))
    assert late.rates(np.array([1.0]))[0, 0] == pytest.approx(D(30))  # a lawful start
    with pytest.raises(SoftLimitError, match="outer: trajectory rate"):
        check_trajectory(station.axes, [0.0, 0.0, 0.0], late, 0.01)


def test_ship_motion_runs_in_interpolated_position_mode_and_the_table_follows(table):
    trajectory = scorsby(roll=(D(10), 8.0), pitch=(D(5), 6.0), yaw=(D(3), 10.0), duration=20.0)
    run = run_trajectory(table, trajectory)
    # the record covers the motion (from the SYNC the drives started on, or the next: the command is not
    # synchronous with SYNC) to its end
    assert run.times[0] <= run.start_time + 2 * run.period
    assert run.times[-1] >= run.start_time + trajectory.duration - run.period
    assert np.median(np.diff(run.times)) == pytest.approx(table.master.sync_period)  # a sample a SYNC (a late TPDO under load
    # is stamped at the next cycle and merged: the record never depends on the host's speed for its times)
    commanded = run.commanded(run.times)
    # the samples follow the commanded path within the servo's lag and the encoder noise
    assert np.degrees(np.max(np.abs(run.positions - commanded), axis=0)).max() < 0.02
    assert np.degrees(np.ptp(run.positions, axis=0)) == pytest.approx(np.degrees(np.ptp(commanded, axis=0)), abs=0.01)
    assert np.degrees(np.ptp(run.positions[:, 1])) == pytest.approx(10.0, abs=0.01)  # full ±5° pitch reached
    frames = table.master.recorder.sent_frames()
    mode_7 = [m for m in frames if m.arbitration_id == 0x600 + 1 and bytes(m.data[:4]) == bytes([0x2F, 0x60, 0x60, 0])
              and m.data[4] == c.INTERPOLATED_POSITION]
    setpoints = [m for m in frames if m.arbitration_id == 0x400 + 1]  # RPDO 3 of node 1: 0x60C1:1
    period = table.master.station.turntable.interpolation_period  # the station's (sim.toml: 50 ms)
    assert mode_7 and len(setpoints) == pytest.approx(trajectory.duration / period, abs=2)
    written = {bytes(m.data[1:4]): m.data[4] for m in frames  # SDO downloads to node 1: (index, sub) -> value
               if m.arbitration_id == 0x600 + 1 and m.data[0] & 0xE0 == 0x20}
    assert written[bytes([0xC2, 0x60, 1])] == round(period * 1000)
    assert written[bytes([0xC2, 0x60, 2])] == 0xFD  # 10^-3 s
    # back to rest at the start, and an ordinary move works after it
    assert np.degrees(run.positions[-1] - run.starts) == pytest.approx([0, 0, 0], abs=0.001)
    assert math.degrees(table.move_to(outer=D(20)).angles[0]) == pytest.approx(20.0, abs=1 / 3600)


def test_a_turn_ends_where_it_was_told_and_keeps_the_multi_turn_count(table):
    run = run_trajectory(table, turn(D(20), D(-450), D(60), D(600)))
    assert math.degrees(run.positions[-1, 0]) == pytest.approx(-450.0, abs=0.001)
    rates = np.diff(run.positions[:, 0]) / np.diff(run.times)
    assert math.degrees(rates.min()) == pytest.approx(-20.0, abs=0.05)
    assert math.degrees(table.read().axes["outer"].position) == pytest.approx(-450.0, abs=0.001)
    # only the outer axis moves: the others hold in their own mode, sent no set-point, and are recorded still
    streams = {m.arbitration_id for m in table.master.recorder.sent_frames() if m.arbitration_id & 0x780 == 0x400}
    assert streams == {0x400 + table.axes["outer"].config.node_id}
    assert np.degrees(np.ptp(run.positions[:, 1:], axis=0)) == pytest.approx([0, 0], abs=0.002)  # encoder noise
