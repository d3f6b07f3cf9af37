"""The driver against a CiA 402 drive written here from the standard, not by the project's simulator.

This drive is a bare ``canopen.LocalNode`` with its own object dictionary; it moves
instantly to each set-point, uses LocalNode's own (wall-clock) heartbeat producer, and
the master runs with hardware pacing (SYNC on a fixed wall period, no lockstep).
"""

from __future__ import annotations

import math
import struct
import time
import uuid

import can
import canopen
import numpy as np
import pytest
from canopen.objectdictionary import INTEGER8, INTEGER16, INTEGER32, UNSIGNED8, UNSIGNED16, UNSIGNED32, ODRecord, ODVariable

from bench.station import load_station
from bench.turntable import SoftLimitError, Turntable, TurntableFault
from bench.turntable.master import Master
from bench.turntable.interpolation import run_trajectory
from bench.turntable.pacing import Pacing
from bench.turntable.trajectory import turn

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
        self.node = self.make_node(network, node_id)
        self.node.add_write_callback(self.on_write)
        self.targets: list[int] = []
        network.subscribe(0, self.on_nmt)
        network.subscribe(0x80, self.on_sync)
        self.rpdo: dict[int, list[tuple[int, int, int]]] = {}

    def make_node(self, network: canopen.Network, node_id: int):
        return network.create_node(node_id, minimal_dictionary())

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
        word = od.decode_raw(data)
        status = self.power_state(word)
        if status == 0x27 and word & 0x10:
            if not self.value(0x6041) & 0x1000:
                self.targets.append(self.value(0x607A))
                self.store(0x6064, self.value(0x607A))
            status |= 0x1000
        elif status == 0x27:
            status |= 0x0400  # target reached (we are always there)
        self.store(0x6041, status | 0x0200)

    def power_state(self, word: int) -> int:
        """The CiA 402 state (statusword bits 0-6) the controlword ``word`` leads to from the present one."""
        status = self.value(0x6041) & 0x6F
        if word & 0x86 == 0x02 or word & 0x82 == 0:
            return 0x40  # quick stop / disable voltage -> switch on disabled
        if word & 0x87 == 0x06:
            return 0x21
        if word & 0x8F == 0x07 and status in (0x21, 0x27):
            return 0x23
        if word & 0x8F == 0x0F and status in (0x23, 0x27):
            return 0x27
        return status

    def on_sync(self, can_id, data, timestamp) -> None:
        if self.node.nmt.state != "OPERATIONAL":
            return
        for n in range(4):
            cob = struct.unpack("<L", self.node.get_data(0x1800 + n, 1))[0]
            if not cob & 1 << 31:
                entries = self.mapping(0x1A00 + n)
                payload = b"".join(self.node.get_data(i, s)[:size] for i, s, size in entries)
                self.network.send_message(cob & 0x7FF, payload)


def interpolation_dictionary() -> canopen.ObjectDictionary:
    """The minimal dictionary with interpolated position mode: 0x60C1 (set-point) and 0x60C2 (period)."""
    od = minimal_dictionary()
    for index, members in ((0x60C1, [INTEGER32]), (0x60C2, [UNSIGNED8, INTEGER8])):
        record = ODRecord(f"0x{index:04X}", index)
        record.add_member(_var("sub0", index, 0, UNSIGNED8, "ro", len(members)))
        for sub, data_type in enumerate(members, 1):
            record.add_member(_var(f"sub{sub}", index, sub, data_type, "rw", 1 if index == 0x60C2 and sub == 1 else 0))
        od.add_object(record)
    return od


class InterpolatingDrive(MinimalDrive):
    """Adds interpolated position mode (6060h = 7) as CiA 402 describes it: set-points into a FIFO (60C1h:1),
    controlword bit 4 starts taking one per interpolation period (60C2h = value x 10^index s) on the drive's
    own clock (the host's, as LocalNode's heartbeat), statusword bit 12 says it does, bit 10 that the FIFO ran
    out; each point is reached at once, as in profile position."""

    def __init__(self, network: canopen.Network, node_id: int) -> None:
        self.fifo: list[int] = []
        self.received: list[int] = []
        self.started: float | None = None
        self.taken = 0
        super().__init__(network, node_id)

    def make_node(self, network: canopen.Network, node_id: int):
        return network.create_node(node_id, interpolation_dictionary())

    def on_write(self, index, subindex, od, data) -> None:
        if index == 0x60C1 and subindex == 1:
            self.fifo.append(od.decode_raw(data))
            self.received.append(self.fifo[-1])
        elif index == 0x6040 and self.value(0x6061) == 7:
            word = od.decode_raw(data)
            status = self.power_state(word)
            enable = status == 0x27 and bool(word & 0x10)
            if enable and self.started is None:
                self.started, self.taken = time.monotonic(), 0
            elif not enable:
                self.started = None
            self.store(0x6041, status | 0x0200 | (0x1000 if enable else 0))
        else:
            super().on_write(index, subindex, od, data)

    def on_sync(self, can_id, data, timestamp) -> None:
        if self.started is not None:
            value = self.node.object_dictionary[0x60C2][1].decode_raw(self.node.get_data(0x60C2, 1))
            exponent = self.node.object_dictionary[0x60C2][2].decode_raw(self.node.get_data(0x60C2, 2))
            due = int((time.monotonic() - self.started) / (value * 10.0 ** exponent))
            while self.fifo and self.taken < due:
                self.store(0x6064, self.fifo.pop(0))
                self.taken += 1
            self.store(0x6041, self.value(0x6041) & ~0x0400 | (0 if self.fifo else 0x0400))
        super().on_sync(can_id, data, timestamp)


class StatedFifoDrive(InterpolatingDrive):
    """An interpolating drive whose FIFO holds 16 set-points and says so in 60C4h:1 (maximum buffer size), 60C4h:2
    the points in it; a point that arrives while it is full is lost, as CiA 402 leaves it to the device."""

    SIZE = 16

    def __init__(self, network: canopen.Network, node_id: int) -> None:
        self.lost = 0
        self.deepest = 0
        super().__init__(network, node_id)
        self.node.add_read_callback(self.on_read)

    def make_node(self, network: canopen.Network, node_id: int):
        od = interpolation_dictionary()
        record = ODRecord("0x60C4", 0x60C4)
        for sub, access, default in ((0, "const", 2), (1, "ro", self.SIZE), (2, "ro", 0)):
            record.add_member(_var(f"sub{sub}", 0x60C4, sub, UNSIGNED8 if sub == 0 else UNSIGNED32, access, default))
        od.add_object(record)
        return network.create_node(node_id, od)

    def on_read(self, index, subindex, od):
        return len(self.fifo) if (index, subindex) == (0x60C4, 2) else None

    def on_write(self, index, subindex, od, data) -> None:
        if index == 0x60C1 and subindex == 1 and len(self.fifo) >= self.SIZE:
            self.lost += 1
            return
        super().on_write(index, subindex, od, data)
        self.deepest = max(self.deepest, len(self.fifo))


class LateStartFifoDrive(StatedFifoDrive):
    """A 16-point FIFO drive that begins taking set-points three interpolation periods after bit 4 (a drive that
    starts on a later SYNC, or a slow one): it holds three more points than the master's count says."""

    START_PERIODS = 3

    def on_write(self, index, subindex, od, data) -> None:
        starting = self.started is None
        super().on_write(index, subindex, od, data)
        if starting and self.started is not None:
            value = self.node.object_dictionary[0x60C2][1].decode_raw(self.node.get_data(0x60C2, 1))
            exponent = self.node.object_dictionary[0x60C2][2].decode_raw(self.node.get_data(0x60C2, 2))
            self.started += self.START_PERIODS * value * 10.0 ** exponent


@pytest.fixture
def hardware_like(tmp_path, request):
    # this drive has no consumer heartbeat (0x1016): the bench must be told to run it unsupervised
    drive, declared_fifo, period_ms = getattr(request, "param", (MinimalDrive, None, 50))
    replace = {"sdo_timeout_ms = 1000": 'sdo_timeout_ms = 1000\ndrive_supervision_mode = "if_supported"',
               "interpolation_period_ms = 50": f"interpolation_period_ms = {period_ms}",
               # it states no velocity unit (its manual: increments/s): the station must, the bench never guesses
               "homing_rate_deg_s = 10.0": 'homing_rate_deg_s = 10.0\nvelocity_unit = "increments/s"'}
    if declared_fifo is not None:  # the drive's manual, copied into the station file
        replace |= {f"node_id = {n}\n": f"node_id = {n}\ninterpolation_fifo = {declared_fifo}\n" for n in (1, 2, 3)}
    station = edited_station(tmp_path, replace=replace)
    channel = f"independent-{uuid.uuid4().hex[:8]}"
    bus_kwargs = {"interface": "virtual", "channel": channel, "ignore_config": True}
    master = Master(station, Pacing.hardware(station.turntable.sync_period), tmp_path / "can.blf", bus_kwargs)
    network = canopen.Network(can.Bus(**bus_kwargs))
    network.NOTIFIER_CYCLE = 0.05
    drives = {axis.name: drive(network, axis.node_id) for axis in station.axes}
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


@pytest.mark.parametrize("hardware_like", [(InterpolatingDrive, 256, 50)], indirect=True)
def test_a_trajectory_runs_in_the_independent_drives_interpolated_position_mode(hardware_like):
    table, drives = hardware_like
    trajectory = turn(math.radians(20.0), math.radians(30.0), math.radians(60.0), math.radians(600.0))
    run = run_trajectory(table, trajectory)
    period = table.station.turntable.interpolation_period  # sim.toml's 50 ms, written to 60C2h
    outer = drives["outer"]
    assert outer.value(0x6061) == 7
    assert [outer.node.get_data(0x60C2, sub)[0] for sub in (1, 2)] == [round(period * 1000), 0xFD]  # 10^-3 s
    # every set-point went over the bus, in order, one per interpolation period of the trajectory
    counts = table.station.turntable.axes["outer"].rad_per_count
    expected = np.round((run.starts[0] + trajectory.samples(period)[:, 0]) / counts).astype(int)
    assert outer.received == expected.tolist()
    assert not drives["middle"].received and not drives["inner"].received  # axes left standing get no stream
    # the drive took them on its own clock: the samples follow the demand within a period's motion
    lag = np.degrees(np.abs(run.positions[:, 0] - run.commanded(run.times)[:, 0]))
    assert lag.max() <= 20.0 * period * 1.5
    assert math.degrees(run.positions[-1, 0] - run.starts[0]) == pytest.approx(30.0, abs=1 / 3600)
    assert table.move_to(outer=math.radians(10.0)).angles[0] == pytest.approx(math.radians(10.0), abs=counts)


@pytest.mark.parametrize("hardware_like", [(StatedFifoDrive, None, 10), (LateStartFifoDrive, None, 10)], indirect=True)
def test_a_trajectory_keeps_no_more_set_points_in_flight_than_the_drive_states_its_fifo_holds(hardware_like):
    table, drives = hardware_like  # 10-ms points: a second's lead would be 100 of them against 16 places
    trajectory = turn(math.radians(20.0), math.radians(30.0), math.radians(60.0), math.radians(600.0))
    run = run_trajectory(table, trajectory)
    outer = drives["outer"]
    assert outer.lost == 0 and outer.deepest <= StatedFifoDrive.SIZE
    counts = table.station.turntable.axes["outer"].rad_per_count
    expected = np.round((run.starts[0] + trajectory.samples(0.01)[:, 0]) / counts).astype(int)
    assert outer.received == expected.tolist()  # every point arrived and was kept
    assert math.degrees(run.positions[-1, 0] - run.starts[0]) == pytest.approx(30.0, abs=1 / 3600)
    assert "interpolation FIFO 16 set-points" in table.axes["outer"].setup.summary()  # as the record notes it


@pytest.mark.parametrize("hardware_like", [(InterpolatingDrive, None, 50)], indirect=True)
def test_a_trajectory_on_a_drive_that_states_no_fifo_and_none_declared_is_refused_before_any_frame(hardware_like):
    table, drives = hardware_like  # mode 7, but no 60C4h and no interpolation_fifo in the station file
    sent = len(table.master.recorder.sent_frames())
    with pytest.raises(SoftLimitError, match=r"outer: trajectory: .*0x60C4:1 maximum buffer size.*nan"):
        run_trajectory(table, turn(math.radians(10.0), math.radians(5.0), math.radians(60.0)))
    assert not [m for m in table.master.recorder.sent_frames()[sent:] if m.arbitration_id & 0x780 in (0x400, 0x600)]
    assert drives["outer"].value(0x6061) != 7 and not drives["outer"].received


def test_a_trajectory_on_an_independent_drive_without_interpolated_position_mode_is_refused(hardware_like):
    table, drives = hardware_like  # profile position only: no 60C1h, so no RPDO carries a set-point
    sent = len(table.master.recorder.sent_frames())
    with pytest.raises(SoftLimitError, match=r"outer: trajectory: .*interpolated position mode"):
        run_trajectory(table, turn(math.radians(10.0), math.radians(5.0), math.radians(60.0)))
    assert not [m for m in table.master.recorder.sent_frames()[sent:] if m.arbitration_id & 0x780 in (0x400, 0x600)]
    assert drives["outer"].value(0x6061) != 7


def test_the_close_waits_for_the_independent_drives_to_report_the_shutdown(hardware_like):
    table, drives = hardware_like
    table.move_to(outer=math.radians(5.0))
    table.master.close()  # the fixture's close after this one sends nothing more
    assert table.master.fault is None  # every drive reported the shutdown in time: no quick stop
    for name, drive in drives.items():
        assert drive.value(0x6041) & 0x6F == 0x21, name  # READY TO SWITCH ON, as the drive itself says
        assert table.axes[name].state.name == "READY_TO_SWITCH_ON", name  # and as the bench last read it
