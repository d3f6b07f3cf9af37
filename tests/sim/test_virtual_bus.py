"""The simulated stations' bus delivers what python-can's virtual bus delivers, on the same channels."""

from __future__ import annotations

import uuid

import can

from bench.sim.virtual_bus import INTERFACE, SimulationBus

FIELDS = ("arbitration_id", "is_extended_id", "is_remote_frame", "is_error_frame", "dlc", "data", "is_fd",
          "is_rx", "bitrate_switch", "error_state_indicator", "channel")


def test_a_frame_arrives_as_the_virtual_bus_delivers_it_and_stays_the_receivers_own():
    channel = f"bus-test-{uuid.uuid4().hex}"
    ours = can.Bus(interface=INTERFACE, channel=channel, ignore_config=True, preserve_timestamps=True)
    theirs = can.Bus(interface="virtual", channel=channel, ignore_config=True, preserve_timestamps=True)
    listener = can.Bus(interface="virtual", channel=channel, ignore_config=True)
    try:
        assert isinstance(ours, SimulationBus)
        sent = can.Message(timestamp=12.5, arbitration_id=0x401, data=[1, 2, 3, 4], is_extended_id=False)
        ours.send(sent)
        from_ours = [bus.recv(1.0) for bus in (theirs, listener)]
        theirs.send(sent)
        from_theirs = [bus.recv(1.0) for bus in (ours, listener)]
        for a, b in zip(from_ours, from_theirs):  # the same fields, frame for frame, whichever bus sent it
            assert {f: getattr(a, f) for f in FIELDS} == {f: getattr(b, f) for f in FIELDS}
            assert a.timestamp == b.timestamp == 12.5
        assert from_ours[0].is_rx and bytes(from_ours[0].data) == b"\x01\x02\x03\x04"
        sent.data[0] = 99  # the sender changes its frame afterwards: the copies do not change
        from_ours[1].data[1] = 77  # nor does one receiver's change reach another
        assert from_ours[0].data == bytearray([1, 2, 3, 4])
        assert ours.recv(0.0) is None  # no echo of its own frame
    finally:
        for bus in (ours, theirs, listener):
            bus.shutdown()
