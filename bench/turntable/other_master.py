"""One master on the bus: another master's traffic to the bench's drives, heard and named.

A bus does not hand a frame back to its sender, so every SYNC, NMT command, RPDO or SDO request to the bench's
drives that the master receives was sent by someone else: a second bench (``bench table move`` from another shell
during a campaign), a configuration tool, a PLC. Before its first NMT or SYNC the master listens for such traffic
(and for a heartbeat from its own node id) and refuses to start, naming what it heard; once it runs, another
master's command to its drives (SYNC, NMT, RPDO, an SDO write) is a fault named as such. SDO reads are not commands:
a status display may read the drives of a running campaign.
"""

from __future__ import annotations

import threading

import can

SYNC = 0x080
NMT = 0x000
RPDO_BASES = (0x200, 0x300, 0x400, 0x500)
SDO_REQUEST = 0x600
HEARTBEAT = 0x700
SDO_WRITES = (0, 1, 6)
"""Client command specifiers of an SDO request that writes (download segment, initiate download, block download)."""


class OtherMasterWatch(can.Listener):
    """Counts, on the notifier thread, the frames to the bench's drives that another master sent."""

    def __init__(self, node_ids: set[int], master_node_id: int) -> None:
        self.node_ids = node_ids
        self.master_node_id = master_node_id
        self._lock = threading.Lock()
        self._heard: dict[str, int] = {}
        self._commands: dict[str, int] = {}

    def on_message_received(self, msg: can.Message) -> None:
        what = self._classify(msg)
        if what is None:
            return
        name, command = what
        with self._lock:
            self._heard[name] = self._heard.get(name, 0) + 1
            if command:
                self._commands[name] = self._commands.get(name, 0) + 1

    def _classify(self, msg: can.Message) -> tuple[str, bool] | None:
        """(what the frame is, whether it commands a drive), or None for a frame no other master sends us."""
        if msg.is_extended_id or msg.is_error_frame:
            return None
        can_id, data = msg.arbitration_id, bytes(msg.data)
        node = can_id & 0x7F
        if can_id == SYNC:
            return "SYNC (0x080)", True
        if can_id == NMT and len(data) >= 2 and data[1] in (0, *self.node_ids):
            return f"NMT command 0x{data[0]:02X} to node {data[1]}", True
        if can_id == HEARTBEAT + self.master_node_id:
            return f"a heartbeat from node {node} (this master's own node id)", False
        if node not in self.node_ids:
            return None
        if can_id - node in RPDO_BASES:
            return f"RPDO 0x{can_id:03X} to node {node}", True
        if can_id - node == SDO_REQUEST and data:
            write = data[0] >> 5 in SDO_WRITES
            return f"SDO {'write' if write else 'read'} requests to node {node}", write
        return None

    def heard(self) -> str | None:
        """Everything heard so far, named with its count, or None."""
        with self._lock:
            return _names(self._heard)

    def commands(self) -> str | None:
        """The commands to the drives heard since the last call (a running master's fault), or None."""
        with self._lock:
            commands, self._commands = self._commands, {}
        return _names(commands)


def _names(counts: dict[str, int]) -> str | None:
    return ", ".join(f"{name} x{count}" for name, count in counts.items()) or None
