"""The simulated unit's core behind its serial port: the model, its messages and its memory.

Implements :class:`bench.sim.unit.core_interface.UnitCore` on a :class:`SimulatedUnit`. The
non-volatile memory is a JSON coefficient file (the format of ``bench unit calibration``): a
restart reloads it, a store writes it and bumps the version, so coefficients survive power
cycles exactly as a real unit's do.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from bench.gyrocompass.calibration import Calibration as SiCalibration
from bench.gyrocompass.calibration import TriadCalibration as SiTriad
from bench.gyrocompass.output import Output
from bench.sgunit import calfile
from bench.sgunit.messages import Attitude, Calibration, Identity, RawData, StatusFlags
from bench.sgunit.si import triad_from_si, triad_to_si
from bench.sim.unit.core_interface import OutputConfig
from bench.sim.unit.definition import UnitDefinition
from bench.sim.unit.model import SimulatedUnit
from bench.physics.earth import Site
from bench.sim.unit.motion import Motion


def to_si(calibration: Calibration) -> SiCalibration:
    return SiCalibration(SiTriad(*triad_to_si(calibration.gyro, "gyro")),
                         SiTriad(*triad_to_si(calibration.accel, "accel")), calibration.version)


def from_si(calibration: SiCalibration) -> Calibration:
    g, a = calibration.gyro, calibration.accel
    return Calibration(triad_from_si(g.bias, g.scale_factor, g.misalignment, "gyro"),
                       triad_from_si(a.bias, a.scale_factor, a.misalignment, "accel"), calibration.version)


class NonVolatileMemory:
    """The unit's stored coefficients: a JSON file, or nothing (all zero, version 0)."""

    def __init__(self, path: Path | None) -> None:
        self.path = path

    def load(self) -> SiCalibration:
        if self.path is None or not self.path.exists():
            return SiCalibration()
        stored = calfile.load(self.path)
        stored.version = int(json.loads(self.path.read_text()).get("version", 0))
        return to_si(stored)

    def store(self, calibration: SiCalibration) -> SiCalibration:
        """Write ``calibration`` with the next version number; return what is now stored."""
        version = self.load().version + 1
        stored = SiCalibration(calibration.gyro, calibration.accel, version)
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.path.write_text(json.dumps(calfile.to_dict(from_si(stored)), indent=2))
        return stored


class SimulatedUnitCore:
    """A simulated SG unit as its serial server sees it."""

    def __init__(self, definition: UnitDefinition, site: Site, motion: Motion, seed: int = 0,
                 memory: Path | None = None, block_s: float = 0.1) -> None:
        self.definition = definition
        self.sample_rate_hz = definition.sample_rate_hz
        self.block_samples = int(round(block_s * self.sample_rate_hz))
        per_update = self.sample_rate_hz / definition.algorithm.update_rate_hz
        if self.block_samples % per_update:
            raise ValueError(f"block of {block_s} s is not a whole number of algorithm updates")
        self.block_s = self.block_samples / self.sample_rate_hz
        self.memory = NonVolatileMemory(memory)
        self.stored = self.memory.load()
        self.unit = SimulatedUnit(definition, site, motion, seed, self.stored)
        self.output = OutputConfig()
        self._raw_sum = IncrementSum()

    def identity(self) -> Identity:
        d = self.definition
        return Identity(d.serial, d.model, d.firmware, self.stored.version, d.sample_rate_hz)

    def advance(self) -> list[Attitude | RawData]:
        first = self.unit.motion_samples + 1  # the stamp's sample count survives power cycles
        step = self.unit.step(self.block_samples)
        power_on_offset = self.unit.motion_samples - self.unit.samples
        outputs = {round(o.time * self.sample_rate_hz): o for o in step.outputs}
        messages: list[Attitude | RawData] = []
        for k in range(self.block_samples):
            index = first + k
            if self.output.raw_rate_hz:
                self._raw_sum += step.dtheta[k], step.dv[k]
                if self.output.raw_due(index, self.sample_rate_hz):
                    messages.append(self._raw(index))
            if self.output.attitude_due(index, self.sample_rate_hz) or self.output.nmea_due(index, self.sample_rate_hz):
                output = outputs.get(index - power_on_offset)
                if output is not None:
                    messages.append(self._attitude(output, index))
        return messages

    def restart(self) -> None:
        self.stored = self.memory.load()
        self.unit.calibration = self.stored
        self.unit.power_on()

    def start_alignment(self) -> None:
        self.unit.start_alignment()

    def read_calibration(self) -> Calibration:
        in_use = from_si(self.unit.calibration)
        in_use.version = self.stored.version
        return in_use

    def write_calibration(self, calibration: Calibration) -> None:
        calibration.check()
        self.unit.calibration = to_si(calibration)

    def store_calibration(self) -> None:
        self.stored = self.memory.store(self.unit.calibration)
        self.unit.calibration = self.stored

    def set_output(self, config: OutputConfig) -> None:
        update = self.definition.algorithm.update_rate_hz
        for name, rate in (("attitude", config.attitude_rate_hz), ("NMEA", config.nmea_rate_hz)):
            if rate and (rate > update or abs(update / rate - round(update / rate)) > 1e-9):
                raise ValueError(f"{name} rate {rate} Hz must divide the algorithm's {update:g} Hz update rate")
        self.output = config
        self._raw_sum = IncrementSum()  # the next raw message covers its own period only

    def _stamp(self, index: int) -> int:
        return round(index * 1e6 / self.sample_rate_hz)

    def _attitude(self, output: Output, index: int) -> Attitude:
        return Attitude(self._stamp(index), math.degrees(output.heading), math.degrees(output.pitch),
                        math.degrees(output.roll), output.attitude, int(output.stage),
                        StatusFlags(int(output.status)), math.degrees(output.latitude))

    def _raw(self, index: int) -> RawData:
        """Corrected increments summed since the previous raw message."""
        dtheta, dv, samples = self._raw_sum.take()
        return RawData(self._stamp(index), round(samples * 1e6 / self.sample_rate_hz),
                       tuple(float(v) for v in dtheta), tuple(float(v) for v in dv),
                       self.definition.temperature_c)


class IncrementSum:
    """Running sums of gyro and accelerometer increments between two raw-data messages."""

    def __init__(self) -> None:
        self.dtheta = np.zeros(3)
        self.dv = np.zeros(3)
        self.samples = 0

    def __iadd__(self, sample: tuple[np.ndarray, np.ndarray]) -> "IncrementSum":
        self.dtheta += sample[0]
        self.dv += sample[1]
        self.samples += 1
        return self

    def take(self) -> tuple[np.ndarray, np.ndarray, int]:
        taken = (self.dtheta, self.dv, self.samples)
        self.dtheta, self.dv, self.samples = np.zeros(3), np.zeros(3), 0
        return taken
