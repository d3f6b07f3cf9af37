"""Station keys of the unit drivers ([unit] protocol and NMEA keys, [power]): checked, errors name file and key."""

from pathlib import Path

import pytest

from bench.checked_toml import ConfigError
from bench.station import load_station
from bench.unit_interface.config import NmeaConfig, UnitConfig

SIM = Path("fixtures/stations/sim.toml").read_text()
NMEA = Path("fixtures/stations/sim-nmea.toml").read_text()


def station(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "station.toml"
    path.write_text(text)
    return path


def with_unit(unit: str, power: str = "", base: str = SIM) -> str:
    start = base.index("[unit]")
    end = base.index("[simulation]")
    return base[:start] + unit + "\n" + power + "\n" + base[end:]


def test_the_shipped_stations_name_their_protocols():
    assert load_station("fixtures/stations/sim.toml").unit.protocol == "sg-binary"
    unit = load_station("fixtures/stations/sim-nmea.toml").unit
    assert isinstance(unit, UnitConfig) and isinstance(unit.nmea, NmeaConfig)
    assert (unit.protocol, unit.nmea.heading_sentence, unit.nmea.attitude_sentence, unit.power.source) == \
        ("nmea", "THS", "PASHR", "scpi")
    assert unit.nmea.data_time == "cycles"   # a simulated unit: cycles, not reception time


def test_an_unknown_protocol_names_the_key(tmp_path):
    with pytest.raises(ConfigError, match=r"unit\.protocol.*'sg-binary', 'nmea'"):
        load_station(station(tmp_path, with_unit('[unit]\nprotocol = "canopen"')))


def test_an_nmea_unit_needs_its_serial_number_from_the_station_file(tmp_path):
    with pytest.raises(ConfigError, match=r"unit\.serial_number"):
        load_station(station(tmp_path, with_unit('[unit]\nprotocol = "nmea"\nrate_hz = 1')))


def test_4800_baud_refuses_what_the_line_cannot_carry(tmp_path):
    """10 Hz THS + $PASHR needs ~1000 B/s; 4800 Bd carries 480: refused, naming unit.rate_hz."""
    unit = ('[unit]\nprotocol = "nmea"\nbaudrate = 4800\nserial_number = "HDG-1"\nrate_hz = {rate}\n'
            'heading_sentence = "THS"\nattitude_sentence = "PASHR"')
    with pytest.raises(ConfigError, match=r"unit\.rate_hz.*4800 Bd carries 480"):
        load_station(station(tmp_path, with_unit(unit.format(rate=10))))
    assert load_station(station(tmp_path, with_unit(unit.format(rate=4)))).unit.nmea.rate_hz == 4.0
    hdt = '[unit]\nprotocol = "nmea"\nbaudrate = 4800\nserial_number = "HDG-1"\nrate_hz = 20'
    assert load_station(station(tmp_path, with_unit(hdt))).unit.baudrate == 4800  # HDT alone fits at 20 Hz


def test_a_hardware_scpi_supply_needs_its_resource_and_sane_commands(tmp_path):
    hardware = SIM.replace("[simulation]", "[ignored]").split("[ignored]")[0]
    hardware = hardware.replace('interface = "virtual"', 'interface = "socketcan"')
    unit = '[unit]\nport = "/dev/ttyUSB0"\nprotocol = "nmea"\nserial_number = "HDG-1"\n'
    base = hardware.replace("[unit]\nbaudrate = 921600\n", "")
    with pytest.raises(ConfigError, match=r"power\.resource"):
        load_station(station(tmp_path, base + unit + '[power]\nsource = "scpi"\n'))
    with pytest.raises(ConfigError, match=r"power\.off_command.*placeholder"):
        load_station(station(tmp_path, base + unit + '[power]\nsource = "scpi"\nresource = "TCPIP0::h::5025::SOCKET"\n'
                             'off_command = "OUTP OFF,(@{chan})"\n'))
    loaded = load_station(station(tmp_path, base + unit + '[power]\nsource = "operator"\noff_s = 30\n'))
    assert (loaded.unit.power.source, loaded.unit.power.off_s, loaded.unit.nmea.data_time) == \
        ("operator", 30.0, "reception")
    with pytest.raises(ConfigError, match=r"power\.sorce"):
        load_station(station(tmp_path, base + unit + '[power]\nsorce = "scpi"\n'))


def test_bench_unit_calibration_on_an_nmea_station_is_one_clear_error(capsys, tmp_path, monkeypatch):
    from bench.cli.main import main

    monkeypatch.setenv("BENCH_SIM_NVM", str(tmp_path))
    assert main(["unit", "calibration", "--station", "fixtures/stations/sim-nmea.toml"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bench: error:") and "calibration" in err and "Traceback" not in err
