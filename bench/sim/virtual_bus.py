"""The simulated stations' CAN bus: python-can's virtual bus, whose frames are copied more cheaply.

python-can's ``VirtualBus.send`` gives every other receiver on the channel its own copy of the frame through
``copy.deepcopy``, which copies the frame's bytearray through the pickle protocol: some 10 µs a frame and
receiver, a sixth of a moving table's CPU in a simulated station (a three-axis motion sends ~140 frames a
second of station time). This bus makes the same copy with the ``Message`` constructor (2 µs) and is otherwise
python-can's own: the same channels (buses of both kinds share one), queues, time stamps and errors. It is
registered as python-can interface ``bench_virtual`` (``pyproject.toml``, entry point ``can.interface``), so
``can.Bus(interface="bench_virtual", channel=...)`` opens it wherever a python-can bus is opened.
"""

from __future__ import annotations

import queue
import time

from can import CanOperationError, Message
from can.interfaces.virtual import VirtualBus

INTERFACE = "bench_virtual"
"""The python-can interface name of :class:`SimulationBus`."""


class SimulationBus(VirtualBus):
    """``VirtualBus`` with :meth:`send` copying each frame by its constructor, not ``copy.deepcopy``."""

    def send(self, msg: Message, timeout: float | None = None) -> None:
        self._check_if_open()
        timestamp = msg.timestamp if self.preserve_timestamps else time.time()
        all_sent = True
        for bus_queue in self.channel:
            if bus_queue is self.queue and not self.receive_own_messages:
                continue
            copied = Message(timestamp=timestamp, arbitration_id=msg.arbitration_id,
                             is_extended_id=msg.is_extended_id, is_remote_frame=msg.is_remote_frame,
                             is_error_frame=msg.is_error_frame, channel=self.channel_id, dlc=msg.dlc,
                             data=bytes(msg.data), is_fd=msg.is_fd, is_rx=bus_queue is not self.queue,
                             bitrate_switch=msg.bitrate_switch, error_state_indicator=msg.error_state_indicator,
                             check=False)
            try:
                bus_queue.put(copied, block=True, timeout=timeout)
            except queue.Full:
                all_sent = False
        if not all_sent:
            raise CanOperationError("Could not send message to one or more recipients")
