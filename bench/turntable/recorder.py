"""Every frame on the bench's CAN bus, both directions, into a python-can log file as it goes.

A bus does not hand a frame back to its sender, so frames the master sends are logged
by :class:`RecordingNetwork` at send time, and received ones by the notifier. The log is best-effort:
a frame goes on the bus first, and a failed write (a full disk) never raises into the sender (which may
be a quick stop) or the notifier; the recorder keeps the first failure, which the master's supervision
turns into a latched fault naming it, and keeps the frames in memory.
"""

from __future__ import annotations

import collections
import contextlib
import copy
import threading
import time
from collections.abc import Callable
from pathlib import Path

import can
import canopen

from bench.checked_toml import ConfigError
from bench.disk import write_failure
from bench.errors import error_text

RECENT_FRAMES = 50_000
FLUSH_INTERVAL = 0.05
"""s: the longest stretch of frames a crash can lose (a fault and the close flush at once)."""
LOG_CHANNEL = 1
"""Channel number written into the log: python-can would parse digits out of a channel name."""
SYNC_COB_ID = 0x080
HEARTBEAT_COB_IDS = range(0x700, 0x780)
"""NMT error control: heartbeats and boot-ups (CiA 301)."""


class CanRecorder(can.Listener):
    """Writes frames (ASC, BLF, … chosen by the file suffix) and keeps the most recent in memory."""

    def __init__(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path = path
        try:
            self._writer = can.Logger(str(path))
        except ValueError as exc:  # unknown suffix
            raise ConfigError(path, "", f"a CAN log file ending in .asc or .blf ({exc})") from None
        self._lock = threading.Lock()
        self._last_flush = time.monotonic()
        self.recent: collections.deque[can.Message] = collections.deque(maxlen=RECENT_FRAMES)
        """Most recent frames, oldest first (sent ones have ``is_rx`` False)."""
        self.sent = 0
        self.failure: str | None = None
        """The first failed write to the log, named (:func:`bench.disk.write_failure`); None while it writes."""

    def on_message_received(self, msg: can.Message) -> None:
        """A received frame (the notifier's, shared with the other listeners: copied to carry the log's channel)."""
        msg = copy.copy(msg)
        msg.channel = LOG_CHANNEL
        self.record(msg)

    def record(self, msg: can.Message) -> None:
        """A frame already on :data:`LOG_CHANNEL` and the recorder's own (a sent one: :class:`RecordingNetwork`
        builds it so, sparing the copy of every frame the bench sends)."""
        with self._lock:
            if self._writer is None:
                return
            self.recent.append(msg)
            self.sent += not msg.is_rx
            if self.failure is not None:
                return
            try:
                self._writer.on_message_received(msg)
                now = time.monotonic()
                if now - self._last_flush > FLUSH_INTERVAL:  # keep the file readable while it grows
                    self._writer.file.flush()
                    self._last_flush = now
            except OSError as exc:
                self._failed(exc)

    def _failed(self, exc: OSError) -> None:
        """Lock held: the log stops being written (a later write would tear it further); the first cause is kept."""
        if self.failure is None:
            self.failure = write_failure(self.path, exc)

    def sent_frames(self) -> list[can.Message]:
        with self._lock:
            return [msg for msg in self.recent if not msg.is_rx]

    def mark(self, text: str) -> None:
        """A comment event in the log (ASC: a text line; other formats keep only the flush), flushed now."""
        with self._lock:
            if self._writer is None or self.failure is not None:
                return
            try:
                if hasattr(self._writer, "log_event"):
                    self._writer.log_event(f"bench: {text}", time.time())
                self._writer.file.flush()
            except OSError as exc:
                self._failed(exc)
            self._last_flush = time.monotonic()

    def stop(self, reason: str = "closed") -> None:
        """The end marker (``bench: end of log, <reason>``), then flush and close; a failed write is kept in
        :attr:`failure`, never raised over the close."""
        self.mark(f"end of log, {reason}")
        with self._lock:
            if self._writer is not None:
                try:
                    self._writer.stop()
                except OSError as exc:
                    self._failed(exc)
                    with contextlib.suppress(OSError):  # python-can's stop closes only after a successful write
                        self._writer.file.close()
                self._writer = None


class ReceiveWatch(can.Listener):
    """The notifier's error handler: a failed receive (a bus gone) is kept for the master's supervision instead of
    a traceback from the notifier thread, which goes on (python-can retries the receive after a handled error)."""

    def __init__(self) -> None:
        self.failure: str | None = None

    def on_message_received(self, msg: can.Message) -> None:
        pass

    def on_error(self, exc: Exception) -> None:
        if self.failure is None:  # the first line: python-can's socketcand client appends a traceback
            self.failure = f"CAN receive failed: {error_text(exc).split('  Traceback')[0].splitlines()[0].strip()}"
        time.sleep(RecordingNetwork.NOTIFIER_CYCLE)  # a dead socket fails at once: no busy loop until close


class RecordingNetwork(canopen.Network):
    """A canopen network whose own transmissions are recorded too."""

    NOTIFIER_CYCLE = 0.05  # s; bounds how long disconnect() waits for the receive thread

    def __init__(self, recorder: CanRecorder) -> None:
        super().__init__()
        self.recorder = recorder
        self.receive_watch = ReceiveWatch()
        self.listeners.extend([recorder, self.receive_watch])
        self.on_command: Callable[[], None] | None = None
        """Called after each frame sent to the drives (all but SYNC and heartbeats): the master's pacing."""

    def send_message(self, can_id: int, data: bytes, remote: bool = False) -> None:
        if not self.bus:
            raise RuntimeError("Not connected to CAN bus")
        msg = can.Message(arbitration_id=can_id, data=bytes(data), is_extended_id=can_id > 0x7FF,
                          is_remote_frame=remote, is_rx=False, channel=LOG_CHANNEL)
        with self.send_lock:
            msg.timestamp = time.time()
            self.bus.send(msg)  # the bus sends copies: msg stays the recorder's
            self.recorder.record(msg)  # after the send, and it never raises: the log cannot hold a frame back
        if self.on_command is not None and can_id != SYNC_COB_ID and can_id not in HEARTBEAT_COB_IDS:
            self.on_command()

    def check(self) -> None:
        """Never raises: a failed receive thread is the master's latched fault (:meth:`failure`), and raising it
        again from a send or from ``disconnect`` would hide that fault's cause behind a second error."""

    def failure(self) -> str | None:
        """Why the log or the receive thread failed (the first), or None: the master latches it as a fault."""
        return self.recorder.failure or self.receive_watch.failure
