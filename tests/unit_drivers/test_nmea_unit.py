"""The simulated NMEA-only unit on a pty, read by the bench's NMEA driver; power cycled by the simulated SCPI
supply (pyvisa-py over 127.0.0.1) or by the operator through the CLI prompt."""

import dataclasses
import io
import math
import threading
import time

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bench.checked_toml import ConfigError
from bench.physics.earth import STANDARD_GRAVITY, Site
from bench.sensors.error_model import TriadErrors
from bench.sgunit.messages import Attitude, Stage
from bench.sim.unit.core import SimulatedUnitCore
from bench.sim.unit.definition import UnitDefinition
from bench.sim.unit.motion import Static
from bench.sim.unit.nmea_server import NmeaSerialServer
from bench.sim.unit.serving import ServedUnit
from bench.sim.unit.static_run import alignment_seconds
from bench.power.operator import console_ask
from bench.station import load_station
from bench.unit_interface import Capability, MissingCapability, require

SITE = Site(math.radians(51.53), STANDARD_GRAVITY)
STATION = load_station("fixtures/stations/sim-nmea.toml")
UNIT = UnitDefinition(serial="NMEA-TEST", gyro=TriadErrors(bias_repeatability=np.full(3, 0.02 * math.pi / 180 / 3600)))
HEADING = 70.0


def served(power: str = "scpi") -> ServedUnit:
    config = dataclasses.replace(STATION.unit, power=dataclasses.replace(STATION.unit.power, source=power))
    core = SimulatedUnitCore(UNIT, SITE, Static(Rotation.from_euler("ZYX", np.radians([HEADING, 0.0, 0.0]))), seed=3)
    unit = ServedUnit(core, config)
    unit.start()
    return unit


def aligned_heading(driver, seconds: float = 20.0) -> float:  # noqa: ANN001
    """Wait for stage OPERATIONAL, then the mean heading over ``seconds`` of data time."""
    return aligned(driver, seconds)[0]


def aligned(driver, seconds: float) -> tuple[float, float]:  # noqa: ANN001
    """The mean heading over ``seconds`` after stage OPERATIONAL, and the data time it began."""
    with driver.subscribe([Attitude]) as sub:
        while (first := sub.get(timeout=30.0)).stage != Stage.OPERATIONAL:
            pass
        headings = [first.heading_deg]
        while (m := sub.get(timeout=30.0)).time_s <= first.time_s + seconds:
            headings.append(m.heading_deg)
    return float(np.mean(headings)), first.time_s


def test_the_nmea_unit_streams_aligns_and_restarts_by_scpi_power_only(tmp_path):
    unit = served("scpi")
    try:
        driver = unit.open_unit(tmp_path / "unit.sgraw")
        try:
            assert driver.capabilities == {Capability.ATTITUDE, Capability.POWER_CYCLE}
            assert driver.identity().serial_number == "SIM-NMEA-0001"   # from the station file
            first, aligned_at = aligned(driver, 20.0)
            assert abs(first - HEADING) < 0.5
            # powered on before the bench opened: data time counts from the first cycle received, and what the
            # pty held before the open (~19 KB, ~200 cycles) is gone, so the alignment is seen early, never late
            assert aligned_at <= alignment_seconds(UNIT) + 0.1 and driver.powered_on_s is None
            assert driver.clock.now() == pytest.approx(driver.stats.cycles / 10.0, abs=0.5)
            driver.restart()                       # OUTP OFF, off_s, OUTP ON through pyvisa-py
            assert [c.source for c in driver.power_cycles] == ["scpi"] and driver.power_cycles[0].off_s >= 0.2
            assert unit.server.power_ons == 1
            assert unit.supply.log.count("OUTP OFF") == 1 and unit.supply.log.count("OUTP ON") == 1
            second, realigned_at = aligned(driver, 20.0)   # a new alignment, a new turn-on bias
            assert abs(second - HEADING) < 0.5 and second != first
            # the bench's own power-on is known to the cycle: the unit's alignment time in its data time
            assert realigned_at - driver.powered_on_s == pytest.approx(alignment_seconds(UNIT), abs=0.15)
            # at most the one sentence the power cut tore in flight (OUTP OFF lands at whatever byte it lands)
            assert driver.stats.checksum_errors <= 1 and driver.stats.sentences > 3 * driver.stats.cycles - 10
        finally:
            driver.shutdown()
    finally:
        unit.stop()
    assert (tmp_path / "unit.sgraw").stat().st_size > 10_000  # every byte received is recorded


def test_commands_the_unit_cannot_take_are_refused_naming_the_capability():
    unit = served("scpi")
    try:
        driver = unit.open_unit()
        try:
            with pytest.raises(MissingCapability, match="raw_data"):
                driver.set_output(attitude_rate_hz=10, raw_rate_hz=10)
            with pytest.raises(MissingCapability, match="attitude_rate"):
                driver.set_output(attitude_rate_hz=100)
            driver.set_output(attitude_rate_hz=10)   # what it sends anyway
            with pytest.raises(MissingCapability, match="calibration"):
                driver.read_calibration()
            with pytest.raises(MissingCapability, match=r"procedure calibration.*raw_data.*would do instead"):
                require(driver.capabilities, {"raw_data", "calibration"}, "calibration", driver.protocol)
        finally:
            driver.shutdown()
    finally:
        unit.stop()


def test_operator_confirmed_power_cycle_through_the_cli_prompt():
    unit = served("operator")
    try:
        prompts = io.StringIO()
        answers = console_ask(io.StringIO("\n\n\n\n"), prompts)
        delays = iter([0.0, 0.05, 0.0, 0.3])   # too quick the first time: asked to switch off again

        def operator(text: str) -> bool:
            time.sleep(next(delays))
            return answers(text)

        driver = unit.open_unit(ask=operator)
        try:
            aligned_heading(driver, 5.0)
            STATION_OFF_S = unit.config.power.off_s
            driver.restart()
            text = prompts.getvalue()
            assert "Switch the unit OFF" in text and "switch the unit ON" in text and "off for 0.1 s only" in text
            assert driver.power_cycles[0].source == "operator" and driver.power_cycles[0].off_s >= STATION_OFF_S
            assert unit.server.power_ons in (1, 2)   # the quick first cycle may be too short to restart the unit
            _, realigned_at = aligned(driver, 5.0)   # counted from the last power-on, not from the burst before it
            assert realigned_at - driver.powered_on_s == pytest.approx(alignment_seconds(UNIT), abs=0.15)
        finally:
            driver.shutdown()
    finally:
        unit.stop()


def test_an_operator_who_declines_stops_the_restart():
    from bench.power import PowerError

    unit = served("operator")
    try:
        driver = unit.open_unit(ask=console_ask(io.StringIO("n\n"), io.StringIO()))
        try:
            with pytest.raises(PowerError, match="declined to switch the unit off"):
                driver.restart()
            assert unit.server.powered   # nothing was switched
        finally:
            driver.shutdown()
    finally:
        unit.stop()


def test_the_simulated_unit_refuses_a_configuration_4800_baud_cannot_carry():
    config = dataclasses.replace(STATION.unit.nmea, rate_hz=10.0)
    core = SimulatedUnitCore(UNIT, SITE, Static(Rotation.identity()))
    with pytest.raises(ConfigError, match="4800 Bd carries"):
        NmeaSerialServer(core, config, baudrate=4800)
    slow = dataclasses.replace(config, rate_hz=2.0)
    server = NmeaSerialServer(core, slow, baudrate=4800)   # 2 Hz fits: served over a pty at 4800 Bd
    server.start()
    try:
        from bench.unit_drivers.nmea_driver import NmeaUnitDriver

        with NmeaUnitDriver(server.url, 4800, slow) as driver:
            assert driver.clock.sleep(1.0) >= 1.0
            assert driver.stats.cycles >= 2 and driver.stats.checksum_errors == 0
    finally:
        server.stop()


def test_a_served_nmea_station_is_reached_as_hardware_unit_and_supply(tmp_path):
    """``bench sim serve`` of sim-nmea.toml: the client station names the unit's pty and the supply's VISA
    resource; the bench opens both from that file as it would open hardware (real time, so briefly)."""
    from bench.sim.serve import ServedStation
    from bench.unit_drivers.registry import open_unit

    served_station = ServedStation(STATION)
    try:
        path = tmp_path / "client.toml"
        served_station.write_client_station(path)
        client = load_station(path)
        assert client.simulation is None and client.unit.power.resource.startswith("TCPIP0::127.0.0.1::")
        driver = open_unit(client.unit, source=path)
        try:
            assert driver.clock.sleep(0.5) >= 0.5 and driver.stats.checksum_errors == 0
            assert driver.power.identity.startswith("BENCH-SIM")    # *IDN? through pyvisa-py
        finally:
            driver.shutdown()
    finally:
        served_station.close()


def test_a_unit_slow_to_talk_after_power_on_is_not_called_silent():
    """Power back, the unit boots 5.5 s before its first sentence (longer than the 5-s silence limit): the
    driver waits up to return_s for the output to return instead of calling the unit silent."""
    from bench.power.base import PowerCycle
    from bench.unit_interface.config import PowerConfig
    from bench.unit_drivers.nmea_driver import NmeaUnitDriver

    unit = served("none")

    class SlowSupply:
        name = "slow"
        config = PowerConfig(source="scpi", return_s=10.0)

        def cycle(self, switched_off) -> PowerCycle:  # noqa: ANN001
            unit.set_power(False)
            off_at = time.time()
            switched_off(off_at)
            time.sleep(0.3)
            threading.Timer(5.5, unit.set_power, (True,)).start()   # booting: silent though powered
            return PowerCycle(self.name, off_at, time.time())

        def close(self) -> None:
            pass

    try:
        with NmeaUnitDriver(unit.server.url, STATION.unit.baudrate, STATION.unit.nmea, power=SlowSupply()) as driver:
            driver.clock.sleep(1.0)
            driver.restart()
            assert driver.power_cycles[0].off_s >= 0.3 and unit.server.power_ons == 1
            assert driver.clock.sleep(1.0) and driver.failure is None
    finally:
        unit.stop()
