"""What the simulated unit's serial side needs from the unit's core (model, sensors, motion).

The serial server (bench/sim/unit/serial_server.py) owns the line: framing, commands,
pacing, NMEA. The core owns the physics and the unit's state. The server calls the
core only from its own thread, so a core needs no locking.

Output timing rule for a core: sample ``i`` (counted from the unit's power-on, time
stamp ``round(i * 1e6 / sample_rate_hz)`` us) produces an :class:`Attitude` when
``config.attitude_due(i, fs)`` or ``config.nmea_due(i, fs)``, and a :class:`RawData`
when ``config.raw_due(i, fs)``, carrying the increments summed over the
``fs / raw_rate_hz`` samples that end at ``i`` (``period_us`` = that span). The server
decides from the time stamp which of those go out in binary and which as NMEA.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from bench.sgunit.codec import frame_size
from bench.sgunit.messages import Attitude, Calibration, Identity, RawData, Stage, StatusFlags
from bench.sgunit.nmea import encode_attitude

LINE_LOAD_LIMIT = 0.9
"""Fraction of the line (baud/10 bytes/s for 8N1) streaming may take; the rest is for replies."""

_WORST_NMEA = len(encode_attitude(Attitude(86_399_999_000, 359.999, -89.999, -179.999, (1.0, 0.0, 0.0, 0.0),
                                           int(Stage.FAULT), StatusFlags(0), -89.999)))


def _decimation(rate_hz: int, sample_rate_hz: float) -> int | None:
    """Samples per output, None when the output is off; ValueError when the rate does not divide."""
    if rate_hz == 0:
        return None
    ratio = sample_rate_hz / rate_hz
    if rate_hz < 0 or ratio < 1 or abs(ratio - round(ratio)) > 1e-9:
        raise ValueError(f"output rate {rate_hz} Hz does not divide the sample rate {sample_rate_hz:g} Hz")
    return round(ratio)


@dataclass(frozen=True, slots=True)
class OutputConfig:
    """Output rates in Hz (0 = off); each must divide the unit's sample rate."""

    attitude_rate_hz: int = 10
    raw_rate_hz: int = 0
    nmea_rate_hz: int = 0

    @property
    def streaming(self) -> bool:
        return bool(self.attitude_rate_hz or self.raw_rate_hz or self.nmea_rate_hz)

    def check(self, sample_rate_hz: float) -> None:
        """Raise ValueError unless every rate divides ``sample_rate_hz``."""
        for rate in (self.attitude_rate_hz, self.raw_rate_hz, self.nmea_rate_hz):
            _decimation(rate, sample_rate_hz)

    def bytes_per_second(self) -> float:
        """Line load of the streaming output (NMEA counted at its longest sentence pair)."""
        return (self.attitude_rate_hz * frame_size(Attitude) + self.raw_rate_hz * frame_size(RawData)
                + self.nmea_rate_hz * _WORST_NMEA)

    def fits(self, baudrate: int) -> bool:
        return self.bytes_per_second() <= LINE_LOAD_LIMIT * baudrate / 10.0

    def decimations(self, sample_rate_hz: float) -> tuple[int | None, int | None, int | None]:
        """Samples per attitude, raw and NMEA output (None: off): for loops that test every sample."""
        return (_decimation(self.attitude_rate_hz, sample_rate_hz), _decimation(self.raw_rate_hz, sample_rate_hz),
                _decimation(self.nmea_rate_hz, sample_rate_hz))

    def attitude_due(self, sample_index: int, sample_rate_hz: float) -> bool:
        return _due(self.attitude_rate_hz, sample_index, sample_rate_hz)

    def raw_due(self, sample_index: int, sample_rate_hz: float) -> bool:
        return _due(self.raw_rate_hz, sample_index, sample_rate_hz)

    def nmea_due(self, sample_index: int, sample_rate_hz: float) -> bool:
        return _due(self.nmea_rate_hz, sample_index, sample_rate_hz)


def _due(rate_hz: int, sample_index: int, sample_rate_hz: float) -> bool:
    every = _decimation(rate_hz, sample_rate_hz)
    return every is not None and sample_index % every == 0


@runtime_checkable
class UnitCore(Protocol):
    """The simulated SG unit behind its serial port."""

    sample_rate_hz: float
    """Sensor sample rate, Hz; output rates must divide it."""
    block_s: float
    """Unit seconds one :meth:`advance` covers (e.g. 0.1): the server's pacing step."""

    def identity(self) -> Identity:
        """Serial number, model, firmware, the stored calibration's version, sample rate."""
        ...

    def advance(self) -> list[Attitude | RawData]:
        """Run the next ``block_s`` of unit time; return the messages due in it, in time order."""
        ...

    def restart(self) -> None:
        """A power cycle as the sensors see it: new turn-on biases, algorithm back to the start,
        coefficients reloaded from non-volatile memory. The unit's time stamp keeps counting."""
        ...

    def start_alignment(self) -> None:
        """Begin (or restart) the alignment from the current state."""
        ...

    def read_calibration(self) -> Calibration:
        """The coefficients in use now (written or stored), with the stored version."""
        ...

    def write_calibration(self, calibration: Calibration) -> None:
        """Use these coefficients from the next sample; not persistent until stored."""
        ...

    def store_calibration(self) -> None:
        """Persist the coefficients in use (the simulated non-volatile memory, a file) and
        increment the calibration version. Raise OSError if the memory cannot be written."""
        ...

    def set_output(self, config: OutputConfig) -> None:
        """Produce messages per ``config`` from now on. The server has checked the rates against
        the sample rate and the line; raise ValueError to refuse a rate this core cannot produce
        (e.g. attitude faster than its computer updates): the bench then gets NAK BAD_PARAMETER."""
        ...
