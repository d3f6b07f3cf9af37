"""Round trips through the socketcand bridge: prints frames/s, asserts nothing.

A python-can socketcand client sends frames; an echo thread on the virtual side sends each one
back; the client receives it. Two figures: one frame in flight at a time (latency bound) and up to
WINDOW in flight (throughput bound), plus canopen SDO uploads per second through the bridge.
Run: .venv/bin/python benchmarks/can_bridge_speed.py
"""

from __future__ import annotations

import logging
import threading
import time

import can
import canopen
from canopen.objectdictionary import UNSIGNED32, ODVariable

from bench.sim.can_bridge import SocketcandBridge

CHANNEL = "can-bridge-speed"
WINDOW = 64


def echo(stop: threading.Event) -> None:
    bus = can.Bus(interface="virtual", channel=CHANNEL, ignore_config=True)
    try:
        while not stop.is_set():
            msg = bus.recv(0.05)
            if msg is not None:
                bus.send(can.Message(arbitration_id=msg.arbitration_id + 1, is_extended_id=False, data=msg.data))
    finally:
        bus.shutdown()


def ping_pong(client: can.BusABC, count: int) -> float:
    start = time.perf_counter()
    for n in range(count):
        client.send(can.Message(arbitration_id=0x100, is_extended_id=False, data=n.to_bytes(8, "little")))
        reply = client.recv(2.0)
        assert reply is not None and reply.arbitration_id == 0x101
    return count / (time.perf_counter() - start)


def windowed(client: can.BusABC, count: int) -> float:
    sent = threading.Semaphore(WINDOW)
    received = 0

    def receive() -> None:
        nonlocal received
        while received < count:
            if client.recv(2.0) is None:
                return
            received += 1
            sent.release()

    reader = threading.Thread(target=receive)
    start = time.perf_counter()
    reader.start()
    for n in range(count):
        sent.acquire()
        client.send(can.Message(arbitration_id=0x100, is_extended_id=False, data=n.to_bytes(8, "little")))
    reader.join()
    elapsed = time.perf_counter() - start
    if received != count:
        print(f"  lost {count - received} of {count} frames")
    return received / elapsed


def sdo_rate(port: int, count: int) -> float:
    od = canopen.ObjectDictionary()
    variable = ODVariable("Position", 0x6064, 0)
    variable.data_type, variable.access_type, variable.default = UNSIGNED32, "rw", 0
    od.add_object(variable)
    station, bench = canopen.Network(), canopen.Network()
    station.NOTIFIER_CYCLE = bench.NOTIFIER_CYCLE = 0.05
    station.connect(interface="virtual", channel=CHANNEL + "-sdo", ignore_config=True)
    bench.connect(interface="socketcand", host="127.0.0.1", port=port, channel="vcan0")
    try:
        station.add_node(canopen.LocalNode(3, od))
        remote = bench.add_node(canopen.RemoteNode(3, od))
        start = time.perf_counter()
        for _ in range(count):
            remote.sdo["Position"].raw
        return count / (time.perf_counter() - start)
    finally:
        bench.disconnect()
        station.disconnect()


def main() -> None:
    # python-can's client warns whenever one 1024-byte read splits a message, frequent at full load
    logging.getLogger("can.interfaces.socketcand.socketcand").setLevel(logging.ERROR)
    stop = threading.Event()
    echoer = threading.Thread(target=echo, args=(stop,))
    echoer.start()
    try:
        with SocketcandBridge(CHANNEL) as bridge:
            client = can.Bus(interface="socketcand", host="127.0.0.1", port=bridge.port, channel="vcan0")
            try:
                ping_pong(client, 200)  # warm up
                print(f"one in flight:        {ping_pong(client, 5000):8.0f} round trips/s")
                print(f"{WINDOW} in flight:         {windowed(client, 50000):8.0f} round trips/s")
            finally:
                client.shutdown()
            print(f"dropped by the bridge: {bridge.dropped_frames}, bad lines: {bridge.bad_lines}")
        with SocketcandBridge(CHANNEL + "-sdo") as bridge:
            print(f"canopen SDO uploads:  {sdo_rate(bridge.port, 2000):8.0f} /s")
    finally:
        stop.set()
        echoer.join()


if __name__ == "__main__":
    main()
