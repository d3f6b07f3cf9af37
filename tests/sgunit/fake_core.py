"""A deterministic test double of the unit core: known attitude, heading a known function of time.

Not the product (the lead's core runs the gyrocompass model); this one exists so the
serial side can be tested against values computed independently here.
"""

from __future__ import annotations

import math
from dataclasses import replace

from bench.sgunit.messages import Attitude, Calibration, Identity, RawData, Stage, StatusFlags
from bench.sim.unit.core_interface import OutputConfig


def heading_at(time_us: int, heading0: float, rate_dps: float) -> float:
    return (heading0 + rate_dps * time_us * 1e-6) % 360.0


def quaternion_zyx(heading: float, pitch: float, roll: float) -> tuple[float, float, float, float]:
    """Body->NED quaternion, scalar first, from ZYX Euler angles in degrees."""
    h, p, r = (math.radians(a) / 2.0 for a in (heading, pitch, roll))
    ch, sh, cp, sp, cr, sr = math.cos(h), math.sin(h), math.cos(p), math.sin(p), math.cos(r), math.sin(r)
    return (ch * cp * cr + sh * sp * sr, ch * cp * sr - sh * sp * cr,
            ch * sp * cr + sh * cp * sr, sh * cp * cr - ch * sp * sr)


class FakeCore:
    def __init__(self, *, sample_rate_hz: float = 100.0, block_s: float = 0.1, heading0: float = 30.0,
                 heading_rate_dps: float = 0.01, pitch: float = 5.0, roll: float = -3.0,
                 align_s: float = 2.0) -> None:
        self.sample_rate_hz = sample_rate_hz
        self.block_s = block_s
        self.heading0 = heading0
        self.heading_rate_dps = heading_rate_dps
        self.pitch = pitch
        self.roll = roll
        self.align_s = align_s
        self.index = 0
        self.config = OutputConfig()
        self.stored = Calibration()
        self.active = Calibration()
        self.restarts = 0
        self.alignment_start_us = 0

    def time_us(self, index: int) -> int:
        return round(index * 1e6 / self.sample_rate_hz)

    def identity(self) -> Identity:
        return Identity("SG-TEST-0001", "FakeCore", "0.1.0", self.stored.version, self.sample_rate_hz)

    def attitude(self, index: int) -> Attitude:
        t = self.time_us(index)
        heading = heading_at(t, self.heading0, self.heading_rate_dps)
        aligned = t - self.alignment_start_us >= self.align_s * 1e6
        flags = StatusFlags.ATTITUDE_VALID | (StatusFlags.ALIGNED if aligned else StatusFlags(0))
        return Attitude(t, heading, self.pitch, self.roll, quaternion_zyx(heading, self.pitch, self.roll),
                        int(Stage.OPERATIONAL if aligned else Stage.COARSE_ALIGNMENT), flags, 51.5)

    def raw(self, index: int, samples: int) -> RawData:
        period = self.time_us(index) - self.time_us(index - samples)
        dt = period * 1e-6
        bias_dph = 1.0 + self.restarts - self.active.gyro.bias[0]
        rate = math.radians(bias_dph / 3600.0)
        return RawData(self.time_us(index), period, (rate * dt, 0.0, 0.0), (0.0, 0.0, -9.80665 * dt), 25.0)

    def advance(self) -> list[Attitude | RawData]:
        out: list[Attitude | RawData] = []
        fs = self.sample_rate_hz
        for _ in range(round(self.block_s * fs)):
            self.index += 1
            i = self.index
            if self.config.attitude_due(i, fs) or self.config.nmea_due(i, fs):
                out.append(self.attitude(i))
            if self.config.raw_due(i, fs):
                out.append(self.raw(i, round(fs / self.config.raw_rate_hz)))
        return out

    def restart(self) -> None:
        self.restarts += 1
        self.active = self.stored
        self.alignment_start_us = self.time_us(self.index)

    def start_alignment(self) -> None:
        self.alignment_start_us = self.time_us(self.index)

    def read_calibration(self) -> Calibration:
        return replace(self.active, version=self.stored.version)

    def write_calibration(self, calibration: Calibration) -> None:
        self.active = calibration

    def store_calibration(self) -> None:
        self.stored = replace(self.active, version=self.stored.version + 1)
        self.active = self.stored

    def set_output(self, config: OutputConfig) -> None:
        self.config = config
