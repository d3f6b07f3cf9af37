"""One example of every message, with values that exercise signs, wrap-around and full ranges."""

from __future__ import annotations

from bench.sgunit.messages import (
    Ack, Attitude, Calibration, GetIdentity, Identity, Nak, NakReason, RawData, ReadCalibration, Restart, SetOutput,
    StartAlignment, StatusFlags, StoreCalibration, TriadCalibration, WriteCalibration,
)

CALIBRATION = Calibration(
    TriadCalibration((0.5, -0.25, 1.125), (120.0, -80.5, 33.0), ((0.0, 0.1, -0.2), (0.3, 0.0, 0.4), (-0.5, 0.6, 0.0))),
    TriadCalibration((-150.0, 75.5, 20.0), (10.0, 20.0, -30.0), ((0.0, -1.0, 2.0), (3.0, 0.0, -4.0), (5.0, 6.0, 0.0))),
    version=7)

MESSAGES = [
    Attitude(36_000_000_123, 359.9999999, -89.1234567, 179.9999999, (0.5, -0.5, 0.5, -0.5), 3,
             StatusFlags.ALIGNED | StatusFlags.ATTITUDE_VALID, -51.5300001),
    RawData(18_446_744_073_709_551_615, 10_000, (1.5e-7, -2.5e-8, 3.0e-6), (0.001, -0.002, -0.0980665), 41.25),
    Identity("SG-0042", "SG-3000", "2.7.1", 12, 200.0),
    CALIBRATION,
    Ack(0x84, 255),
    Nak(0x86, 0, int(NakReason.BAD_PARAMETER)),
    GetIdentity(), Restart(), StartAlignment(), SetOutput(100, 200, 10), ReadCalibration(),
    WriteCalibration(CALIBRATION), StoreCalibration(),
]
