"""Several benches on one served unit (``--unit-transport socket``, issue 30): each receives the unit's output
stream, and only the replies to its own commands; a reply for a client that left goes nowhere."""

from __future__ import annotations

import socket
import time

from bench.sgunit.codec import FrameEncoder
from bench.sgunit.messages import (
    Ack, Attitude, Calibration, GetIdentity, Identity, Nak, NakReason, ReadCalibration, SetOutput,
)
from bench.sgunit.parser import FrameParser
from bench.sim.unit.core_interface import OutputConfig
from bench.sim.unit.serial_server import SerialServer


class Client:
    """A raw connection with its own sequence numbers (``first``, counting up) and its own parser."""

    def __init__(self, url: str, first: int) -> None:
        host, port = url.removeprefix("socket://").split(":")
        self.sock = socket.create_connection((host, int(port)), timeout=5.0)
        self.encoder, self.parser = FrameEncoder(), FrameParser()
        self.encoder.sequence = first
        self.sent: dict[int, int] = {}  # sequence: command type byte
        self.received: list = []

    def send(self, message, type_byte: int) -> None:
        sequence, frame = self.encoder.encode(message)
        self.sent[sequence] = type_byte
        self.sock.sendall(frame)

    def read_for(self, seconds: float) -> None:
        self.sock.settimeout(0.05)
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                data = self.sock.recv(65536)
            except TimeoutError:
                continue
            self.received += self.parser.feed(data)

    def replies(self) -> list:
        return [m for m in self.received if isinstance(m, (Ack, Nak, Identity, Calibration))]


def test_each_client_receives_the_stream_and_only_its_own_replies(core):
    with SerialServer(core, transport="socket", output=OutputConfig(10, 0, 0)) as server:
        a, b = Client(server.url, first=6), Client(server.url, first=200)
        a.send(GetIdentity(), 0x81)
        b.send(SetOutput(7, 0, 0), 0x84)  # 7 Hz does not divide 100 Hz: NAK
        a.send(ReadCalibration(), 0x85)
        b.send(GetIdentity(), 0x81)
        b.send(SetOutput(10, 0, 0), 0x84)
        for client in (a, b):
            client.read_for(1.0)
        late = Client(server.url, first=50)
        late.send(GetIdentity(), 0x81)
        late.sock.close()  # gone before its reply: the reply goes nowhere, the others are not sent it
        for client in (a, b):
            client.read_for(0.5)
        for client in (a, b):
            acks = [(m.command, m.sequence) for m in client.replies() if isinstance(m, (Ack, Nak))]
            assert sorted(acks) == sorted((t, s) for s, t in client.sent.items())  # each of its own, once
            assert sum(isinstance(m, Attitude) for m in client.received) >= 5  # and the stream
        assert [type(m) for m in a.replies()] == [Identity, Ack, Calibration, Ack]
        assert [type(m) for m in b.replies()] == [Nak, Identity, Ack, Ack]
        assert [m.reason for m in b.replies() if isinstance(m, Nak)] == [NakReason.BAD_PARAMETER]
        a.sock.close()
        b.sock.close()
    assert server.error is None
