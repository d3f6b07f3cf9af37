"""The master against standard CiA 402 drives as a lab has them (``standard_drive.py``), not our simulator.

Hardware pacing throughout: SYNC on the wall clock, station time from the host's monotonic clock at
reception, the drives stepping on their own clock.
"""

from __future__ import annotations

import json
import math
import time
import uuid

import can
import canopen
import pytest

import bench.cli.main as cli
from bench.turntable import SoftLimitError, TurntableFault

from standard_drive import EDS, StandardDrive
from turntable_helpers import STATIONS, edited_station, master_table

LIMIT = 2**31 - 1


def open_bench(tmp_path, options=None, station_replace=None, append="", start=True, foreign=False):
    """Three standard drives (``options``: per-axis keyword arguments) and the bench's master on a virtual bus."""
    # LocalNode produces its heartbeat from a python-can thread: on a CI host loaded tenfold it can slip by
    # a few hundred ms, so these stations give the drives' heartbeat 1 s (lost after 2.5 s)
    replace = {"heartbeat_period_ms = 100": "heartbeat_period_ms = 1000", **(station_replace or {})}
    station = edited_station(tmp_path, replace=replace, append=append)
    channel = f"standard-{uuid.uuid4().hex[:8]}"
    bus_kwargs = {"interface": "virtual", "channel": channel, "ignore_config": True}
    network = canopen.Network(can.Bus(**bus_kwargs))
    network.NOTIFIER_CYCLE = 0.05
    drives = {axis.name: StandardDrive(network, axis.node_id, **(options or {}).get(axis.name, {}))
              for axis in station.axes}
    network.connect()
    other = None
    if foreign:  # an unrelated device, operational, on the same bus
        other = canopen.LocalNode(99, canopen.ObjectDictionary())
        network.add_node(other)
        other.nmt.state = "OPERATIONAL"
    table = master_table(station, tmp_path, network, bus_kwargs, start)
    return table, drives, network, other


@pytest.fixture
def bench(tmp_path):
    opened = []

    def make(**kwargs):
        table, drives, network, other = open_bench(tmp_path, **kwargs)
        opened.append((table, network))
        return table, drives, other

    yield make
    for table, network in opened:
        table.close()
        network.disconnect()


def test_a_noisy_velocity_actual_does_not_fail_rate_commands(bench):
    table, drives, _ = bench(options={name: {"velocity_noise": 0.10, "seed": k} for k, name in
                                      enumerate(("outer", "middle", "inner"))})
    for rate in (20.0, -35.0, 5.0):
        result = table.run_rate("inner", math.radians(rate))
        assert result.measured == pytest.approx(math.radians(rate), rel=1e-3)
        assert result.uncertainty < 1e-3 * math.radians(abs(rate))
    table.stop("inner")


def test_a_stored_home_offset_is_where_homing_settles(bench):
    table, drives, _ = bench(options={name: {"home_offset": 1000} for name in ("outer", "middle", "inner")})
    reading = table.home()
    for name, axis in table.axes.items():
        assert axis.position == 1000 and drives[name].value(0x6064) == 1000
        assert reading.axes[name].position == pytest.approx(1000 * axis.config.rad_per_count)


def test_a_switch_based_homing_method_runs_on_a_drive_that_has_it(bench):
    table, drives, _ = bench(options={name: {"switch_at": 20000} for name in ("outer", "middle", "inner")},
                             station_replace={"homing_method = 35": "homing_method = 19"})
    table.home()
    assert all(axis.position == 0 for axis in table.axes.values())
    assert all(drive.value(0x6098) == 19 for drive in drives.values())


def test_a_homing_method_the_drive_lacks_is_refused_clearly(tmp_path):
    with pytest.raises(TurntableFault, match="the drive refuses homing method 19"):
        open_bench(tmp_path, options={n: {"homing_methods": (35,)} for n in ("outer", "middle", "inner")},
                   station_replace={"homing_method = 35": "homing_method = 19"})


def test_near_the_int32_limit_a_move_crosses_it_by_a_displacement_and_moves_go_the_right_way(bench):
    start = LIMIT - 100_000
    table, drives, _ = bench(options={"outer": {"start_position": start}})
    outer = table.axes["outer"]
    step = round(math.radians(20.0) / outer.config.rad_per_count)
    table.move_by(outer=math.radians(20.0))  # the absolute register value would leave INT32
    assert drives["outer"].setpoints == [start, step]  # its actual position (absolute), then +20 deg (bit 6)
    assert drives["outer"].value(0x6064) < 0 and outer.position == start + step  # wrapped; the turns counted
    table.move_by(outer=math.radians(-40.0))
    assert drives["outer"].value(0x6064) == start - step and outer.position == start - step  # back the right way


def test_a_foreign_operational_node_is_left_untouched(bench, tmp_path):
    table, drives, other = bench(foreign=True)
    table.move_to(inner=math.radians(10.0))  # what a campaign does: move, turn at a rate, stop, home
    table.run_rate("outer", math.radians(15.0))
    table.stop("outer")
    table.home()
    assert other.nmt.state == "OPERATIONAL"
    table.close()
    assert other.nmt.state == "OPERATIONAL"
    nmt = [bytes(m.data) for m in table.master.recorder.recent if m.arbitration_id == 0 and not m.is_rx]
    assert nmt and all(frame[1] in (1, 2, 3) for frame in nmt)  # node-addressed, never node 0 or 99


def test_a_static_pdo_mapping_from_the_published_eds_is_read_and_verified(bench):
    replace = {f"node_id = {k}\n": f'node_id = {k}\npdo_mapping = "static"\neds = "{EDS}"\n'
                                   'velocity_unit = "increments/s"\n' for k in (1, 2, 3)}
    replace["[turntable]\n"] = '[turntable]\ndrive_supervision_mode = "if_supported"\n'  # the EDS has no 0x6007
    table, drives, _ = bench(options={n: {"static_pdo": True, "optional": ()} for n in ("outer", "middle", "inner")},
                             station_replace=replace)
    result = table.move_to(outer=math.radians(30.0), inner=math.radians(-15.0))
    assert result.angles[0] == pytest.approx(math.radians(30.0), abs=1e-5)
    assert drives["outer"].value(0x1A02, 2) == 0x60640020  # the drive's own mapping, untouched
    # TPDO 4 (0x6041 + 0x606C) stays event-driven, bounded by an inhibit time of one SYNC period
    inner, drive = table.axes["inner"], drives["inner"]
    assert drive.value(0x1803, 2) == 0xFE and drive.value(0x1803, 3) == 100
    frames = drive.event_frames
    table.run_rate("inner", math.radians(25.0))
    assert drive.event_frames > frames
    assert math.degrees(inner.rate()) == pytest.approx(25.0, rel=1e-6)  # velocity actual from its events
    table.stop("inner")
    assert inner.rate() == 0.0 and drive.v == 0.0


def test_a_drive_in_rpm_is_driven_in_rpm(bench):
    milli_rpm = 0xFD << 24 | 0xB4 << 16 | 0x47 << 8
    table, drives, _ = bench(options={"inner": {"velocity_unit": milli_rpm}})
    table.run_rate("inner", math.radians(30.0))  # 30 deg/s = 5 rev/min
    assert drives["inner"].value(0x60FF) == 5000
    table.stop("inner")


def test_a_drive_in_units_the_bench_cannot_honour_is_refused(tmp_path):
    metres_per_s = 0x00010300  # 0x01: metres (a linear unit on a rotary axis)
    with pytest.raises(TurntableFault, match=r"velocity unit 0x60A9 = 0x00010300"):
        open_bench(tmp_path, options={"middle": {"velocity_unit": metres_per_s}})


MILLIDEGREES = {0x60A8: 0xFD410000, 0x60A9: 0xFD410300, 0x60AA: 0xFD410300,  # 1e-3 deg, deg/s, deg/s per s
                0x608F: (2**21, 1), 0x6091: (4, 1), 0x6092: (360_000, 1)}  # 2^21 x 4 = 2^23 increments/rev
MDEG_PER_COUNT = 360_000 / 2**23


def test_a_drive_in_millidegrees_is_driven_at_the_right_speed_acceleration_and_angle(bench):
    scales = (MDEG_PER_COUNT,) * 3
    table, drives, _ = bench(options={"outer": {"units": MILLIDEGREES, "scales": scales}})
    outer, drive = table.axes["outer"], drives["outer"]
    assert drive.value(0x6083) == 120_000  # max_accel_deg_s2 = 120, in 1e-3 deg/s^2
    result = table.run_rate("outer", math.radians(20.0))
    assert drive.value(0x60FF) == 20_000
    assert drive.v * 360.0 / 2**23 == pytest.approx(20.0, rel=1e-6)  # the drive's true speed, deg/s
    assert result.measured == pytest.approx(math.radians(20.0), rel=1e-3)
    table.stop("outer")
    start = drive.p
    table.move_by(outer=math.radians(30.0))
    assert (drive.p - start) * 360.0 / 2**23 == pytest.approx(30.0, abs=1e-3)  # one user unit
    assert outer.angle() == pytest.approx(math.radians(drive.register() / 1000.0), abs=outer.config.rad_per_count)


def test_an_encoder_resolution_that_disagrees_with_the_station_is_refused(tmp_path):
    units = {0x608F: (2**20, 1), 0x6091: (4, 1)}  # 2^22 increments per revolution, the station says 2^23
    with pytest.raises(TurntableFault, match=r"encoder resolution 0x608F = 1048576:1 x gear ratio 0x6091 = 4:1"):
        open_bench(tmp_path, options={"inner": {"units": units}})


def test_a_continuous_axis_uses_the_drives_modulo_positioning_and_turns_the_way_it_was_told(bench):
    revolution = 2**23
    table, drives, _ = bench(options={"outer": {"modulo": True, "start_position": revolution - 5000}})
    outer, drive = table.axes["outer"], drives["outer"]
    assert outer.setup.modulus == revolution
    assert (drive.value(0x607B, 1), drive.value(0x607B, 2)) == (0, revolution)
    assert drive.value(0x60F2) & 0xC0 == 0xC0  # shortest way, within one revolution
    log = table.master.recorder.path.read_text()  # the choice is in the record
    assert "bench: axis outer: units increments" in log and "positioning modulo 8388608 per revolution" in log
    assert "bench: axis middle: units increments" in log and "positioning linear, relative targets" in log
    for turn in (20.0, 270.0, -400.0, 180.0):
        start, angle = drive.p, outer.angle()
        table.move_by(outer=math.radians(turn))
        assert (drive.p - start) * 360.0 / revolution == pytest.approx(turn, abs=1e-4)  # that way round
        assert math.degrees(outer.angle() - angle) == pytest.approx(turn, abs=1e-4)
    assert all(0 <= value < revolution for value in drive.setpoints)
    result = table.run_rate("outer", math.radians(60.0))  # the register wraps about every 6 s
    assert result.measured == pytest.approx(math.radians(60.0), rel=1e-3)
    table.stop("outer")


def test_modulo_positioning_asked_of_a_drive_without_it_is_refused(tmp_path):
    replace = {"node_id = 1\n": 'node_id = 1\npositioning = "modulo"\n'}
    with pytest.raises(TurntableFault, match=r'positioning = "modulo" needs .* the drive lacks 0x607B'):
        open_bench(tmp_path, station_replace=replace, options={"outer": {"optional": (0x6066, 0x6068, 0x60F2)}})


def test_relative_positioning_switches_a_drives_own_modulo_off(bench):
    replace = {"node_id = 1\n": 'node_id = 1\npositioning = "relative"\n'}
    table, drives, _ = bench(station_replace=replace, options={"outer": {"modulo": True}})
    assert table.axes["outer"].setup.modulus is None
    assert drives["outer"].span() is None and drives["outer"].value(0x60F2) & 0xC0 == 0
    table.move_by(outer=math.radians(-20.0))  # linear: the register goes negative, no wrap
    assert drives["outer"].register() < 0


def test_a_following_error_warning_shorter_than_the_time_out_does_not_trip(bench):
    table, drives, _ = bench(options={n: {"optional": ()} for n in ("outer", "middle", "inner")})
    assert not table.axes["inner"].fe_timeout_on_drive  # no 0x6066: the master times bit 13
    table.move_to(inner=math.radians(1.0))
    drives["inner"].fe_warning = True
    time.sleep(0.02)
    drives["inner"].fe_warning = False
    table.master.wait_cycles(20)
    assert table.master.fault is None
    drives["inner"].fe_warning = True
    with pytest.raises(TurntableFault, match="axis inner: following error"):
        table.master.wait_cycles(50)


def test_a_stale_sample_is_unknown_never_at_rest(bench):
    table, drives, _ = bench()
    axis = table.axes["middle"]
    assert axis.at_rest(table.time) is False  # enabled: driving
    drives["middle"].node.nmt.state = "STOPPED"  # no more TPDOs
    time.sleep(0.1)
    axis.statusword = 0x0240  # even a last word that would read "switch on disabled"
    assert axis.at_rest(table.time) is False


def test_status_reads_without_changing_any_drive_state(bench):
    table, drives, _ = bench(start=False)
    before = {name: (d.node.nmt.state, d.statusword()) for name, d in drives.items()}
    reading = table.status()
    assert {name: (d.node.nmt.state, d.statusword()) for name, d in drives.items()} == before
    assert all(axis.state == "SWITCH_ON_DISABLED" for axis in reading.axes.values())
    sent = {m.arbitration_id & 0x780 for m in table.master.recorder.sent_frames()}
    assert sent == {0x600}  # SDO requests only: no NMT, SYNC, RPDO or heartbeat


def test_the_drives_stop_by_themselves_when_the_masters_heartbeat_stops(bench):
    table, drives, _ = bench()
    assert drives["inner"].value(0x1016, 1) == 127 << 16 | 1000 and drives["inner"].value(0x6007) == 3
    table.run_rate("inner", math.radians(20.0))
    table.master._heartbeat_stop.set()  # the bench dies, as far as the drives can tell
    stopped = time.monotonic()
    while drives["inner"].status & 0x6F == 0x27 and time.monotonic() - stopped < 3.0:
        time.sleep(0.01)
    assert time.monotonic() - stopped < 1.0 + 0.3
    assert drives["inner"].v == 0.0


def test_station_time_on_hardware_follows_the_host_clock_not_the_sync_count(bench):
    table, _, _ = bench()
    t0, w0, c0 = table.time, time.monotonic(), table.master.cycle
    time.sleep(0.5)
    assert table.time - t0 == pytest.approx(time.monotonic() - w0, abs=0.02)
    mean, largest = table.master.sync_period_check()
    assert mean == pytest.approx(table.master.sync_period, rel=0.2) and table.master.cycle > c0


def test_bench_table_status_on_a_hardware_station_leaves_every_drive_as_it_was(tmp_path, capsys, monkeypatch):
    channel = f"status-{uuid.uuid4().hex[:8]}"
    text = (STATIONS / "sim.toml").read_text()
    station = tmp_path / "lab.toml"  # a hardware station: no [simulation], its bus the drives' bus
    station.write_text(text[:text.index("[simulation]")].replace('channel = "bench-sim"', f'channel = "{channel}"'))
    network = canopen.Network(can.Bus(interface="virtual", channel=channel, ignore_config=True))
    drives = {name: StandardDrive(network, node, start_position=1000 * node)
              for name, node in (("outer", 1), ("middle", 2), ("inner", 3))}
    network.connect()
    try:
        for drive in drives.values():  # running as a lab's table may be found: operational, enabled
            drive.node.nmt.state, drive.status, drive.mode = "OPERATIONAL", 0x27, 1
        drives["middle"].node.nmt.state = "PRE-OPERATIONAL"
        before = {name: (d.node.nmt.state, d.statusword(), d.mode, d.p) for name, d in drives.items()}
        monkeypatch.setattr(cli, "COMMANDS", ("table",))
        code = cli.main(["table", "status", "--station", str(station), "--json", "--can-log", str(tmp_path / "s.asc")])
        out, err = capsys.readouterr()
        assert code == 0, err
        assert {name: (d.node.nmt.state, d.statusword(), d.mode, d.p) for name, d in drives.items()} == before
        axes = json.loads(out)["axes"]
        assert axes["outer"]["state"] == "OPERATION_ENABLED" and axes["middle"]["state"] == "OPERATION_ENABLED"
    finally:
        network.disconnect()


def test_a_modulo_drive_turned_many_revolutions_keeps_its_turn_count(bench):
    revolution = 2**23
    fast = {"max_rate_deg_s = 60.0": "max_rate_deg_s = 360.0", "max_accel_deg_s2 = 120.0": "max_accel_deg_s2 = 3600.0"}
    table, drives, _ = bench(options={"outer": {"modulo": True}}, station_replace=fast)
    outer, drive = table.axes["outer"], drives["outer"]
    start = drive.p
    table.run_rate("outer", math.radians(360.0))  # a revolution a second: 3.6 deg a SYNC
    table.measure_rate("outer", 4.0)
    table.stop("outer")
    turned = drive.p - start
    assert turned > 4 * revolution  # the register wrapped at least four times
    assert start == 0 and outer.position == pytest.approx(drive.p, abs=1.0)  # every wrap counted
    before = drive.p
    table.move_by(outer=math.radians(-100.0))
    assert (drive.p - before) * 360.0 / revolution == pytest.approx(-100.0, abs=1e-4)


def test_a_modulo_drive_reporting_outside_its_range_faults(bench):
    revolution = 2**23
    table, drives, _ = bench(options={"outer": {"modulo": True, "start_position": revolution - 1000}})
    drives["outer"].store(0x607B, revolution + 5000, 2)  # a drive whose range is not what was written
    with pytest.raises(TurntableFault, match=r"axis outer: position actual 0x6064 = \d+ outside the modulo range"):
        table.move_by(outer=math.radians(0.05), rate=math.radians(1.0))  # 1 165 counts, slowly, past its end


def test_samples_too_far_apart_to_count_a_modulo_drives_turns_fault_the_table(bench):
    fast = {"max_rate_deg_s = 60.0": "max_rate_deg_s = 360.0"}
    table, drives, _ = bench(options={"outer": {"modulo": True}}, station_replace=fast)
    table.run_rate("outer", math.radians(360.0))
    drive = drives["outer"]
    sent, drive.tpdo = drive.tpdo, []  # its TPDOs lost for 0.6 s: more than half a revolution unseen
    time.sleep(0.6)
    drive.tpdo = sent
    with pytest.raises(TurntableFault, match=r"axis outer: samples 0\.\d+ s apart: up to \d+ deg of motion"):
        table.master.wait_cycles(20)


def test_a_modulo_drive_homes_to_its_home_offset_and_one_outside_its_range_is_refused(bench, tmp_path):
    table, drives, _ = bench(options={"outer": {"modulo": True, "home_offset": 1000, "start_position": 2**23 - 30}})
    table.home()
    assert table.axes["outer"].position == 1000 and drives["outer"].register() == 1000
    (tmp_path / "second").mkdir()
    with pytest.raises(TurntableFault, match=r"home offset 0x607C = -1000 lies outside the modulo range"):
        open_bench(tmp_path / "second", options={"outer": {"modulo": True, "home_offset": -1000}})
