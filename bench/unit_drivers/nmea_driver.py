"""The driver of a unit that talks only IEC 61162-1 (NMEA 0183): the campaign's unit interface on it.

It presents what :class:`bench.sgunit.driver.UnitDriver` presents to a procedure (``identity()``,
``clock``, ``subscribe([Attitude])``, ``restart()``, ``set_output()``, ``capabilities`` …) so the
campaign code needs no change: each output cycle becomes one :class:`Attitude` message.

* A cycle is one attitude sentence (``$PASHR`` …) when one is configured, else one heading sentence
  (HDT/THS); heading from HDT/THS of the same cycle (else from the attitude sentence), pitch and roll
  from the attitude sentence (NaN without one). THS mode ``A`` is the only valid heading: any other
  mode, an empty field or an HDT-only unit within ``alignment_s`` of power-on gives stage
  COARSE_ALIGNMENT without ALIGNED ("not valid" = not aligned).
* Data time: ``cycles`` counts output cycles at the configured rate (the n-th cycle is n / rate s:
  a simulated unit faster than real time); ``reception`` does the same but adds the cycles a gap in
  reception shows to be missing (hardware, 1x real time), minus nothing for latency: the time stamp is
  the reception time less ``latency_ms``, the line's stated latency, on the cycle grid.
* Checksums are required; a sentence with a wrong or missing one is counted in ``stats`` and never
  used, as is one whose fields do not decode, and one longer than IEC 61162-1's 82 characters (counted
  as overlong: receivers' proprietary sentences often are). Every byte received is recorded (``record_to``).
* What the device sends is counted by address (``stats.seen``): a device that sends none of the
  configured sentences is named with what it does send when a wait for unit time runs out.
* ``restart()`` power-cycles through the configured power source and waits for the output to return: the
  first cycle received after the earliest power-on the source names, and after a silence
  (``POWER_ON_GAP``), is the power-on's first (stale cycles still in the line's buffers come in one
  burst); its data time is ``powered_on_s``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import pynmea2
import serial

from bench.physics import attitude as att
from bench.sgunit.driver import MIN_SILENCE_WALL_S
from bench.sgunit.errors import UnitDisconnected, UnitError, UnitSilent, UnitTimeout
from bench.sgunit.link import READ_CHUNK, SerialLink
from bench.sgunit.messages import Attitude, Identity, NmeaSentence, Stage, StatusFlags
from bench.unit_interface.base import UnitDriverABC
from bench.unit_interface.capabilities import Capability, MissingCapability
from bench.unit_interface.config import NmeaConfig
from bench.unit_interface.nmea_sentences import (
    MAX_LINE, MAX_SENTENCE, Heading, PitchRoll, RateOfTurn, address, checksum_ok, decode, sentence_kind,
)
from bench.power import PowerCycle, PowerSource

PROTOCOL = "nmea"

POWER_ON_GAP = 0.8
"""The first cycle after a power-on follows a silence of at least this part of ``off_s``: the stale cycles a
line's buffers still hold at the switch-off come in one burst (an operator's switch-off is confirmed only
after it happened, so the burst may come after the confirmation). Once the source says power is back, the
next cycle counts whatever the silence (an operator whose hand was quicker than the confirmations)."""


def nmea_capabilities(config: NmeaConfig, powered: bool) -> frozenset[str]:
    """Attitude when an attitude sentence is configured, power cycles with a power source; never raw data,
    calibration, restart or alignment on command, attitude rate or identity from the unit."""
    caps = {Capability.ATTITUDE} if config.attitude_sentence != "none" else set()
    if powered:
        caps.add(Capability.POWER_CYCLE)
    return frozenset(caps)


@dataclass(slots=True)
class NmeaStats:
    bytes_received: int = 0
    sentences: int = 0
    """Checksum-valid sentences."""
    checksum_errors: int = 0
    """Lines refused: wrong or missing checksum."""
    overlong: int = 0
    """Sentences longer than 82 characters (good checksum, or too long to check): counted, not used."""
    undecodable: int = 0
    """Checksum-valid sentences of a known kind whose fields did not decode (not used)."""
    ignored: int = 0
    """Checksum-valid sentences of other kinds."""
    cycles: int = 0
    missed_cycles: int = 0
    """Cycles a reception gap showed to be missing (``reception`` data time)."""
    not_valid: int = 0
    """Cycles whose heading was not valid (THS mode other than A, empty field)."""
    seen: dict[str, int] = field(default_factory=dict)
    """Checksum-valid sentences by address (``GPGGA``: 12), overlong ones included: what the device sends."""


@dataclass(slots=True)
class RateOfTurnMessage:
    """ROT: rate of turn, deg/min (negative: bow to port), at the data time of its cycle."""

    time_us: int
    rate_deg_min: float
    valid: bool

    @property
    def time_s(self) -> float:
        return self.time_us * 1e-6


class NmeaUnitDriver(SerialLink, UnitDriverABC):
    """One NMEA-only unit on one port."""

    protocol = PROTOCOL

    def __init__(self, url: str, baudrate: int, config: NmeaConfig, *, power: PowerSource | None = None,
                 record_to: str | Path | None = None, silence_s: float = 5.0, clock_watchdog_s: float = 5.0) -> None:
        super().__init__(url, baudrate, record_to=record_to, clock_watchdog_s=clock_watchdog_s)
        self.config = config
        self.power = power
        self.silence_s = silence_s
        self.stats = NmeaStats()
        self.power_cycles: list[PowerCycle] = []
        """Every power cycle of this session, with the time the unit was off."""
        self.capabilities = nmea_capabilities(config, power is not None)
        self._line = bytearray()
        self._heading: Heading | None = None
        self._pitch_roll: PitchRoll | None = None
        self._cycle_wall: float | None = None
        self._power_on_cycle: int | None = None
        """Cycle count at the first cycle after this session's last power-on; None: powered on before the
        session (taken as aligned, as far as ``alignment_s`` goes)."""
        self._power_on_after: float | None = None
        """While a power cycle is under way: the wall time (time.time()) before which no cycle received can
        be from after its power-on (inf until the source says the unit is off)."""
        self._power_on_gap_s = 0.0
        """The silence before a cycle that makes it the power-on's first (see POWER_ON_GAP)."""
        self.powered_on_s: float | None = None
        """Data time of the first cycle after the last power-on by this session (None: none yet)."""
        self._powered_off = False
        self._last_sentence = time.monotonic()
        self.clock.explain_silence = self.why_no_unit_time

    # -- lifecycle -----------------------------------------------------------------
    reader_name = "nmea-reader"

    def _opened(self) -> None:
        self._last_sentence = time.monotonic()

    def shutdown(self) -> None:
        super().shutdown()
        if self.power is not None:
            self.power.close()

    # -- the campaign's unit interface ----------------------------------------------------
    def identity(self) -> Identity:
        """From the station file: an NMEA unit cannot say who it is."""
        c = self.config
        return Identity(c.serial_number, c.model, c.firmware, 0, c.rate_hz, protocol_version=0)

    def ensure_streaming(self, wait_s: float = 1.0) -> None:
        """Nothing to ask: a talk-only unit sends what it is configured to send."""

    def catch_up(self) -> float:
        """The newest unit time read: a talk-only unit cannot be asked, and one that talks in real time is
        only the line's latency ahead of its reader."""
        return self.clock.now() or 0.0

    def set_output(self, attitude_rate_hz: int = 0, raw_rate_hz: int = 0, nmea_rate_hz: int = 0) -> None:
        """The unit's output cannot be commanded: accepted only when it asks for what the unit sends anyway."""
        if raw_rate_hz:
            raise MissingCapability("raw data output", {Capability.RAW_DATA}, PROTOCOL)
        if attitude_rate_hz and not math.isclose(attitude_rate_hz, self.config.rate_hz):
            raise MissingCapability(f"attitude at {attitude_rate_hz} Hz (the unit sends {self.config.rate_hz:g} Hz)",
                                    {Capability.ATTITUDE_RATE}, PROTOCOL)

    def restart(self) -> None:
        """A power cycle through the power source; returns once the unit's output is back."""
        if self.power is None:
            raise MissingCapability("restart", {Capability.POWER_CYCLE}, PROTOCOL)
        self._powered_off = True  # no silence alarm until the output is back (or return_s has passed)
        # Output from before the switch-off may still be in the line's buffers (a pty holds ~200 cycles):
        # the source says when power may be back at the earliest, and no cycle received sooner is new.
        self._power_on_after, self._power_on_gap_s = math.inf, POWER_ON_GAP * self.power.config.off_s
        try:
            try:
                cycle = self.power.cycle(self._switched_off)
            except BaseException:
                self._power_on_after = None  # not cycled (or not known to be)
                raise
            if self._power_on_after is not None:  # not seen yet: the next cycle, now that power is back
                self._power_on_after, self._power_on_gap_s = min(self._power_on_after, cycle.on_at), 0.0
            deadline = time.monotonic() + self.power.config.return_s
            while self._power_on_after is not None:
                self.check()
                if time.monotonic() > deadline:
                    raise UnitTimeout(f"the unit's output did not return within {self.power.config.return_s:g} s "
                                      f"after power came back")
                time.sleep(0.01)
        finally:
            self._last_sentence = time.monotonic()
            self._powered_off = False
            self._power_on_after = None  # a unit that did not come back: no later cycle is taken for its power-on
        self.power_cycles.append(cycle)

    def _switched_off(self, earliest_on: float) -> None:
        self._power_on_after = earliest_on

    def read_calibration(self):  # noqa: ANN201
        raise MissingCapability("reading the unit's coefficients", {Capability.CALIBRATION}, PROTOCOL)

    def write_calibration(self, calibration: object) -> None:
        raise MissingCapability("writing coefficients", {Capability.CALIBRATION}, PROTOCOL)

    def store_calibration(self) -> None:
        raise MissingCapability("storing coefficients", {Capability.CALIBRATION}, PROTOCOL)

    def start_alignment(self) -> None:
        raise MissingCapability("a new alignment on command", {Capability.ALIGNMENT_COMMAND}, PROTOCOL)

    # -- reader thread -------------------------------------------------------------
    def _read_loop(self, port: serial.SerialBase) -> None:
        try:
            while not self._stop.is_set():
                waiting = port.in_waiting
                data = port.read(waiting if waiting > 1 else READ_CHUNK)
                if data:
                    if self.recorder is not None:
                        self.recorder.write(data)
                    self.feed(data)
                silent = time.monotonic() - self._last_sentence
                if not self._powered_off and silent > max(self.silence_s, MIN_SILENCE_WALL_S):
                    raise UnitSilent(f"the NMEA unit on {self.url} sent no valid sentence for {silent:.1f} s: "
                                     f"check power and cable")
        except UnitError as exc:  # silent, or its recording failed (a full disk)
            self._fail(exc)
        except (serial.SerialException, OSError) as exc:
            if not self._stop.is_set():
                self._fail(UnitDisconnected(f"the unit's port {self.url} went away: {exc}"))

    def feed(self, data: bytes) -> None:
        """Bytes from the line, in any chunking (also used to replay a recording)."""
        self.stats.bytes_received += len(data)
        for byte in data:
            if byte == 0x0A:
                self._line_done(bytes(self._line).rstrip(b"\r"))
                self._line.clear()
            elif len(self._line) <= MAX_LINE:
                self._line.append(byte)
            # a longer line is no sentence: its bytes are dropped until the next LF, and it is counted below

    def _line_done(self, raw: bytes) -> None:
        if not raw:
            return
        if len(raw) > MAX_LINE:
            self.stats.overlong += 1
            return
        try:
            line = raw.decode("ascii")
        except UnicodeDecodeError:
            self.stats.checksum_errors += 1
            return
        start = max(line.rfind("$"), line.rfind("!"))
        if start < 0 or not checksum_ok(line[start:]):
            self.stats.checksum_errors += 1
            return
        line = line[start:]
        name = address(line)
        self.stats.seen[name] = self.stats.seen.get(name, 0) + 1
        self._last_sentence = time.monotonic()
        if len(line) + 2 > MAX_SENTENCE:  # CR LF included
            self.stats.overlong += 1
            return
        self.stats.sentences += 1
        self._publish(NmeaSentence(line))
        kind = sentence_kind(line)
        if not kind:
            self.stats.ignored += 1
            return
        try:
            content = decode(line)
        except (ValueError, TypeError, AttributeError, pynmea2.ParseError):
            self.stats.undecodable += 1
            return
        c = self.config
        if isinstance(content, Heading):
            if kind != c.heading_sentence:
                self.stats.ignored += 1
                return
            self._heading = content
            if c.attitude_sentence == "none":
                self._cycle(content, None)
        elif isinstance(content, PitchRoll):
            if kind != c.attitude_sentence:
                self.stats.ignored += 1
                return
            heading, self._heading = self._heading, None  # a heading sentence counts for one cycle only
            self._cycle(heading, content)
        elif isinstance(content, RateOfTurn):
            self._publish(RateOfTurnMessage(self._time_us(), content.rate_deg_min, content.valid))

    def why_no_unit_time(self) -> str:
        """Why no cycle comes, when sentences do: the configured ones named with what the device sends."""
        c, seen = self.config, self.stats.seen
        configured = [c.heading_sentence] + ([] if c.attitude_sentence == "none" else [c.attitude_sentence])
        if self.stats.cycles or not seen:
            return ""
        sent = ", ".join(f"{name} x{count}" for name, count in sorted(seen.items(), key=lambda kv: -kv[1]))
        keys = "unit.heading_sentence" + ("" if c.attitude_sentence == "none" else " and unit.attitude_sentence")
        return (f"the NMEA device on {self.url} sends none of the configured sentences ({' or '.join(configured)}, "
                f"station keys {keys}): it sends {sent}. Set the device to send {configured[0]}, or the station "
                f"file to a sentence it sends (docs/units.md)")

    def _time_us(self) -> int:
        return round(self.stats.cycles * 1e6 / self.config.rate_hz)

    def _cycle(self, heading: Heading | None, pitch_roll: PitchRoll | None) -> None:
        c = self.config
        now = time.monotonic() - c.latency_ms * 1e-3
        power_on = self._power_on_after is not None and time.time() >= self._power_on_after and (
            self._cycle_wall is None or now - self._cycle_wall >= self._power_on_gap_s)
        step = 1
        if c.data_time == "reception" and self._cycle_wall is not None and not power_on:
            step = max(1, round((now - self._cycle_wall) * c.rate_hz))  # the time off is no missed cycles
            self.stats.missed_cycles += step - 1
        self._cycle_wall = now
        self.stats.cycles += step
        if power_on:
            self._power_on_cycle, self._power_on_after = self.stats.cycles, None
            self.powered_on_s = self._time_us() * 1e-6
        if heading is not None and heading.heading_deg is not None:
            heading_deg, valid = heading.heading_deg, heading.valid
        elif pitch_roll is not None and pitch_roll.heading_deg is not None and c.heading_sentence == "HDT":
            heading_deg, valid = pitch_roll.heading_deg, True  # the attitude sentence's own heading
        else:
            heading_deg, valid = 0.0, False
        since_power_on = (math.inf if self._power_on_cycle is None
                          else (self.stats.cycles - self._power_on_cycle) / c.rate_hz)
        aligned = valid and since_power_on >= c.alignment_s
        if not valid:
            self.stats.not_valid += 1
        pitch = pitch_roll.pitch_deg if pitch_roll is not None else math.nan
        roll = pitch_roll.roll_deg if pitch_roll is not None else math.nan
        flags = StatusFlags(0)
        if aligned:
            flags |= StatusFlags.ALIGNED
        if pitch_roll is not None and valid:
            flags |= StatusFlags.ATTITUDE_VALID
        quaternion = (att.from_euler(math.radians(heading_deg), math.radians(pitch), math.radians(roll))
                      if pitch_roll is not None else (math.nan,) * 4)
        time_us = self._time_us()
        message = Attitude(time_us, heading_deg, pitch, roll, quaternion,  # type: ignore[arg-type]
                           int(Stage.OPERATIONAL if aligned else Stage.COARSE_ALIGNMENT), flags, math.nan)
        self.clock.update(time_us)
        self._publish(message)
