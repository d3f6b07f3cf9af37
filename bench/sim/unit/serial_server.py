"""The simulated SG unit's serial side: a pseudo-terminal (or 127.0.0.1 socket) speaking the SG protocol.

The bench opens the pty's slave path, or ``socket://127.0.0.1:PORT``, exactly as it
opens hardware. This module frames the core's messages, answers commands between
output blocks and paces the stream:

* ``speed=None`` (default): as fast as the bench reads. Writes block, so a bench that
  stops reading stops the unit (its time stands still) once the kernel buffer is full
  (a pty holds a few KiB to tens of KiB, kernel dependent). With every output off the
  unit also holds its time still: nobody can observe it.
* ``speed=k``: k times real time, the line paced at k x baud/10 bytes/s. Writes do not
  block: what does not fit in the kernel buffer is dropped and counted, as bytes are
  lost when a real receiver's buffer overflows; the bench sees CRC errors and gaps.

An output configuration that needs more than 90 % of baud/10 bytes/s is refused
(NAK LINE_CAPACITY) in every mode, as a real unit at that baud rate must refuse it.

On a socket every bench connected is served at once: each receives the output stream, and a reply
(ACK, NAK, identity, coefficients) goes only to the client whose command it answers, each client's
bytes parsed on their own.
"""

from __future__ import annotations

import logging
import os
import select
import socket
import threading
import time
import tty
from dataclasses import dataclass

from bench.checked_toml import ConfigError
from bench.sgunit import nmea
from bench.sgunit.codec import SPECS, FrameEncoder, message_type
from bench.sgunit.messages import (
    Ack, Attitude, GetIdentity, Message, Nak, NakReason, NmeaSentence, RawData, ReadCalibration, Restart,
    SetOutput, StartAlignment, StoreCalibration, UnknownFrame, WriteCalibration,
)
from bench.sgunit.parser import FrameParser
from bench.sim.unit.core_interface import OutputConfig, UnitCore

_log = logging.getLogger(__name__)

_POLL_S = 0.02


@dataclass(slots=True)
class ServerStats:
    blocks: int = 0
    bytes_sent: int = 0
    bytes_dropped: int = 0
    commands: int = 0
    naks: int = 0


class _PtyLink:
    """The master side of a pseudo-terminal; the slave stays open here so the pty outlives the bench.
    One line, so one client (``0``): whoever has the slave open reads what is written."""

    def __init__(self) -> None:
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)  # no echo or line editing before the bench sets its own modes
        os.set_blocking(self.master, False)
        self.url = os.ttyname(self.slave)

    def read_fds(self) -> list[int]:
        return [self.master]

    def read(self, fd: int) -> list[tuple[int, bytes]]:
        try:
            data = os.read(self.master, 65536)
        except (BlockingIOError, InterruptedError):
            return []
        return [(0, data)] if data else []

    def clients(self, client: int | None) -> list[int]:
        return [0]

    def write_fd(self, client: int) -> int | None:
        return self.master

    def write_some(self, client: int, data: bytes | memoryview) -> int:
        try:
            return os.write(self.master, data)
        except (BlockingIOError, InterruptedError):
            return 0

    def close(self) -> None:
        for fd in (self.master, self.slave):
            try:
                os.close(fd)
            except OSError:
                pass


class _SocketLink:
    """A listener on 127.0.0.1 serving every bench connected: each receives the unit's output stream,
    and only the replies to its own commands (a GUI and a CLI on one served unit each get their ACKs)."""

    def __init__(self, port: int) -> None:
        self.listener = socket.create_server(("127.0.0.1", port))
        self.listener.setblocking(False)
        self.url = f"socket://127.0.0.1:{self.listener.getsockname()[1]}"
        self.conns: dict[int, socket.socket] = {}
        self._next = 0

    def read_fds(self) -> list[int]:
        return [self.listener.fileno(), *(c.fileno() for c in self.conns.values())]

    def read(self, fd: int) -> list[tuple[int, bytes]]:
        """New connections accepted, or one client's bytes (``b""``: it left)."""
        if fd == self.listener.fileno():
            while True:
                try:
                    conn, _ = self.listener.accept()
                except BlockingIOError:
                    return []
                conn.setblocking(False)
                self.conns[self._next] = conn
                self._next += 1
        client = next((k for k, c in self.conns.items() if c.fileno() == fd), None)
        if client is None:
            return []
        try:
            data = self.conns[client].recv(65536)
        except BlockingIOError:
            return []
        except OSError:
            data = b""
        if not data:
            self._drop(client)
        return [(client, data)]

    def clients(self, client: int | None) -> list[int]:
        """Every client connected (``None``: the stream), or the one a reply is for, if still connected."""
        return list(self.conns) if client is None else [client] if client in self.conns else []

    def write_fd(self, client: int) -> int | None:
        conn = self.conns.get(client)
        return conn.fileno() if conn is not None else None

    def write_some(self, client: int, data: bytes | memoryview) -> int:
        conn = self.conns.get(client)
        if conn is None:
            return 0
        try:
            return conn.send(data)
        except BlockingIOError:
            return 0
        except OSError:
            self._drop(client)
            return 0

    def _drop(self, client: int) -> None:
        conn = self.conns.pop(client, None)
        if conn is not None:
            conn.close()

    def close(self) -> None:
        for client in list(self.conns):
            self._drop(client)
        self.listener.close()


class SerialServer:
    """Serve ``core`` on a pty (``transport="pty"``) or ``socket://127.0.0.1:PORT`` (``"socket"``)."""

    def __init__(self, core: UnitCore, *, transport: str = "pty", baudrate: int = 921_600,
                 speed: float | None = None, output: OutputConfig | None = None, port: int = 0,
                 keep_sent: bool = False) -> None:
        if transport not in ("pty", "socket"):
            raise ConfigError("unit", "transport", "'pty' or 'socket'", transport)
        if baudrate <= 0:
            raise ConfigError("unit", "baudrate", "a positive baud rate", baudrate)
        if speed is not None and not speed > 0:
            raise ConfigError("unit", "speed", "a positive multiple of real time, or None (as fast as read)", speed)
        output = OutputConfig() if output is None else output
        try:
            output.check(core.sample_rate_hz)
        except ValueError as exc:
            raise ConfigError("unit", "output", str(exc)) from None
        if not output.fits(baudrate):
            raise ConfigError("unit", "output", f"at most 90 % of {baudrate / 10:.0f} bytes/s at {baudrate} Bd",
                              f"{output.bytes_per_second():.0f} bytes/s")
        self.core = core
        self.transport = transport
        self.baudrate = baudrate
        self.speed = speed
        self.stats = ServerStats()
        self.sent: bytearray | None = bytearray() if keep_sent else None
        """Every byte the line accepted, when ``keep_sent`` (for tests)."""
        self.error: BaseException | None = None
        self._output = output
        self._port = port
        self._link: _PtyLink | _SocketLink | None = None
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._paused = threading.Event()
        self._encoder = FrameEncoder()
        self._commands: dict[int, FrameParser] = {}
        """One parser per client: a command's bytes are never joined with another client's."""
        self._pending: list[tuple[int, int | None, Message]] = []
        """Commands read and not yet answered: (client, sequence, message)."""

    @property
    def url(self) -> str:
        if self._link is None:
            raise RuntimeError("server not started")
        return self._link.url

    def start(self) -> str:
        """Open the line, start serving; returns the URL or path the bench opens."""
        self._link = _PtyLink() if self.transport == "pty" else _SocketLink(self._port)
        self.core.set_output(self._output)
        self._thread = threading.Thread(target=self._run, name="sim-unit-serial", daemon=True)
        self._thread.start()
        return self._link.url

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        if self._link is not None:
            self._link.close()

    vanish = stop
    """Pull the cable: the port disappears under the bench."""

    @property
    def serving(self) -> bool:
        """The unit is running and sending (not stopped, paused, or dead of an error)."""
        return self._thread is not None and self._thread.is_alive() and not self._stop.is_set() \
            and not self._paused.is_set()

    def pause(self) -> None:
        """Go silent with the port still open (a hung unit)."""
        self._paused.set()

    def resume(self) -> None:
        self._paused.clear()

    def __enter__(self) -> SerialServer:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # -- serving -------------------------------------------------------------------
    def _run(self) -> None:
        try:
            self._serve()
        except BaseException as exc:  # kept for the test or CLI that owns the server to report
            self.error = exc
            # the bench sees only a silent unit: say here why the simulated one went silent
            _log.error("the simulated unit stopped: %s", exc, exc_info=exc)

    def _serve(self) -> None:
        wall0 = time.monotonic()
        unit_elapsed = 0.0
        line_bytes = 0
        while not self._stop.is_set():
            self._service(_POLL_S if self._paused.is_set() else 0.0)
            if self._paused.is_set():
                wall0 = time.monotonic() - max(unit_elapsed, line_bytes * 10 / self.baudrate) / (self.speed or 1)
                continue
            if not self._output.streaming and self.speed is None:
                self._service(_POLL_S)
                continue
            data = self._encode_block(self.core.advance())
            self.stats.blocks += 1
            unit_elapsed += self.core.block_s
            self._send(data)
            if self.speed is not None:
                line_bytes += len(data)
                due = wall0 + max(unit_elapsed, line_bytes * 10 / self.baudrate) / self.speed
                while not self._stop.is_set() and (left := due - time.monotonic()) > 0:
                    self._service(min(left, _POLL_S))

    def _encode_block(self, messages: list[Attitude | RawData]) -> bytes:
        out = bytearray()
        fs = self.core.sample_rate_hz
        cfg = self._output
        attitude_every, _, nmea_every = cfg.decimations(fs)  # once a block, not per message
        for message in messages:
            if isinstance(message, Attitude):
                index = round(message.time_us * fs / 1e6)
                if attitude_every and index % attitude_every == 0:
                    out += self._encoder.encode(message)[1]
                if nmea_every and index % nmea_every == 0:
                    out += nmea.encode_attitude(message)
            elif cfg.raw_rate_hz:
                out += self._encoder.encode(message)[1]
        return bytes(out)

    def _service(self, timeout: float) -> None:
        """Read commands for up to ``timeout`` s and answer them."""
        link = self._link
        assert link is not None
        ready, _, _ = select.select(link.read_fds(), [], [], timeout)
        for fd in ready:
            self._read(fd)
        while self._pending:
            client, sequence, message = self._pending.pop(0)
            self._handle(client, sequence, message)

    def _read(self, fd: int) -> None:
        """Commands from the clients readable on ``fd``, each client's through its own parser."""
        assert self._link is not None
        for client, data in self._link.read(fd):
            if not data:  # the client left: its half-read command goes with it
                self._commands.pop(client, None)
                continue
            parser = self._commands.setdefault(client, FrameParser())
            self._pending += [(client, sequence, message) for sequence, message in parser.feed_with_sequence(data)]

    def _send(self, data: bytes, client: int | None = None) -> None:
        """To every client (``None``: the unit's output) or to one (a reply). Blocking (commands queue up
        meanwhile) when unthrottled; lossy when paced in real time."""
        link = self._link
        assert link is not None
        targets = link.clients(client)
        if not targets:
            if client is None and self.speed is None:  # no bench yet: wait for one, the unit's time held
                while not self._stop.is_set() and not link.clients(None):
                    ready, _, _ = select.select(link.read_fds(), [], [], _POLL_S)
                    for fd in ready:
                        self._read(fd)
                targets = link.clients(None)
            else:
                self.stats.bytes_dropped += len(data)
                return
        for target in targets:
            self._send_to(target, memoryview(data))

    def _send_to(self, client: int, view: memoryview) -> None:
        link = self._link
        assert link is not None
        while view and not self._stop.is_set():
            n = link.write_some(client, view)
            if n:
                if self.sent is not None:
                    self.sent += view[:n]
                self.stats.bytes_sent += n
                view = view[n:]
                continue
            wfd = link.write_fd(client)  # the write may have found the peer gone
            if self.speed is not None or wfd is None:
                break
            readable, _, _ = select.select(link.read_fds(), [wfd], [], _POLL_S)
            for fd in readable:
                self._read(fd)
        self.stats.bytes_dropped += len(view)

    def _reply(self, message: Message, client: int) -> None:
        self._send(self._encoder.encode(message)[1], client)

    def _handle(self, client: int, sequence: int | None, message: Message) -> None:
        if sequence is None or isinstance(message, NmeaSentence):
            return  # text on the command line is ignored
        self.stats.commands += 1
        if isinstance(message, UnknownFrame):
            known = message.msg_type in SPECS
            self._nak(client, message.msg_type, sequence,
                      NakReason.BAD_LENGTH if known else NakReason.UNKNOWN_COMMAND)
            return
        command = message_type(message)
        reason = self._execute(message, client)
        if reason is None:
            self._reply(Ack(command, sequence), client)
            if isinstance(message, Restart):
                self.core.restart()
        else:
            self._nak(client, command, sequence, reason)

    def _execute(self, message: Message, client: int) -> NakReason | None:
        """Run one command (Restart runs after its ACK is on the line); the NAK reason if refused. Its
        answer goes to ``client`` only; a new output configuration reaches every client's stream."""
        core = self.core
        if isinstance(message, GetIdentity):
            self._reply(core.identity(), client)
        elif isinstance(message, ReadCalibration):
            self._reply(core.read_calibration(), client)
        elif isinstance(message, WriteCalibration):
            try:
                message.calibration.check()
                core.write_calibration(message.calibration)
            except ValueError:
                return NakReason.BAD_PARAMETER
        elif isinstance(message, StoreCalibration):
            try:
                core.store_calibration()
            except OSError:
                return NakReason.NVM_ERROR
        elif isinstance(message, StartAlignment):
            core.start_alignment()
        elif isinstance(message, SetOutput):
            config = OutputConfig(message.attitude_rate_hz, message.raw_rate_hz, message.nmea_rate_hz)
            try:
                config.check(core.sample_rate_hz)
            except ValueError:
                return NakReason.BAD_PARAMETER
            if not config.fits(self.baudrate):
                return NakReason.LINE_CAPACITY
            try:
                core.set_output(config)
            except ValueError:
                return NakReason.BAD_PARAMETER
            self._output = config
        elif not isinstance(message, Restart):
            return NakReason.UNKNOWN_COMMAND  # a unit-to-bench message sent to the unit
        return None

    def _nak(self, client: int, command: int, sequence: int, reason: NakReason) -> None:
        self.stats.naks += 1
        self._reply(Nak(command, sequence, int(reason)), client)
