"""The master against drives built from vendors' published EDS files (``vendor_drive.py``): commissioned from
the file, then connect, status, move, rate, stop, home; or refused before any write, naming what is missing.

Hardware pacing: SYNC on the wall clock, the drives stepping on their own clock; where the drive maps its
0x1013 time stamp (the Technosoft file does) station time is the drive's.
"""

from __future__ import annotations

import json
import math
import re
import uuid

import can
import canopen
import pytest

from bench.turntable import SoftLimitError, TurntableFault
from bench.turntable.commissioning import Description, report

from standard_drive import StandardDrive
from vendor_drive import FAULHABER, ROS_INDUSTRIAL, SCHUNK, TECHNOSOFT, open_vendor_bench, vendor_station

AXES = ("outer", "middle", "inner")
TECHNOSOFT_VELOCITY = "0.0152587890625 increments/s"


@pytest.fixture
def vendor(tmp_path):
    opened = []

    def make(which, **kwargs):
        table, drives, network = open_vendor_bench(tmp_path, which, **kwargs)
        opened.append((table, network))
        return table, drives

    yield make
    for table, network in opened:
        table.close()
        network.disconnect()


def _untouched(drive) -> bool:
    """Nothing was written to the drive (no SDO download, no controlword)."""
    return not ({0x1017, 0x6040, 0x6081, 0x6083, 0x1016, 0x6007} & set(drive.node.data_store))


def _refused(tmp_path, which, station, match):
    table, drives, network = open_vendor_bench(tmp_path, which, station=station, start=False)
    try:
        with pytest.raises(TurntableFault, match=match):
            table.start()
        assert all(_untouched(drive) for drive in drives.values())  # refused before any write
    finally:
        table.close()
        network.disconnect()


@pytest.mark.parametrize("which", [TECHNOSOFT, FAULHABER, ROS_INDUSTRIAL], ids=["technosoft", "faulhaber", "ros-industrial"])
def test_a_vendor_drive_is_commissioned_then_moves_rates_stops_and_homes(vendor, which):
    table, drives = vendor(which, start=False)
    before = {name: (drive.node.nmt.state, drive.statusword()) for name, drive in drives.items()}
    for name, axis in table.axes.items():
        found = report(Description.of(axis.config, axis.probe), axis.config, table.master.station.turntable)
        assert found["missing"] == [] and found["description"] == f"EDS/DCF {which.eds.name}"
        assert found["units"]["velocity"] == axis.config.velocity_unit
    table.status()
    assert {n: (d.node.nmt.state, d.statusword()) for n, d in drives.items()} == before  # read, nothing changed
    table.start()
    outer, drive = table.axes["outer"], drives["outer"]
    table.move_to(outer=math.radians(30.0), middle=math.radians(-10.0))
    goal = round(math.radians(30.0) / outer.config.rad_per_count)
    assert abs(drive.register() - goal) <= 1  # within one count, in the drive's own units
    rate = math.radians(which.rate_deg_s)
    result = table.run_rate("inner", rate)
    assert result.measured == pytest.approx(rate, rel=1e-3)
    assert drives["inner"].value(0x60FF) == round(round(rate / outer.config.rad_per_count)
                                                  * which.scales[1])  # the vendor's velocity unit
    table.stop("inner")
    assert drives["inner"].v == 0.0
    table.home()
    assert all(axis.position == axis.home_offset for axis in table.axes.values())


def test_the_technosoft_drive_states_no_velocity_unit_so_the_station_must(tmp_path):
    station = vendor_station(tmp_path, TECHNOSOFT, keys="")
    _refused(tmp_path, TECHNOSOFT, station, "states its velocity unit nowhere .* set velocity_unit")


def test_the_technosoft_drive_has_no_supervision_objects_named_one_by_one_with_the_key(tmp_path):
    station = vendor_station(tmp_path, TECHNOSOFT, turntable="")
    _refused(tmp_path, TECHNOSOFT, station, r"consumer heartbeat time 0x1016:1, abort connection option code "
             r"0x6007: the drive lacks them \(EDS/DCF technosoft_isd860.eds\); \[turntable\] "
             r'drive_supervision_mode = "if_supported"')


def test_the_ros_industrial_drive_lacks_only_the_abort_connection_option(tmp_path):
    station = vendor_station(tmp_path, ROS_INDUSTRIAL, turntable="")
    _refused(tmp_path, ROS_INDUSTRIAL, station, r"need\(s\) abort connection option code 0x6007: the drive lacks it")


def test_the_technosoft_drive_lacks_0x605a_and_0x6084_and_runs_without_writing_them(vendor):
    table, drives = vendor(TECHNOSOFT)
    setup = table.axes["outer"].setup
    assert {"0x605A", "0x6084", "0x1016:1", "0x6007", "0x607F"} <= set(setup.absent)
    assert "0x6085" in setup.written and "0x605A" not in setup.written
    summary = setup.summary()  # what the CAN log's comment for the axis says
    assert "described by EDS/DCF technosoft_isd860.eds" in summary and "0x605A, 0x6084" in summary


def test_the_schunk_module_cannot_rate_or_home_and_says_which_objects_and_why(tmp_path):
    station = vendor_station(tmp_path, SCHUNK)
    _refused(tmp_path, SCHUNK, station, r"rates \(profile velocity, mode 3\) need\(s\) target velocity 0x60FF: the "
             r"drive lacks it .*homing method 35 \(mode 6\) need\(s\) homing method 0x6098: .*maps 0x607A into a RPDO "
             r"but the EDS/DCF schunk.eds says it is not PDO-mappable")


def test_a_rate_an_rpm_drive_cannot_command_within_tolerance_is_refused_before_any_frame(tmp_path):
    from test_standard_drives import open_bench

    rpm = 0x00B44700
    table, drives, network, _ = open_bench(tmp_path, options={n: {"velocity_unit": rpm} for n in AXES},
                                           station_replace={"homing_rate_deg_s = 10.0": "homing_rate_deg_s = 6.0"})
    try:
        with pytest.raises(SoftLimitError, match=r"rate 10 deg/s is 2 in the drive's velocity unit \(1e0 rev/min\), "
                                                 r"12 deg/s: 20.00% off.*0x60FF = 2 cannot command it"):
            table.run_rate("inner", math.radians(10.0))
        assert drives["inner"].mode != 3 and drives["inner"].value(0x60FF) == 0  # no frame reached the drive
        assert table.master.fault is None
        result = table.run_rate("inner", math.radians(30.0))  # 5 rpm exactly
        assert result.measured == pytest.approx(math.radians(30.0), rel=1e-3)
    finally:
        table.close()
        network.disconnect()


def test_an_rpm_drive_is_refused_at_connect_for_a_homing_rate_it_cannot_command(tmp_path):
    from test_standard_drives import open_bench

    with pytest.raises(TurntableFault, match=r"homing_rate_deg_s 10 deg/s is 2 in the drive's velocity unit"):
        open_bench(tmp_path, options={n: {"velocity_unit": 0x00B44700} for n in AXES})


def test_a_drive_turning_20_percent_off_its_command_is_quick_stopped_right_after_its_ramp(tmp_path):
    from test_standard_drives import open_bench

    table, drives, network, _ = open_bench(tmp_path, options={"inner": {"lies": 1.2}})
    try:
        inner = table.axes["inner"]  # enabled, in mode 3, its profile written: the rate starts with one RPDO
        inner.enable()
        inner.set_mode(3)
        inner.set_profile(inner.config.max_rate, inner.config.max_accel)
        started = table.master.time
        with pytest.raises(TurntableFault, match="implausible motion: position actual 0x6064 gives 3[56]") as fault:
            table.run_rate("inner", math.radians(30.0))
        ramp = 30.0 / 120.0  # max_accel_deg_s2 of the station; the drive ramps without jerk limit
        jerk = 120.0 / 1200.0
        late = fault.value.station_time - (started + ramp + jerk)
        assert late <= 0.2, f"quick-stopped {late:.3f} s after the ramp"
        assert drives["inner"].status & 0x6F == 0x40  # quick-stopped (then switch on disabled)
    finally:
        table.close()
        network.disconnect()


def test_a_read_only_position_range_is_read_never_written_and_accepted_when_larger_than_the_travel(tmp_path):
    from test_standard_drives import open_bench

    table, drives, network, _ = open_bench(tmp_path, options={n: {"fixed_range": 1_800_000_000} for n in AXES})
    try:
        middle = table.axes["middle"]
        assert "0x607B = -1800000000..1800000000" in middle.setup.read_only
        assert drives["middle"].value(0x607B, 2) == 1_800_000_000  # never written
        table.move_to(middle=math.radians(20.0))
        assert middle.angle() == pytest.approx(math.radians(20.0), abs=1e-5)
    finally:
        table.close()
        network.disconnect()


def test_bench_table_commission_reports_each_drive_and_never_enables_one(tmp_path, capsys, monkeypatch):
    import bench.cli.main as cli
    from vendor_drive import powered_up

    channel = f"commission-{uuid.uuid4().hex[:8]}"
    station = vendor_station(tmp_path, TECHNOSOFT, turntable="", replace={'channel = "bench-sim"': f'channel = "{channel}"'})
    text = station.source.read_text()
    station.source.write_text(text[:text.index("[simulation]")])  # a hardware station: the drives' bus
    network = canopen.Network(can.Bus(interface="virtual", channel=channel, ignore_config=True))
    drives = {axis.name: StandardDrive(network, axis.node_id, od=powered_up(TECHNOSOFT.eds, axis.node_id),
                                       scales=TECHNOSOFT.scales, velocity_stated=False, optional=())
              for axis in station.axes}
    network.connect()
    try:
        monkeypatch.setattr(cli, "COMMANDS", ("table",))
        args = ["table", "commission", "--station", str(station.source), "--can-log", str(tmp_path / "c.asc")]
        assert cli.main(args + ["--json"]) == 1  # the station requires supervision the drives lack
        axes = json.loads(capsys.readouterr().out)["axes"]
        outer = axes["outer"]
        assert outer["description"] == "EDS/DCF technosoft_isd860.eds" and outer["identity"]["vendor_id"] == 0x1A3
        assert outer["supported_modes"] == "0x00000065" and outer["units"]["velocity"] == TECHNOSOFT_VELOCITY
        assert any("0x605A" in entry for entry in outer["optional"]["absent"])
        assert any("0x6085" in entry for entry in outer["optional"]["write"])
        assert outer["missing"] == [next(m for m in outer["missing"] if "drive_supervision_mode" in m)]
        assert outer["resolution"]["max_rate_error"] < 1e-3
        assert cli.main(args) == 1
        out = capsys.readouterr().out
        assert "outer (node 1): EDS/DCF technosoft_isd860.eds" in out and "MISSING      the drive's own supervision" in out
        assert all(_untouched(drive) and drive.status == 0x40 for drive in drives.values())  # nothing enabled
    finally:
        network.disconnect()


def test_each_drives_identity_and_eds_digest_are_read_at_connect_and_checked(vendor):
    import hashlib

    from bench.checked_toml import ConfigError

    table, drives = vendor(TECHNOSOFT)
    found = table.drive_identities()
    digest = hashlib.sha256(TECHNOSOFT.eds.read_bytes()).hexdigest()
    assert found["outer"] == {"vendor_id": 0x1A3, "product_code": None, "revision": None, "serial": None,
                              "description": "EDS/DCF technosoft_isd860.eds", "digest": digest}
    assert f"sha256 {digest}" in table.axes["outer"].setup.summary()  # the CAN log's comment, in the record
    table.check_drives(found)
    changed = {**found, "inner": {**found["inner"], "digest": "0" * 64}}
    with pytest.raises(ConfigError, match="inner.digest"):
        table.check_drives(changed)


def test_the_simulated_drives_present_identity_and_supported_modes_as_real_drives_do(table):
    identities = table.drive_identities()
    assert [identities[n]["serial"] for n in AXES] == [1, 2, 3]  # 0x1018:4, the node id
    assert all(i["product_code"] == 0x42454E43 and i["description"].startswith("SDO") for i in identities.values())
    assert table.axes["outer"].probe(0x6502) == 0x65  # profile position, profile velocity, homing, ip


def test_a_continuous_axis_on_a_linear_drive_turns_1000_revolutions_across_int32_and_back(tmp_path):
    """On the simulated station (its drive is linear, lockstep: faster than real time); INT32 holds 256 turns."""
    from bench.backends import open_table
    from turntable_helpers import edited_station

    revolution = 2**23
    fast = {"max_rate_deg_s = 60.0": "max_rate_deg_s = 9000.0", "max_accel_deg_s2 = 120.0": "max_accel_deg_s2 = 36000.0",
            "max_jerk_deg_s3 = 1200.0": "max_jerk_deg_s3 = 180000.0", "servo_bandwidth_hz = 15.0": "servo_bandwidth_hz = 100.0",
            "following_error_window_deg = 0.05": "following_error_window_deg = 90.0"}
    with open_table(edited_station(tmp_path, replace=fast), tmp_path / "can.asc") as table:
        outer, drive = table.axes["outer"], table.simulation.drives["outer"]
        start = outer.position
        table.move_by(outer=math.radians(1000 * 360.0))
        assert drive.target - start == 1000 * revolution  # the displacements add up to the move, to the count
        assert outer.position - start == pytest.approx(1000 * revolution, abs=revolution * 1e-5)  # settled there
        assert -2**31 <= outer._raw < 2**31 and outer.reference is not None  # wrapped; moved by displacements
        table.move_by(outer=math.radians(-1000 * 360.0))
        assert drive.target == start  # back where it started, to the count
        assert outer.position - start == pytest.approx(0, abs=revolution * 1e-5)
        table.home()
        assert abs(outer.position) < revolution * 1e-5 and outer.reference is None  # homing restarts the count


@pytest.mark.parametrize("lies, accepted", [(1.0, True), (1.0015, False)], ids=["correct", "0.05%-beyond-tolerance"])
def test_the_rate_check_on_the_drives_clock_beside_two_cpu_hogs(vendor, lies, accepted):
    import subprocess
    import sys

    table, drives = vendor(TECHNOSOFT, lies=lies)  # it maps its 0x1013 time stamp: station time is its clock
    assert table.master.clock == "drive"
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        if accepted:
            result = table.run_rate("inner", math.radians(20.0))
            assert abs(result.measured / math.radians(20.0) - 1.0) + 2.0 * result.uncertainty / math.radians(20.0) <= 1e-3
        else:  # 0.15 % fast: 0.05 % beyond the 0.1 % tolerance, far inside the 5 % plausibility guard
            with pytest.raises(TurntableFault, match="rate 20 deg/s not reached") as fault:
                table.run_rate("inner", math.radians(20.0))
            found = re.search(r"measured ([\d.]+) deg/s \(u = ([\d.e+-]+)\)", str(fault.value))
            assert found, str(fault.value)
            measured, u = float(found[1]), float(found[2])
            assert measured > 20.0 and measured - 20.0 + 2.0 * u > 0.02  # fast, as it lies; its own figures refuse it
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait()


def test_the_faulhaber_drive_has_its_range_read_only_and_is_run_without_writing_it(vendor):
    table, drives = vendor(FAULHABER)
    setup = table.axes["middle"].setup
    assert "0x607B = -1800000000..1800000000" in setup.read_only and "0x607F" in setup.written
    assert drives["middle"].value(0x607B, 2) == 1_800_000_000
    assert drives["middle"].value(0x607F) == 10  # max_rate_deg_s = 60 deg/s: 10 rpm, the drive's own cap
    assert setup.units.sources[0] == "0x6093 = 2048:2048"  # the position factor: increments
