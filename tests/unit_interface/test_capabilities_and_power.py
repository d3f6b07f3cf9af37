"""Capabilities and require(); the SCPI supply through pyvisa-py against the simulated supply on 127.0.0.1."""

import importlib.util
from pathlib import Path

import pytest

from bench.checked_toml import ConfigError
from bench.power import PowerError
from bench.power.scpi import ScpiSupply
from bench.sgunit.driver import UnitDriver
from bench.sim.unit.power_supply import SimulatedScpiSupply
from bench.unit_interface import Capability, MissingCapability, require
from bench.unit_interface.config import PowerConfig


def procedure(name: str):  # noqa: ANN201
    spec = importlib.util.spec_from_file_location(name, Path("procedures") / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


NMEA_CAPABILITIES = frozenset({Capability.ATTITUDE, Capability.POWER_CYCLE})


@pytest.mark.parametrize("name,missing", [("calibration", "calibration, raw_data"), ("noise", "raw_data")])
def test_procedures_that_need_raw_data_are_refused_on_an_nmea_unit(name, missing):
    needs = procedure(name).REQUIRES
    with pytest.raises(MissingCapability) as refused:
        require(NMEA_CAPABILITIES, needs, name, "nmea")
    message = str(refused.value)
    assert f"procedure {name}" in message and f"a unit with {missing}" in message
    assert "static_characteristic" in message          # the procedure that would do instead
    require(UnitDriver.capabilities, needs, name)       # the binary unit has everything


def test_an_unknown_capability_name_is_a_config_error():
    with pytest.raises(ConfigError, match="REQUIRES.*raw_dta"):
        require(UnitDriver.capabilities, {"raw_dta"}, "mine")


def test_the_scpi_supply_switches_the_configured_channel_and_reports_refusals():
    switched = []
    with SimulatedScpiSupply(lambda channel, on: switched.append((channel, on))) as simulated:
        config = PowerConfig(source="scpi", resource=simulated.resource, channel=2, off_s=0.1,
                             off_command="OUTP OFF,(@{channel})", on_command="OUTP ON,(@{channel})", select_command="")
        supply = ScpiSupply(config)
        try:
            assert supply.identity.startswith("BENCH-SIM")
            cycle = supply.cycle()
            assert switched == [(2, False), (2, True)] and cycle.off_s >= 0.1 and cycle.source == "scpi"
            assert simulated.output == {1: True, 2: True}
            with pytest.raises(PowerError, match="refused 'OUTP:BLINK ON'.*-113"):
                supply.send("OUTP:BLINK ON")
            with pytest.raises(PowerError, match="-224"):
                supply.send("OUTP ON,(@7)")
        finally:
            supply.close()


def test_a_supply_that_does_not_answer_is_a_power_error():
    import socket

    with socket.create_server(("127.0.0.1", 0)) as silent:  # accepts, never answers
        resource = f"TCPIP0::127.0.0.1::{silent.getsockname()[1]}::SOCKET"
        with pytest.raises(PowerError, match=r"did not answer \*IDN\?"):
            ScpiSupply(PowerConfig(source="scpi", resource=resource, timeout_s=0.3))


def test_capabilities_are_known_from_the_station_file_before_anything_opens():
    from bench.station import load_station
    from bench.unit_drivers.registry import capabilities

    assert capabilities(load_station("fixtures/stations/sim.toml").unit) == Capability.ALL
    nmea = load_station("fixtures/stations/sim-nmea.toml").unit
    assert capabilities(nmea) == NMEA_CAPABILITIES
    with pytest.raises(MissingCapability, match="raw_data"):
        require(capabilities(nmea), procedure("calibration").REQUIRES, "calibration", nmea.protocol)


def test_describe_names_protocol_power_source_and_coefficients_only_when_the_unit_has_them():
    from tests.unit_drivers.test_nmea_unit import served

    from bench.unit_drivers.registry import describe

    unit = served("scpi")
    try:
        driver = unit.open_unit()
        try:
            described = describe(driver)
            assert described.pop("power_description").startswith("SCPI supply BENCH-SIM")
            assert described == {"protocol": "nmea", "power_source": "scpi",
                                 "capabilities": ["attitude", "power_cycle"], "unit_calibration": None}
        finally:
            driver.shutdown()
    finally:
        unit.stop()
