"""The driver against a CiA 402 drive written here from the standard, not by the project's simulator.

This drive is a bare ``canopen.LocalNode`` with its own object dictionary; it moves
instantly to each set-point, uses LocalNode's own (wall-clock) heartbeat producer, and
the master runs with hardware pacing (SYNC on a fixed wall period, no lockstep).
"""

from __future__ import annotations

import math
import struct
import uuid

import can
import canopen
import pytest
from canopen.objectdictionary import INTEGER8, INTEGER16, INTEGER32, UNSIGNED8, UNSIGNED16, UNSIGNED32, ODRecord, ODVariable

from bench.station import load_station
from bench.turntable import Turntable, TurntableFault
from bench.turntable.master import Master
from bench.turntable.pacing import Pacing

from turntable_helpers import edited_station

OBJECTS = {  # index: (type, access)
    0x1017: (UNSIGNED16, "rw"), 0x603F: (UNSIGNED16, "ro"), 0x6040: (UNSIGNED16, "rw"), 0x6041: (UNSIGNED16, "ro"),
    0x605A: (INTEGER16, "rw"), 0x6060: (INTEGER8, "rw"), 0x6061: (INTEGER8, "ro"), 0x6064: (INTEGER32, "ro"),
    0x6065: (UNSIGNED32, "rw"), 0x6066: (UNSIGNED16, "rw"), 0x6067: (UNSIGNED32, "rw"), 0x6068: (UNSIGNED16, "rw"),
    0x606C: (INTEGER32, "ro"), 0x607A: (INTEGER32, "rw"), 0x6081: (UNSIGNED32, "rw"), 0x6083: (UNSIGNED32, "rw"),
    0x6084: (UNSIGNED32, "rw"), 0x6085: (UNSIGNED32, "rw"), 0x6098: (INTEGER8, "rw"), 0x609A: (UNSIGNED32, "rw"),
    0x60FF: (INTEGER32, "rw"),
}


def _var(name, index, sub, data_type, access="rw", default=0):
    var = ODVariable(name, index, sub)
    var.data_type, var.access_type, var.default = data_type, access, default
    return var


def minimal_dictionary() -> canopen.ObjectDictionary:
    od = canopen.ObjectDictionary()
    for index, (data_type, access) in OBJECTS.items():
        od.add_object(_var(f"0x{index:04X}", index, 0, data_type, access, 0x40 if index == 0x6041 else 0))
    for index, subs in ((0x6099, 2), (0x60A4, 1)):  # homing speeds, profile jerk
        record = ODRecord(f"0x{index:04X}", index)
        for sub in range(subs + 1):
            record.add_member(_var(f"sub{sub}", index, sub, UNSIGNED8 if sub == 0 else UNSIGNED32, "rw", subs * (sub == 0)))
        od.add_object(record)
    for base in (0x1400, 0x1600, 0x1800, 0x1A00):
        for n in range(4):
            record = ODRecord(f"pdo 0x{base + n:04X}", base + n)
            subs = range(3) if base in (0x1400, 0x1800) else range(9)
            for sub in subs:
                data_type = UNSIGNED8 if sub == 0 or (sub == 2 and base in (0x1400, 0x1800)) else UNSIGNED32
                record.add_member(_var(f"sub{sub}", base + n, sub, data_type))
            od.add_object(record)
    return od


class MinimalDrive:
    """Profile position only; each set-point is reached at once."""

    def __init__(self, network: canopen.Network, node_id: int) -> None:
        self.network, self.id = network, node_id
        self.node = network.create_node(node_id, minimal_dictionary())
        self.node.add_write_callback(self.on_write)
        self.targets: list[int] = []
        network.subscribe(0, self.on_nmt)
        network.subscribe(0x80, self.on_sync)
        self.rpdo: dict[int, list[tuple[int, int, int]]] = {}

    def value(self, index: int) -> int:
        return self.node.object_dictionary[index].decode_raw(self.node.get_data(index, 0))

    def store(self, index: int, value: int) -> None:
        self.node.data_store.setdefault(index, {})[0] = self.node.object_dictionary[index].encode_raw(value)

    def on_nmt(self, can_id, data, timestamp) -> None:
        command, target = data[0], data[1]
        if target not in (0, self.id):
            return
        if command in (0x81, 0x82):  # reset: boot-up, then pre-operational (LocalNode starts the heartbeat)
            self.network.send_message(0x700 + self.id, [0])
            self.node.nmt.state = "PRE-OPERATIONAL"
        elif command == 0x01:
            for n in range(4):
                cob = struct.unpack("<L", self.node.get_data(0x1400 + n, 1))[0]
                if not cob & 1 << 31:
                    self.rpdo[cob & 0x7FF] = self.mapping(0x1600 + n)
                    self.network.subscribe(cob & 0x7FF, self.on_rpdo)

    def mapping(self, index: int) -> list[tuple[int, int, int]]:
        count = self.node.get_data(index, 0)[0]
        entries = [struct.unpack("<L", self.node.get_data(index, sub))[0] for sub in range(1, count + 1)]
        return [(e >> 16, (e >> 8) & 0xFF, (e & 0xFF) // 8) for e in entries]

    def on_rpdo(self, can_id, data, timestamp) -> None:
        offset = 0
        for index, sub, size in self.rpdo[can_id]:
            self.node.set_data(index, sub, bytes(data[offset:offset + size]))
            offset += size

    def on_write(self, index, subindex, od, data) -> None:
        if index == 0x6060:
            self.store(0x6061, od.decode_raw(data))
        if index != 0x6040:
            return
        word, status = od.decode_raw(data), self.value(0x6041) & 0x6F
        if word & 0x86 == 0x02 or word & 0x82 == 0:
            status = 0x40  # quick stop / disable voltage -> switch on disabled
        elif word & 0x87 == 0x06:
            status = 0x21
        elif word & 0x8F == 0x07 and status in (0x21, 0x27):
            status = 0x23
        elif word & 0x8F == 0x0F and status in (0x23, 0x27):
            status = 0x27
        if status == 0x27 and word & 0x10:
            if not self.value(0x6041) & 0x1000:
                self.targets.append(self.value(0x607A))
                self.store(0x6064, self.value(0x607A))
            status |= 0x1000
        elif status == 0x27:
            status |= 0x0400  # target reached (we are always there)
        self.store(0x6041, status | 0x0200)

    def on_sync(self, can_id, data, timestamp) -> None:
        if self.node.nmt.state != "OPERATIONAL":
            return
        for n in range(4):
            cob = struct.unpack("<L", self.node.get_data(0x1800 + n, 1))[0]
            if not cob & 1 << 31:
                entries = self.mapping(0x1A00 + n)
                payload = b"".join(self.node.get_data(i, s)[:size] for i, s, size in entries)
                self.network.send_message(cob & 0x7FF, payload)


@pytest.fixture
def hardware_like(tmp_path):
    # this drive has no consumer heartbeat (0x1016): the bench must be told to run it unsupervised
    station = edited_station(tmp_path, replace={"sdo_timeout_ms = 1000": 'sdo_timeout_ms = 1000\n'
                                                'drive_supervision_mode = "if_supported"'})
    channel = f"independent-{uuid.uuid4().hex[:8]}"
    bus_kwargs = {"interface": "virtual", "channel": channel, "ignore_config": True}
    master = Master(station, Pacing.hardware(station.turntable.sync_period), tmp_path / "can.blf", bus_kwargs)
    network = canopen.Network(can.Bus(**bus_kwargs))
    network.NOTIFIER_CYCLE = 0.05
    drives = {axis.name: MinimalDrive(network, axis.node_id) for axis in station.axes}
    network.connect()
    table = Turntable(station, master)
    try:
        table.start()
        yield table, drives
    finally:
        table.close()
        network.disconnect()


def test_moves_through_an_independent_cia402_drive(hardware_like):
    table, drives = hardware_like
    targets = {"outer": math.radians(123.4), "middle": math.radians(-45.6), "inner": math.radians(78.9)}
    result = table.move_to(**targets)
    for k, (name, target) in enumerate(targets.items()):
        counts = round(target / table.station.turntable.axes[name].rad_per_count)
        assert drives[name].targets[-1] == counts  # what went over the bus
        assert result.angles[k] == pytest.approx(target, abs=table.station.axes[k].rad_per_count)


def test_an_emcy_from_the_independent_drive_quick_stops_every_axis(hardware_like):
    table, drives = hardware_like
    drives["inner"].node.emcy.send(0x5441, 0x01)
    with pytest.raises(TurntableFault, match=r"axis inner: EMCY 0x5441 \(enable input lost\), error register 0x01"):
        table.master.wait_cycles(50)
    assert all(drive.value(0x6041) & 0x6F == 0x40 for drive in drives.values())  # all quick-stopped


def test_heartbeat_loss_of_the_independent_drive_is_detected_within_three_periods(hardware_like):
    table, drives = hardware_like
    drives["outer"].node.nmt.stop_heartbeat()
    stopped = table.time
    with pytest.raises(TurntableFault, match="axis outer: heartbeat lost") as caught:
        table.master.wait_cycles(100)
    assert caught.value.station_time - stopped <= 3 * table.station.turntable.heartbeat_period
