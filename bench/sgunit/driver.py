"""The bench's driver for the SG unit: any pyserial URL, a reader thread, commands with ACK/NAK.

The reader owns the port's input: it records every chunk, parses it, feeds the data
clock and hands messages to subscribers. Commands are written from the caller's thread
and wait for the reader to see their ACK or NAK. A port that fails or a unit that
falls silent becomes one :class:`UnitError` that every waiter receives; ``reconnect``
opens the port again. Silence is judged in unit time: ``silence_s`` unit seconds without a
valid frame, converted to wall time at the speed the unit's data has been arriving (1x on
hardware, many times that on an unthrottled simulated unit), with a floor against jitter.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path

import serial

from bench.checked_toml import ConfigError
from bench.sgunit.codec import FrameEncoder, message_type
from bench.sgunit.errors import UnitDisconnected, UnitError, UnitRefused, UnitSilent, UnitTimeout
from bench.sgunit.messages import (
    Ack, Attitude, Calibration, GetIdentity, Identity, Message, MsgType, Nak, NakReason, NmeaSentence, RawData,
    ReadCalibration, Restart, SetOutput, StartAlignment, StoreCalibration, WriteCalibration,
)
from bench.sgunit.parser import FrameParser, ParserStats
from bench.sgunit.link import READ_CHUNK, READ_TIMEOUT_S, SerialLink, Subscription
from bench.sgunit.recorder import TO_UNIT
from bench.unit_interface.base import UnitDriverABC
from bench.unit_interface.capabilities import Capability

MIN_SILENCE_WALL_S = 5.0
"""Floor of the wall-clock silence limit on a unit running faster than real time (a simulated one):
below it scheduling jitter, or a simulated station held back on a loaded machine (a CI runner, a
GUI plotting), would trip it. 1 s was seen to trip with four simulations on two cores."""
FAST_UNIT_SPEED = 2.0
"""Above this many unit seconds per wall second a unit is simulated; hardware runs at 1x."""
_SPEED_WINDOW_S = 0.25
IDLE_EXPIRY_S = 1.0
"""Wall seconds of an idle line after which an incomplete frame is given up while a reply is awaited
(docs/sg-protocol.md 2.3): far above any gap inside a frame on a working line (and a simulated unit
held back on a loaded machine), below the 2-s command time-out, so a reply behind a header that
promised bytes that never came is still taken in time. Without a command waiting, the stream's next
bytes settle the candidate (its CRC fails, the parser resynchronises): nothing is given up early."""
BUSY_RETRY_S = 0.1
"""Pause before a command refused with NAK BUSY is sent again (until the command time-out)."""
DEFAULT_ATTITUDE_RATE_HZ = 10
"""The document's power-on default output (section 6.4), asked for from a unit that sends nothing."""
_STREAMING = (Attitude, RawData, NmeaSentence)


__all__ = ["READ_CHUNK", "READ_TIMEOUT_S", "Subscription", "UnitDriver"]


class UnitDriver(SerialLink, UnitDriverABC):
    """One SG unit on one port. Use as a context manager, or ``open()``/``close()``."""

    protocol = "sg-binary"
    capabilities = frozenset(Capability.ALL)
    """Everything docs/sg-protocol.md offers (bench/unit_interface: procedures ask for capabilities)."""

    def __init__(self, url: str, baudrate: int, *, record_to: str | Path | None = None,
                 silence_s: float = 1.0, command_timeout_s: float = 2.0, clock_watchdog_s: float = 5.0) -> None:
        if baudrate <= 0:
            raise ConfigError("unit", "baudrate", "a positive baud rate", baudrate)
        if silence_s <= 0 or command_timeout_s <= 0:
            raise ConfigError("unit", "timeouts", "positive durations", (silence_s, command_timeout_s))
        super().__init__(url, baudrate, record_to=record_to, clock_watchdog_s=clock_watchdog_s,
                         write_timeout_s=command_timeout_s)
        self.silence_s = silence_s
        self.command_timeout_s = command_timeout_s
        self.parser = FrameParser()
        self._encoder = FrameEncoder()
        self._write_lock = threading.Lock()
        self._replies: dict[int, Ack | Nak] = {}
        self._data_replies: dict[type, Message] = {}
        self._armed = False
        self._awaiting = 0
        """Commands waiting for their reply (the reader may then give up a truncated frame)."""
        self._last_frame = time.monotonic()
        self._speed = 1.0
        """Observed unit seconds per wall second (1 until measured; never below 1)."""
        self._speed_ref: tuple[float, int] | None = None

    # -- lifecycle -----------------------------------------------------------------
    reader_name = "sgunit-reader"

    def _opened(self) -> None:
        self.parser.reset_sequence()
        self._last_frame = time.monotonic()
        self._speed, self._speed_ref = 1.0, None

    def reconnect(self, timeout_s: float = 5.0) -> None:
        """Close and reopen the port, retrying until ``timeout_s`` (a unit may take time to come back)."""
        self.close()
        deadline = time.monotonic() + timeout_s
        while True:
            try:
                self.open()
                return
            except UnitDisconnected:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.1)

    @property
    def stats(self) -> ParserStats:
        return self.parser.stats

    # -- commands ------------------------------------------------------------------
    def command(self, message: Message, timeout_s: float | None = None) -> None:
        """Send a command and wait for its ACK; NAK raises :class:`UnitRefused`. NAK BUSY (the unit cannot
        take the command now, section 5.6) is retried every BUSY_RETRY_S until the command time-out."""
        wait = self.command_timeout_s if timeout_s is None else timeout_s
        deadline = time.monotonic() + wait
        while True:
            try:
                return self._command_once(message, max(deadline - time.monotonic(), 0.05))
            except UnitRefused as exc:
                if exc.reason != NakReason.BUSY or time.monotonic() + BUSY_RETRY_S > deadline:
                    raise
            time.sleep(BUSY_RETRY_S)

    def ensure_streaming(self, wait_s: float = 1.0) -> None:
        """Ask a unit that sends no time-stamped output within ``wait_s`` (silent by default, or left
        silent by a previous session) for the document's default attitude output."""
        deadline = time.monotonic() + wait_s
        while self.clock.now() is None and time.monotonic() < deadline:
            self.check()
            time.sleep(0.02)
        if self.clock.now() is None:
            self.set_output(attitude_rate_hz=DEFAULT_ATTITUDE_RATE_HZ)

    def _command_once(self, message: Message, wait: float) -> None:
        self.check()
        port = self._serial
        if port is None:
            raise UnitDisconnected(f"the unit's port {self.url!r} is not open")
        with self._write_lock:
            seq, frame = self._encoder.encode(message)
            with self._cond:
                self._replies.pop(seq, None)
            try:
                port.write(frame)
            except (serial.SerialException, OSError) as exc:
                raise UnitDisconnected(f"the unit's port {self.url} went away (writing to it failed: {exc})") from None
            if self.recorder is not None:
                self.recorder.write(frame, TO_UNIT)
        name = MsgType(message_type(message)).name
        deadline = time.monotonic() + wait
        with self._cond:
            self._awaiting += 1
            try:
                while seq not in self._replies:
                    self.check()
                    remaining = deadline - time.monotonic()
                    if remaining <= 0:
                        raise UnitTimeout(f"unit did not answer {name} within {wait:.1f} s")
                    self._cond.wait(min(remaining, 0.05))
                reply = self._replies.pop(seq)
            finally:
                self._awaiting -= 1
        if isinstance(reply, Nak):
            raise UnitRefused(name, reply.reason)
        if isinstance(message, SetOutput):
            self._armed = bool(message.attitude_rate_hz or message.raw_rate_hz or message.nmea_rate_hz)

    def _query(self, message: Message, reply_cls: type) -> Message:
        with self._cond:
            self._data_replies.pop(reply_cls, None)
        self.command(message)
        with self._cond:
            reply = self._data_replies.pop(reply_cls, None)
        if reply is None:
            raise UnitError(f"unit acknowledged {type(message).__name__} without sending {reply_cls.__name__}")
        return reply

    def identity(self) -> Identity:
        return self._query(GetIdentity(), Identity)  # type: ignore[return-value]

    def catch_up(self) -> float:
        """The unit time once everything the unit sent before now has been read, s.

        The line is in order and a reply follows the data sent before it, so a query's round trip brings the
        bench's view of unit time up to the unit's own. A simulated unit may run seconds of unit time ahead of
        its reader (what the pty buffers); a wait "from now" after the table settles must not start earlier.
        """
        self.identity()
        return self.clock.now() or 0.0

    def read_calibration(self) -> Calibration:
        return self._query(ReadCalibration(), Calibration)  # type: ignore[return-value]

    def write_calibration(self, calibration: Calibration) -> None:
        """Coefficients take effect at once; they survive a restart only after :meth:`store_calibration`."""
        try:
            calibration.check()
        except ValueError as exc:
            raise ConfigError("calibration", "coefficients", str(exc)) from None
        self.command(WriteCalibration(calibration))

    def store_calibration(self) -> None:
        self.command(StoreCalibration())

    def restart(self) -> None:
        self.command(Restart())

    def start_alignment(self) -> None:
        self.command(StartAlignment())

    def set_output(self, attitude_rate_hz: int = 0, raw_rate_hz: int = 0, nmea_rate_hz: int = 0) -> None:
        self.command(SetOutput(attitude_rate_hz, raw_rate_hz, nmea_rate_hz))

    # -- reader thread -------------------------------------------------------------
    def _read_loop(self, port: serial.SerialBase) -> None:
        error: UnitError
        last_byte = last_pass = time.monotonic()
        try:
            while not self._stop.is_set():
                waiting = port.in_waiting
                data = port.read(waiting if waiting > 1 else READ_CHUNK)
                now = time.monotonic()
                if now - last_pass > self.silence_limit_s:  # this process did not run (SIGSTOP): not the unit's silence
                    self._last_frame = max(self._last_frame, now)
                last_pass = now
                if data:
                    last_byte = time.monotonic()
                    if self.recorder is not None:
                        self.recorder.write(data)
                    with self._chunk():
                        for message in self.parser.feed(data):
                            self._dispatch(message)
                elif self._awaiting and self.parser.pending and time.monotonic() - last_byte > IDLE_EXPIRY_S:
                    for message in self.parser.expire():
                        self._dispatch(message)
                silent = time.monotonic() - self._last_frame
                if self._armed and silent > self.silence_limit_s:
                    raise UnitSilent(f"the unit on {self.url} sent no valid frame for {silent:.2f} s of wall time "
                                     f"(limit {self.silence_s:g} s of unit time at {self._speed:.0f}x real time): "
                                     f"check power and cable")
            return
        except UnitError as exc:  # silent, or its recording failed (a full disk)
            error = exc
        except (serial.SerialException, OSError) as exc:
            if self._stop.is_set():
                return
            error = UnitDisconnected(f"the unit's port {self.url} went away: {exc}")
        self._fail(error)

    @property
    def silence_limit_s(self) -> float:
        """Wall seconds of silence that make the unit silent: ``silence_s`` (unit seconds) on hardware;
        on a unit faster than real time, ``silence_s`` at its speed but not below MIN_SILENCE_WALL_S."""
        if self._speed <= FAST_UNIT_SPEED:
            return self.silence_s
        return max(self.silence_s / self._speed, MIN_SILENCE_WALL_S)

    def _track_speed(self, now: float, time_us: int) -> None:
        ref = self._speed_ref
        if ref is None or time_us < ref[1]:
            self._speed_ref = (now, time_us)
        elif now - ref[0] >= _SPEED_WINDOW_S:
            self._speed = max(1.0, (time_us - ref[1]) * 1e-6 / (now - ref[0]))
            self._speed_ref = (now, time_us)

    def _dispatch(self, message: Message) -> None:
        now = self._last_frame = time.monotonic()
        if isinstance(message, _STREAMING):
            self._armed = True
            if not isinstance(message, NmeaSentence):
                self.clock.update(message.time_us)
                self._track_speed(now, message.time_us)
        elif isinstance(message, (Ack, Nak)):
            with self._cond:
                self._replies[message.sequence] = message
                self._cond.notify_all()
        elif isinstance(message, (Identity, Calibration)):
            with self._cond:
                self._data_replies[type(message)] = message
        self._publish(message)
