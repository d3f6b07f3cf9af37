"""The socketcand bridge: python-can's socketcand client and canopen talk to a virtual bus across TCP."""

from __future__ import annotations

import socket
import time
import uuid
from collections.abc import Callable, Iterator

import can
import canopen
import pytest
from canopen.objectdictionary import UNSIGNED32, ODVariable

from bench.sim.can_bridge import SocketcandBridge

Connect = Callable[[], can.BusABC]


@pytest.fixture
def channel() -> str:
    return f"bridge-test-{uuid.uuid4().hex[:8]}"


@pytest.fixture
def bridge(channel: str) -> Iterator[SocketcandBridge]:
    with SocketcandBridge(channel) as served:
        yield served


@pytest.fixture
def peer(channel: str, bridge: SocketcandBridge) -> Iterator[can.BusABC]:
    """A plain virtual-bus participant on the bridged channel (the simulated station's side)."""
    bus = can.Bus(interface="virtual", channel=channel, ignore_config=True)
    yield bus
    bus.shutdown()


@pytest.fixture
def connect(bridge: SocketcandBridge) -> Iterator[Connect]:
    """Opens python-can socketcand clients to the bridge; shuts them all down afterwards."""
    opened: list[can.BusABC] = []

    def open_client() -> can.BusABC:
        bus = can.Bus(interface="socketcand", host="127.0.0.1", port=bridge.port, channel="vcan0")
        opened.append(bus)
        return bus

    yield open_client
    for bus in opened:
        bus.shutdown()


def receive(bus: can.BusABC, timeout: float = 2.0) -> can.Message:
    msg = bus.recv(timeout)
    assert msg is not None, "no frame arrived"
    return msg


def wait_for(condition: Callable[[], bool], timeout: float = 2.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "condition not reached"
        time.sleep(0.01)


def assert_same_frame(got: can.Message, sent: can.Message) -> None:
    assert (got.arbitration_id, got.is_extended_id, got.dlc, bytes(got.data)) == (
        sent.arbitration_id, sent.is_extended_id, sent.dlc, bytes(sent.data)
    )
    assert not got.is_remote_frame and not got.is_error_frame


def raw_handshake(port: int) -> socket.socket:
    """A hand-written socketcand client, to send what python-can never would."""
    sock = socket.create_connection(("127.0.0.1", port), timeout=2.0)
    assert sock.recv(256) == b"< hi >"
    sock.sendall(b"< open vcan0 >")
    assert sock.recv(256) == b"< ok >"
    sock.sendall(b"< rawmode >")
    assert sock.recv(256) == b"< ok >"
    return sock


FRAMES = [
    can.Message(arbitration_id=ident, is_extended_id=extended, data=bytes(range(0xA0, 0xA0 + dlc)))
    for extended, ident in ((False, 0x000), (False, 0x7FF), (True, 0x00000123), (True, 0x1FFFFFFF))
    for dlc in range(9)
]


def test_frames_cross_both_ways_standard_extended_dlc_0_to_8(peer: can.BusABC, connect: Connect) -> None:
    client = connect()
    for frame in FRAMES:
        client.send(frame)
        assert_same_frame(receive(peer), frame)
    for frame in FRAMES:
        peer.send(frame)
        got = receive(client)
        assert_same_frame(got, frame)
        assert abs(got.timestamp - time.time()) < 5.0
    assert peer.recv(0.05) is None and client.recv(0.05) is None  # nothing extra, nothing echoed


def test_burst_arrives_complete_and_in_order(peer: can.BusABC, connect: Connect) -> None:
    client = connect()
    sent = [can.Message(arbitration_id=0x181, is_extended_id=False, data=n.to_bytes(2, "big")) for n in range(2000)]
    for frame in sent:
        peer.send(frame)
    assert [int.from_bytes(receive(client).data, "big") for _ in sent] == list(range(2000))
    for frame in sent:
        client.send(frame)
    assert [int.from_bytes(receive(peer).data, "big") for _ in sent] == list(range(2000))


def test_two_clients_see_each_others_frames_not_their_own(
    bridge: SocketcandBridge, peer: can.BusABC, connect: Connect
) -> None:
    first, second = connect(), connect()
    wait_for(lambda: bridge.client_count == 2)
    to_second = can.Message(arbitration_id=0x601, is_extended_id=False, data=b"\x40\x00\x10\x00")
    first.send(to_second)
    assert_same_frame(receive(second), to_second)
    assert_same_frame(receive(peer), to_second)
    to_first = can.Message(arbitration_id=0x18FF0001, is_extended_id=True, data=b"\x01")
    second.send(to_first)
    assert_same_frame(receive(first), to_first)
    assert_same_frame(receive(peer), to_first)
    from_station = can.Message(arbitration_id=0x701, is_extended_id=False, data=b"\x05")
    peer.send(from_station)
    assert_same_frame(receive(first), from_station)
    assert_same_frame(receive(second), from_station)
    assert first.recv(0.05) is None and second.recv(0.05) is None


def test_canopen_sdo_across_the_bridge(bridge: SocketcandBridge, channel: str) -> None:
    def dictionary() -> canopen.ObjectDictionary:
        od = canopen.ObjectDictionary()
        variable = ODVariable("Position", 0x6064, 0)
        variable.data_type = UNSIGNED32
        variable.access_type = "rw"
        variable.default = 0
        od.add_object(variable)
        return od

    station, bench = canopen.Network(), canopen.Network()
    station.NOTIFIER_CYCLE = bench.NOTIFIER_CYCLE = 0.05  # canopen's 1 s default makes disconnect slow
    station.connect(interface="virtual", channel=channel, ignore_config=True)
    bench.connect(interface="socketcand", host="127.0.0.1", port=bridge.port, channel="vcan0")
    try:
        drive = canopen.LocalNode(3, dictionary())
        station.add_node(drive)
        drive.sdo["Position"].raw = 0x12345678
        remote = bench.add_node(canopen.RemoteNode(3, dictionary()))
        assert remote.sdo["Position"].raw == 0x12345678  # expedited upload
        remote.sdo["Position"].raw = 0xCAFE0001  # expedited download
        assert drive.sdo["Position"].raw == 0xCAFE0001
    finally:
        bench.disconnect()
        station.disconnect()


def test_garbage_is_counted_and_skipped(bridge: SocketcandBridge, peer: can.BusABC, connect: Connect) -> None:
    listener = connect()
    sock = raw_handshake(bridge.port)
    try:
        sock.sendall(
            b"not a message\n"  # text outside < >
            b"< bogus >"  # unknown command
            b"< send 12Z 1 00 >"  # id not hex
            b"< send 123 2 01 >"  # fewer data bytes than LEN
            b"< send 800 0 >"  # standard id out of range
            b"< send 123 9 1 2 3 4 5 6 7 8 9 >"  # LEN > 8
            b"\xff\xfe< send 321 2 AB C >"  # non-ASCII before a good frame
        )
        got = receive(peer)
        assert (got.arbitration_id, bytes(got.data)) == (0x321, b"\xab\x0c")
        assert bytes(receive(listener).data) == b"\xab\x0c"
        wait_for(lambda: bridge.bad_lines == 7)
        sock.sendall(b"< send 1ABCDEF0 1 7 >")  # the same connection still works
        got = receive(peer)
        assert (got.arbitration_id, got.is_extended_id, bytes(got.data)) == (0x1ABCDEF0, True, b"\x07")
        sock.sendall(b"< echo >")
        assert sock.recv(256).endswith(b"< echo >")
    finally:
        sock.close()
    assert bridge.bad_lines == 7


def test_wrong_bus_name_is_refused(bridge: SocketcandBridge) -> None:
    with pytest.raises(can.CanError):
        can.Bus(interface="socketcand", host="127.0.0.1", port=bridge.port, channel="can7")
    wait_for(lambda: bridge.client_count == 0)


def test_remote_frames(bridge: SocketcandBridge, peer: can.BusABC, connect: Connect) -> None:
    client = connect()
    client.send(can.Message(arbitration_id=0x705, is_extended_id=False, is_remote_frame=True, dlc=1))
    got = receive(peer)
    assert (got.arbitration_id, got.is_remote_frame, got.dlc) == (0x705, True, 1)
    peer.send(can.Message(arbitration_id=0x705, is_extended_id=False, is_remote_frame=True, dlc=1))
    wait_for(lambda: bridge.unsupported_frames == 1)  # raw mode cannot carry it to the client
    peer.send(can.Message(arbitration_id=0x185, is_extended_id=False, data=b"\x01"))
    assert receive(client).arbitration_id == 0x185


def test_disconnect_and_reconnect(bridge: SocketcandBridge, peer: can.BusABC, connect: Connect) -> None:
    first = connect()
    frame = can.Message(arbitration_id=0x281, is_extended_id=False, data=b"\x11\x22")
    first.send(frame)
    assert_same_frame(receive(peer), frame)
    first.shutdown()
    abrupt = raw_handshake(bridge.port)
    abrupt.sendall(b"< send 123 8 01 02")  # half a message, then gone
    abrupt.close()
    wait_for(lambda: bridge.client_count == 0)
    peer.send(frame)  # nobody listening: must not disturb the bridge
    second = connect()
    second.send(frame)
    assert_same_frame(receive(peer), frame)
    peer.send(frame)
    assert_same_frame(receive(second), frame)
    assert peer.recv(0.05) is None  # the half message was never sent


def test_close_with_clients_connected_is_quick_and_frees_the_port(channel: str) -> None:
    bridge = SocketcandBridge(channel)
    port = bridge.port
    assert port > 0 and bridge.host == "127.0.0.1"
    client = can.Bus(interface="socketcand", host="127.0.0.1", port=port, channel="vcan0")
    raw = raw_handshake(port)
    wait_for(lambda: bridge.client_count == 2)
    started = time.monotonic()
    bridge.close()
    bridge.close()  # idempotent
    assert time.monotonic() - started < 5.0  # a hang guard only: close does not wait for the clients to go
    assert raw.recv(256) == b""  # the bridge hung up
    raw.close()
    client.shutdown()
    with SocketcandBridge(channel, port=port) as again:  # same port, same channel, fresh bridge
        assert again.port == port
