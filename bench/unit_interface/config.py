"""The station file's ``[unit]`` keys of every driver and its ``[power]`` table, checked.

The station loader calls :func:`unit_link` for its ``[unit]`` and ``[power]``; the result is a
:class:`UnitConfig`: the :class:`UnitLink` (port, baud rate) with the protocol, the NMEA unit's
description and the power source. Keys are documented in docs/units.md and
fixtures/stations/README.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from bench.checked_toml import Table
from bench.unit_interface.nmea_sentences import ATTITUDE_SENTENCES, HEADING_SENTENCES, line_load

PROTOCOLS = ("sg-binary", "nmea")
POWER_SOURCES = ("none", "scpi", "operator")
DATA_TIMES = ("cycles", "reception")
LINE_LOAD_LIMIT = 1.0
"""A talk-only NMEA line may be filled (the bench sends nothing on it); the binary protocol keeps 10 %
for replies (docs/sg-protocol.md 6.4)."""


@dataclass(frozen=True)
class UnitLink:
    """Where the unit's serial line is: what a simulated unit's server needs of the station file."""

    port: str | None
    baudrate: int


@dataclass(frozen=True)
class PowerConfig:
    """How the bench switches the unit's power (run-to-run with a unit that cannot restart on command)."""

    source: str = "none"
    resource: str = ""
    """VISA resource string of the SCPI supply, e.g. ``TCPIP0::192.168.0.20::5025::SOCKET``."""
    channel: int = 1
    off_command: str = "OUTP OFF"
    on_command: str = "OUTP ON"
    select_command: str = "INST:NSEL {channel}"
    """Sent before each switch ('' for a one-channel supply); ``{channel}`` is replaced."""
    timeout_s: float = 5.0
    """An answer from the supply takes at most this long (wall)."""
    off_s: float = 5.0
    """Wall seconds the unit stays off (a supply; the operator's own off time is recorded)."""
    return_s: float = 120.0
    """Wall seconds within which the unit's output must return after power is back."""


@dataclass(frozen=True)
class NmeaConfig:
    """What an NMEA-only unit sends and who it is (it cannot say)."""

    serial_number: str
    model: str
    firmware: str
    rate_hz: float
    heading_sentence: str
    attitude_sentence: str
    rate_of_turn: bool
    data_time: str
    latency_ms: float
    alignment_s: float


@dataclass(frozen=True)
class UnitConfig(UnitLink):
    protocol: str = "sg-binary"
    nmea: NmeaConfig | None = None
    power: PowerConfig = field(default_factory=PowerConfig)


def unit_link(unit: Table, power: Table, simulated: bool) -> UnitConfig:
    """``[unit]`` and ``[power]`` of a station file; the port may be absent on a simulated station."""
    protocol = unit.str("protocol", "sg-binary", choices=PROTOCOLS)
    port = unit.str("port") if unit.has("port") else None  # a table-only command needs none (bench/backends)
    baudrate = unit.int("baudrate", 921600 if protocol == "sg-binary" else 4800, minimum=1200)
    nmea = _nmea(unit, baudrate, simulated) if protocol == "nmea" else None
    return UnitConfig(port, baudrate, protocol, nmea, _power(power, simulated))


def _nmea(t: Table, baudrate: int, simulated: bool) -> NmeaConfig:
    rate = t.float("rate_hz", 1.0, minimum=0.01, maximum=100.0)
    heading = t.str("heading_sentence", "HDT", choices=tuple(HEADING_SENTENCES))
    attitude = t.str("attitude_sentence", "none", choices=("none", *ATTITUDE_SENTENCES))
    rot = t.bool("rate_of_turn", False)
    load = line_load(rate, heading, attitude, rot)
    if load > LINE_LOAD_LIMIT * baudrate / 10.0:
        raise t.error("rate_hz", f"a rate the line carries: {heading}{'+' + attitude if attitude != 'none' else ''}"
                      f"{'+ROT' if rot else ''} at {rate:g} Hz needs up to {load:.0f} bytes/s, "
                      f"{baudrate} Bd carries {baudrate / 10:.0f}", rate)
    serial = t.str("serial_number")
    if not serial.isascii() or not 0 < len(serial) <= 16 or not serial.isprintable():
        raise t.error("serial_number", "1 to 16 printable ASCII characters", serial)
    return NmeaConfig(
        serial_number=serial,
        model=t.str("model", "NMEA unit"),
        firmware=t.str("firmware", ""),
        rate_hz=rate,
        heading_sentence=heading,
        attitude_sentence=attitude,
        rate_of_turn=rot,
        data_time=t.str("data_time", "cycles" if simulated else "reception", choices=DATA_TIMES),
        latency_ms=t.float("latency_ms", 0.0, minimum=0.0, maximum=10_000.0),
        alignment_s=t.float("alignment_s", 0.0, minimum=0.0),
    )


def _power(t: Table, simulated: bool) -> PowerConfig:
    """A simulated station's SCPI supply is simulated too: its resource is the simulation's (no key)."""
    d = PowerConfig()
    source = t.str("source", "none", choices=POWER_SOURCES)
    config = PowerConfig(
        source=source,
        resource=t.str("resource") if source == "scpi" and not simulated else t.str("resource", ""),
        channel=t.int("channel", d.channel, minimum=1, maximum=64),
        off_command=t.str("off_command", d.off_command),
        on_command=t.str("on_command", d.on_command),
        select_command=t.str("select_command", d.select_command),
        timeout_s=t.float("timeout_s", d.timeout_s, minimum=0.1, maximum=60.0),
        off_s=t.float("off_s", d.off_s, minimum=0.0, maximum=3600.0),
        return_s=t.float("return_s", d.return_s, minimum=1.0, maximum=86_400.0),
    )
    for key in ("off_command", "on_command", "select_command"):
        text = getattr(config, key)
        try:
            text.format(channel=config.channel)
        except (KeyError, IndexError, ValueError):
            raise t.error(key, "an SCPI command, '{channel}' the only placeholder", text) from None
        if "\n" in text or "\r" in text:
            raise t.error(key, "one command line (no line breaks)", text)
    return config
