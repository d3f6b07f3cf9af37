"""A minimal socketcand server that puts a python-can ``virtual`` bus on 127.0.0.1 over TCP.

Why: ``bench sim serve`` runs the simulated station (its CiA 402 drives sit on python-can's
in-process ``virtual`` bus) in a process of its own, and the CLI and GUI must reach it the way
they reach hardware: through a python-can interface. python-can ships a *client* for
socketcand (``can.interfaces.socketcand``) but no server; this module is that server. A client
connects with::

    can.Bus(interface="socketcand", host="127.0.0.1", port=bridge.port, channel="vcan0")

It listens on 127.0.0.1 only, never on another address.

Protocol: the socketcand ASCII protocol, as described in the "Socketcand protocol" document
(``doc/protocol.md``) of the linux-can socketcand project. Messages are ``< ... >``; whitespace
between them is ignored. Implemented, and only this:

* NO_BUS mode: the server greets with ``< hi >``; ``< open NAME >`` answers ``< ok >`` when NAME
  is the bus name of this bridge (default ``vcan0``), else ``< error could not open bus >`` and
  the connection is closed.
* BCM mode (after open): ``< send ID LEN B0 B1 ... >`` sends one frame, ``< rawmode >`` answers
  ``< ok >`` and switches to RAW mode, ``< echo >`` is echoed. No cyclic jobs, filters or
  subscriptions (``add``, ``update``, ``delete``, ``filter``, ``subscribe`` ...).
* RAW mode: every frame on the bus is sent as ``< frame ID SECONDS.USECONDS DATA >`` (ID three
  hex digits for a standard id, eight for an extended one; DATA contiguous hex, empty for DLC 0,
  as socketcand's raw mode writes it and python-can's client reads it); error frames as
  ``< error ID SECONDS.USECONDS >``. ``< send ... >``, ``< echo >`` and ``< bcmmode >`` work.
  Remote and CAN FD frames are not forwarded to clients (socketcand's raw mode does not carry
  them either); they are counted in :attr:`SocketcandBridge.unsupported_frames`.
* ``send``: ID with more than three hex digits is extended; LEN is 0..8; each data byte is one
  or two hex digits. ``< send ID LEN >`` with LEN > 0 and no data bytes, which is what python-
  can's client writes for a remote frame, becomes a remote frame (a bridge extension).

Not implemented: control mode, ISO-TP mode, bit timing, statistics, the UDP discovery beacon.

Anything a client sends that is not one of the above (text outside ``< >``, an unknown command,
a malformed ``send``) is counted in :attr:`SocketcandBridge.bad_lines`, logged and skipped, never
answered: in RAW mode python-can would read any ``< error ... >`` reply as an error frame.

Routing: a frame from a client goes to the virtual bus and to every other client in RAW mode; a
frame from the virtual bus goes to every client in RAW mode. Nothing is echoed to its sender
(socketcand does not loop a client's frame back to it, and a virtual bus never echoes to its own
sender).

python-can's client reads each handshake reply with one ``recv`` and compares it whole, so
``< ok >`` for ``rawmode`` must not share a TCP segment with the first frame. After that reply
the bridge holds frames back for that client until it hears from the client again or
``settle_s`` (0.1 s) passes; frames are delayed then, not lost. That client also reads 1024
bytes at a time and logs a WARNING ("Got incomplete message") whenever a read ends inside a
message; no data is lost, and the bridge writes at most ~1 KB of whole messages at a time, but
under heavy traffic callers may want logger ``can.interfaces.socketcand.socketcand`` at ERROR.

Threads: one accepting, one reading the virtual bus, and per client one reader and one writer
(each client has its own queue, so a slow client delays only itself; past ``max_queue``
pending frames its frames are dropped and counted in :attr:`SocketcandBridge.dropped_frames`).
"""

from __future__ import annotations

import logging
import queue
import re
import socket
import threading
import time
from types import TracebackType

import can

from bench.sim.virtual_bus import INTERFACE

log = logging.getLogger(__name__)

HOST = "127.0.0.1"
CAN_ERR_FLAG = 0x20000000
_MAX_PENDING_TEXT = 256  # longest message we wait for without seeing its closing '>'
# python-can's client reads 1024 bytes at a time and logs a warning for every message a read
# cuts in two: writes stay below that, whole messages only.
_WRITE_BATCH = 960
_HEX = re.compile(r"[0-9A-Fa-f]+")
_SETTLE = object()  # writer-queue marker: hold frames until the client has read the reply
_STOP = object()  # writer-queue marker: end the writer


def encode_frame(msg: can.Message) -> str | None:
    """The raw-mode text socketcand sends for ``msg``, or None if raw mode cannot carry it."""
    timestamp = msg.timestamp or time.time()
    seconds = int(timestamp)
    micros = min(int(round((timestamp - seconds) * 1e6)), 999_999)
    if msg.is_error_frame:
        return f"< error {(msg.arbitration_id & 0x1FFFFFFF) | CAN_ERR_FLAG:08X} {seconds}.{micros:06d} >"
    if msg.is_remote_frame or msg.is_fd or msg.dlc > 8:
        return None
    ident = f"{msg.arbitration_id & 0x1FFFFFFF:08X}" if msg.is_extended_id else f"{msg.arbitration_id & 0x7FF:03X}"
    return f"< frame {ident} {seconds}.{micros:06d} {bytes(msg.data[: msg.dlc]).hex().upper()} >"


def decode_send(fields: list[str]) -> can.Message | None:
    """The frame of a ``send`` command split into words (``["send", ID, LEN, bytes...]``), or None."""
    if len(fields) < 3 or not all(_HEX.fullmatch(word) for word in fields[1:]):
        return None
    ident, length, data_words = fields[1], int(fields[2], 16), fields[3:]
    extended = len(ident) > 3
    can_id = int(ident, 16)
    if len(ident) > 8 or can_id > (0x1FFFFFFF if extended else 0x7FF) or length > 8:
        return None
    if any(len(word) > 2 for word in data_words):
        return None
    remote = length > 0 and not data_words
    if not remote and len(data_words) != length:
        return None
    return can.Message(
        timestamp=time.time(),
        arbitration_id=can_id,
        is_extended_id=extended,
        is_remote_frame=remote,
        dlc=length,
        data=b"" if remote else bytes(int(word, 16) for word in data_words),
    )


class _Client:
    """One TCP connection: its socketcand mode, writer queue and threads."""

    def __init__(self, sock: socket.socket, peer: tuple[str, int]) -> None:
        self.sock = sock
        self.peer = peer
        self.mode = "no_bus"  # no_bus -> bcm -> raw (and raw -> bcm on bcmmode)
        self.outbox: queue.Queue[object] = queue.Queue()
        self.heard = threading.Event()  # set whenever a complete message arrives from the client
        self.closed = threading.Event()
        self.reader: threading.Thread | None = None
        self.writer: threading.Thread | None = None

    def put(self, text: str) -> None:
        self.outbox.put(text)

    def finish(self) -> None:
        """Close once everything queued so far has been written."""
        self.outbox.put(_STOP)

    def close(self) -> None:
        """Stop both threads: wakes a blocked recv/sendall by shutting the socket down."""
        if self.closed.is_set():
            return
        self.closed.set()
        self.outbox.put(_STOP)
        try:
            self.sock.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass


class SocketcandBridge:
    """A socketcand server on 127.0.0.1:``port`` bridging its clients to virtual bus ``virtual_channel``.

    Starts serving on construction; :attr:`port` is the bound port (useful with ``port=0``).
    Use as a context manager or call :meth:`close`.
    """

    def __init__(
        self,
        virtual_channel: str,
        port: int = 0,
        *,
        bus_name: str = "vcan0",
        settle_s: float = 0.1,
        max_queue: int = 10_000,
    ) -> None:
        self.virtual_channel = virtual_channel
        self.bus_name = bus_name
        self.settle_s = settle_s
        self.max_queue = max_queue
        self._lock = threading.Lock()  # guards the client list and the counters
        self._send_lock = threading.Lock()  # serialises sends to the virtual bus
        self._clients: list[_Client] = []
        self._bad_lines = 0
        self._dropped_frames = 0
        self._unsupported_frames = 0
        self._stop = threading.Event()
        self._closed = False
        self._listener = socket.create_server((HOST, port))
        self._listener.settimeout(0.1)
        self._port: int = self._listener.getsockname()[1]
        try:
            self._bus = can.Bus(interface=INTERFACE, channel=virtual_channel, ignore_config=True)
        except Exception:
            self._listener.close()
            raise
        self._threads = [
            threading.Thread(target=self._accept_loop, name=f"socketcand-accept-{self._port}", daemon=True),
            threading.Thread(target=self._virtual_loop, name=f"socketcand-virtual-{self._port}", daemon=True),
        ]
        for thread in self._threads:
            thread.start()
        log.info("socketcand bridge on %s:%d <-> virtual %r as %r", HOST, self._port, virtual_channel, bus_name)

    # -- public -------------------------------------------------------------------------

    @property
    def host(self) -> str:
        return HOST

    @property
    def port(self) -> int:
        return self._port

    @property
    def client_count(self) -> int:
        with self._lock:
            return len(self._clients)

    @property
    def bad_lines(self) -> int:
        """Client input skipped as not understood (garbage, unknown commands, malformed sends)."""
        return self._bad_lines

    @property
    def dropped_frames(self) -> int:
        """Frames not delivered to a client because its queue held ``max_queue`` frames."""
        return self._dropped_frames

    @property
    def unsupported_frames(self) -> int:
        """Virtual-bus frames raw mode cannot carry (remote, CAN FD), not sent to clients."""
        return self._unsupported_frames

    def close(self) -> None:
        """Disconnect all clients, stop all threads, release the virtual bus. Idempotent."""
        if self._closed:
            return
        self._closed = True
        self._stop.set()
        for thread in self._threads:
            thread.join(timeout=2.0)
        self._listener.close()
        with self._lock:
            clients = list(self._clients)
        for client in clients:
            client.close()
        for client in clients:
            for thread in (client.reader, client.writer):
                if thread is not None:
                    thread.join(timeout=2.0)
        self._bus.shutdown()
        log.info("socketcand bridge on port %d closed", self._port)

    def __enter__(self) -> SocketcandBridge:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    # -- threads ------------------------------------------------------------------------

    def _accept_loop(self) -> None:
        while not self._stop.is_set():
            try:
                sock, peer = self._listener.accept()
            except TimeoutError:
                continue
            except OSError:
                if not self._stop.is_set():
                    log.exception("socketcand bridge: accept failed")
                return
            sock.settimeout(None)
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            client = _Client(sock, peer)
            client.reader = threading.Thread(target=self._read_loop, args=(client,), daemon=True,
                                             name=f"socketcand-read-{peer[1]}")
            client.writer = threading.Thread(target=self._write_loop, args=(client,), daemon=True,
                                             name=f"socketcand-write-{peer[1]}")
            with self._lock:
                self._clients.append(client)
            client.put("< hi >")
            client.writer.start()
            client.reader.start()
            log.info("socketcand bridge: client %s:%d connected", *peer)

    def _virtual_loop(self) -> None:
        while not self._stop.is_set():
            try:
                msg = self._bus.recv(timeout=0.1)
            except can.CanError:
                log.exception("socketcand bridge: virtual bus receive failed")
                return
            if msg is not None:
                self._fan_out(msg, sender=None)

    def _read_loop(self, client: _Client) -> None:
        pending = ""
        try:
            while not client.closed.is_set():
                try:
                    chunk = client.sock.recv(65536)
                except OSError:
                    break
                if not chunk:
                    break
                pending = self._consume(client, pending + chunk.decode("ascii", errors="replace"))
        finally:
            client.close()
            if client.writer is not None:
                client.writer.join(timeout=2.0)
            client.sock.close()
            with self._lock:
                if client in self._clients:
                    self._clients.remove(client)
            log.info("socketcand bridge: client %s:%d disconnected", *client.peer)

    def _write_loop(self, client: _Client) -> None:
        while True:
            batch: list[str] = []
            size = 0
            item = client.outbox.get()
            while True:
                if item is _STOP:
                    self._send_text(client, batch)
                    client.close()
                    return
                if item is _SETTLE:
                    if not self._send_text(client, batch):
                        return
                    batch, size = [], 0
                    client.heard.wait(self.settle_s)
                elif isinstance(item, str):
                    batch.append(item)
                    size += len(item)
                if size >= _WRITE_BATCH:
                    break
                try:
                    item = client.outbox.get_nowait()
                except queue.Empty:
                    break
            if not self._send_text(client, batch):
                return

    # -- helpers ------------------------------------------------------------------------

    @staticmethod
    def _send_text(client: _Client, batch: list[str]) -> bool:
        if not batch:
            return True
        try:
            client.sock.sendall("".join(batch).encode("ascii"))
            return True
        except OSError:
            client.close()
            return False

    def _consume(self, client: _Client, text: str) -> str:
        """Handle every complete ``< ... >`` in ``text``; return the incomplete rest."""
        while not client.closed.is_set():
            start = text.find("<")
            if start == -1:
                if text.strip():
                    self._bad(client, text)
                return ""
            if text[:start].strip():
                self._bad(client, text[:start])
            end = text.find(">", start)
            if end == -1:
                if len(text) - start > _MAX_PENDING_TEXT:
                    self._bad(client, text[start:])
                    return ""
                return text[start:]
            inner_start = text.rfind("<", start, end)
            if inner_start != start:  # "< junk < send ... >": the first part never closed
                self._bad(client, text[start:inner_start])
            client.heard.set()
            self._command(client, text[inner_start + 1 : end].split())
            text = text[end + 1 :]
        return ""

    def _command(self, client: _Client, fields: list[str]) -> None:
        verb = fields[0] if fields else ""
        if client.mode == "no_bus":
            if verb == "open" and len(fields) == 2:
                if fields[1] == self.bus_name:
                    client.mode = "bcm"
                    client.put("< ok >")
                else:
                    log.warning("socketcand bridge: client asked for bus %r, serving %r", fields[1], self.bus_name)
                    client.put("< error could not open bus >")
                    client.finish()
                return
        elif verb == "send":
            msg = decode_send(fields)
            if msg is not None:
                self._fan_out(msg, sender=client)
                return
        elif verb == "rawmode" and len(fields) == 1:
            client.heard.clear()
            client.put("< ok >")
            client.outbox.put(_SETTLE)
            client.mode = "raw"
            return
        elif verb == "bcmmode" and len(fields) == 1:
            client.mode = "bcm"
            client.put("< ok >")
            return
        elif verb == "echo" and len(fields) == 1:
            client.put("< echo >")
            return
        self._bad(client, "< " + " ".join(fields) + " >")

    def _bad(self, client: _Client, text: str) -> None:
        with self._lock:
            self._bad_lines += 1
        log.warning("socketcand bridge: skipped bad input from %s:%d: %r", *client.peer, text[:80])

    def _fan_out(self, msg: can.Message, sender: _Client | None) -> None:
        """Deliver ``msg`` to every raw-mode client but ``sender``, and to the virtual bus if from a client."""
        if sender is not None:
            with self._send_lock:
                try:
                    self._bus.send(msg)
                except can.CanError:
                    log.exception("socketcand bridge: virtual bus send failed")
        text = encode_frame(msg)
        with self._lock:
            targets = [c for c in self._clients if c is not sender and c.mode == "raw" and not c.closed.is_set()]
            if text is None:
                self._unsupported_frames += 1
                return
            for client in targets:
                if client.outbox.qsize() >= self.max_queue:
                    self._dropped_frames += 1
                else:
                    client.put(text)
