"""A simulated unit that talks only IEC 61162-1 (NMEA 0183): the same model, another kind of unit.

It sends the station's configured sentences (HDT or THS with its mode, ``$PASHR``, ROT) at the
configured rate and baud rate, takes no commands (every byte sent to it is ignored, as a talk-only
heading device's input is), and restarts only when its power is switched off and on again
(:meth:`NmeaSerialServer.set_power`, driven by the simulated SCPI supply or the operator's switch).
While it is off nothing is sent and its time stands still. THS mode: ``A`` once the unit is
OPERATIONAL, ``V`` (not valid) while it aligns.
"""

from __future__ import annotations

import math
import threading

from bench.checked_toml import ConfigError
from bench.sgunit import nmea
from bench.sgunit.messages import Attitude, Message, RawData, Stage
from bench.sim.unit.core_interface import OutputConfig, UnitCore
from bench.sim.unit.serial_server import SerialServer
from bench.unit_interface.config import NmeaConfig
from bench.unit_interface.nmea_sentences import line_load

TALKER = "HE"
"""Talker ID of a north-seeking gyrocompass."""


class NmeaSerialServer(SerialServer):
    def __init__(self, core: UnitCore, config: NmeaConfig, *, baudrate: int, transport: str = "pty",
                 speed: float | None = None, port: int = 0, keep_sent: bool = False) -> None:
        rate = config.rate_hz
        if rate != round(rate) or core.sample_rate_hz % round(rate):
            raise ConfigError("unit", "rate_hz", f"for the simulated unit a whole rate dividing its sample rate "
                              f"{core.sample_rate_hz:g} Hz", rate)
        if config.attitude_sentence not in ("none", "PASHR"):
            raise ConfigError("unit", "attitude_sentence", "'PASHR' or 'none' for the simulated unit",
                              config.attitude_sentence)
        load = line_load(rate, config.heading_sentence, config.attitude_sentence, config.rate_of_turn)
        if load > baudrate / 10.0:
            raise ConfigError("unit", "rate_hz", f"a rate {baudrate} Bd carries ({baudrate / 10:.0f} bytes/s; "
                              f"the sentences need up to {load:.0f})", rate)
        super().__init__(core, transport=transport, baudrate=baudrate, speed=speed,
                         output=OutputConfig(attitude_rate_hz=0, raw_rate_hz=0, nmea_rate_hz=round(rate)),
                         port=port, keep_sent=keep_sent)
        self.config = config
        self.powered = True
        self.power_ons = 0
        self._power_on_requested = threading.Event()
        self._previous: Attitude | None = None

    @property
    def serving(self) -> bool:
        """Running, sending and powered: a unit switched off leaves its table's clock to the station."""
        return self.powered and super().serving

    def set_power(self, on: bool) -> None:
        """The unit's supply: off silences it at once (its time stops); on starts it again from power-on."""
        if on and not self.powered:
            self._power_on_requested.set()  # the core restarts on the server's own thread
        elif not on:
            self._power_on_requested.clear()
            self.pause()
        self.powered = on

    def _service(self, timeout: float) -> None:
        if self._power_on_requested.is_set():
            self._power_on_requested.clear()
            self.core.restart()
            self.power_ons += 1
            self._previous = None
            self.resume()
        super()._service(timeout)

    def _handle(self, client: int, sequence: int | None, message: Message) -> None:
        """A talk-only unit: what the bench sends is ignored."""

    def _encode_block(self, messages: list[Attitude | RawData]) -> bytes:
        out = bytearray()
        fs = self.core.sample_rate_hz
        for message in messages:
            if isinstance(message, Attitude) and self._output.nmea_due(round(message.time_us * fs / 1e6), fs):
                out += self._sentences(message)
        return bytes(out)

    def _sentences(self, att: Attitude) -> bytes:
        c = self.config
        heading = nmea.heading_field(att.heading_deg)
        if c.heading_sentence == "THS":
            mode = "A" if att.stage == Stage.OPERATIONAL else "V"
            out = nmea.sentence(f"{TALKER}THS,{heading},{mode}")
        else:
            out = nmea.sentence(f"{TALKER}HDT,{heading},T")
        if c.attitude_sentence == "PASHR":
            out += nmea.pashr(att)
        if c.rate_of_turn:
            out += nmea.sentence(f"{TALKER}ROT,{self._rate_of_turn(att):.3f},A")
        self._previous = att
        return out

    def _rate_of_turn(self, att: Attitude) -> float:
        """deg/min from the heading change since the last cycle (positive: bow to starboard)."""
        previous = self._previous
        if previous is None or att.time_us <= previous.time_us:
            return 0.0
        change = math.remainder(att.heading_deg - previous.heading_deg, 360.0)
        return change / ((att.time_us - previous.time_us) * 1e-6) * 60.0
