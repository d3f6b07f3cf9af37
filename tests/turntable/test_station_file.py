"""Station files: the shipped ones load, bad ones get an error naming file, key and expectation."""

from __future__ import annotations

import math

import pytest

from bench.checked_toml import ConfigError
from bench.station import load_station

from turntable_helpers import STATIONS, edited_station


@pytest.mark.parametrize("name", ["sim.toml", "sim-kpa5.toml", "socketcan-lab.toml"])
def test_shipped_stations_load(name):
    station = load_station(STATIONS / name)
    assert [axis.name for axis in station.axes] == ["outer", "middle", "inner"]
    assert len({axis.node_id for axis in station.axes}) == 3
    assert (station.simulation is None) == (name == "socketcan-lab.toml")
    # a trajectory's set-points at the SYNC period unless the file says otherwise (sim.toml: 50 ms)
    assert station.turntable.interpolation_period == (0.05 if name == "sim.toml" else station.turntable.sync_period)


def test_kpa5_certificate_bounds_become_standard_uncertainties():
    station = load_station(STATIONS / "sim-kpa5.toml")
    assert math.degrees(station.installation.u_azimuth) == pytest.approx(0.1 / math.sqrt(3))
    assert math.degrees(station.installation.u_level) * 60 == pytest.approx(6.0 / math.sqrt(3))
    true = station.simulation.installation
    assert abs(math.degrees(true.azimuth_offset)) <= 0.1
    assert max(abs(true.level_pitch), abs(true.level_roll)) <= math.radians(6 / 60)


@pytest.mark.parametrize("replace, append, key, expected", [
    ({"max_rate_deg_s = 60.0": "max_rate_deg_s = \"fast\""}, "", "turntable.outer.max_rate_deg_s", "a finite number"),
    ({"continuous = true\nmax_rate": "continuous = true\ntravel_deg = [-1.0, 1.0]\nmax_rate"}, "",
     "turntable.outer.travel_deg", "no travel limits"),
    ({"travel_deg = [-95.0, 95.0]": "travel_deg = [95.0, -95.0]"}, "", "turntable.middle.travel_deg", "min < max"),
    ({"node_id = 3": "node_id = 2"}, "", "node_id", "three different node ids"),
    ({"interpolation_period_ms = 50": "interpolation_period_ms = 5"}, "", "turntable.interpolation_period_ms",
     ">= 10"),
    ({"interpolation_period_ms = 50": "interpolation_period_ms = 300"}, "", "turntable.interpolation_period_ms",
     "<= 255"),
    ({"interpolation_period_ms = 50": "interpolation_period_ms = 40.5"}, "", "turntable.interpolation_period_ms",
     "what 0x60C2 holds"),
    ({"interface = \"virtual\"": "interface = \"udp_multicast\""}, "", "can.interface", "stays on this machine"),
    ({"interface = \"virtual\"": "interface = \"socketcan\""}, "", "can.interface", "'virtual' for a simulated"),
    ({}, "\n[simulation.fault]\naxis = \"middle\"\nkind = \"meteor\"\nat_s = 1.0\n", "simulation.fault.kind", "one of"),
    ({"settle_time_s = 0.2\nfollowing": "settle_time_s = 0.2\nsettle_tme_s = 1\nfollowing"}, "",
     "turntable.outer.settle_tme_s", "no such key"),
    ({"node_id = 2\n": 'node_id = 2\npositioning = "modulo"\n'}, "", "turntable.middle.positioning",
     "on a limited axis"),
    ({"node_id = 1\n": 'node_id = 1\npositioning = "rotary"\n'}, "", "turntable.outer.positioning", "one of"),
    ({"node_id = 3\n": "node_id = 3\ninterpolation_fifo = 0\n"}, "", "turntable.inner.interpolation_fifo", ">= 1"),
    ({"node_id = 3\n": "node_id = 3\ninterpolation_fifo = \"deep\"\n"}, "", "turntable.inner.interpolation_fifo",
     "an integer"),
])
def test_bad_station_names_file_key_and_expectation(tmp_path, replace, append, key, expected):
    with pytest.raises(ConfigError) as caught:
        edited_station(tmp_path, replace=replace, append=append)
    message = str(caught.value)
    assert str(tmp_path / "sim.toml") in message
    assert key in message and expected in message


def test_a_table_only_hardware_station_needs_no_unit_port_until_the_unit_is_asked_for(tmp_path):
    import contextlib

    from bench.backends import unit_port

    text = (STATIONS / "socketcan-lab.toml").read_text().replace('port = "/dev/ttyUSB0"\n', "")
    path = tmp_path / "lab.toml"
    path.write_text(text)
    station = load_station(path)
    assert station.unit.port is None
    with contextlib.ExitStack() as stack, pytest.raises(ConfigError, match=r"lab\.toml: unit\.port: expected the unit's port"):
        unit_port(station, stack)
