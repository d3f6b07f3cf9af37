"""The simulated unit's core behind its serial port: the model, its messages and its memory.

Implements :class:`bench.sim.unit.core_interface.UnitCore` on a :class:`SimulatedUnit`. The
non-volatile memory is a JSON coefficient file (the format of ``bench unit calibration``, plus
the power-on count): a restart reloads it, a store writes it and bumps the version, so
coefficients survive power cycles exactly as a real unit's do, and every power-on, in whatever
process, draws new turn-on biases (a resumed campaign never repeats an earlier run's draws).

Attitude goes out at any rate that divides the sample rate (docs/sg-protocol.md 5.3, 6.4):
between two updates of the computer (10 Hz) the last update's attitude is propagated with the
corrected gyro increments of the samples since and the Earth's rotation, as a strapdown unit's
fast attitude output is.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import threading
from functools import lru_cache
from pathlib import Path
from urllib.parse import quote

import numpy as np

from bench.checked_toml import ConfigError
from bench.gyrocompass.calibration import SiCalibration
from bench.gyrocompass.calibration import SiTriadCalibration as SiTriad
from bench.gyrocompass.output import Output, Status
from bench.physics import attitude as att
from bench.physics.earth import EARTH_RATE
from bench.sgunit import calfile
from bench.sgunit.messages import Attitude, Calibration, Identity, RawData, StatusFlags
from bench.sgunit.si import triad_to_si
from bench.sim.unit.core_interface import OutputConfig
from bench.sim.unit.definition import UnitDefinition
from bench.sim.unit.model import SimulatedUnit
from bench.physics.earth import Site
from bench.sim.unit.motion import Motion


def to_si(calibration: Calibration) -> SiCalibration:
    return SiCalibration(SiTriad(*triad_to_si(calibration.gyro, "gyro")),
                         SiTriad(*triad_to_si(calibration.accel, "accel")), calibration.version)


def memory_file(folder: Path, serial: str) -> Path:
    """``folder/<serial>.json`` with the serial made one safe file name: percent-encoded (``/``,
    ``\\``, NUL and every other character outside ``[A-Za-z0-9_.~-]``; a leading ``.`` too, so
    ``..`` or a hidden name cannot arise). One serial, one file; no serial reaches outside ``folder``."""
    name = quote(serial, safe="")
    if name.startswith("."):
        name = "%2E" + name[1:]
    if not name:
        raise ValueError("a unit serial number may not be empty")
    path = folder / f"{name}.json"
    if path.parent != folder or os.sep in name or (os.altsep and os.altsep in name):
        raise ValueError(f"serial number {serial!r} does not make a file name inside {folder}")
    return path


POWER_ONS_KEY = "power_ons"


class NonVolatileMemory:
    """The unit's stored coefficients and power-on count: a JSON file, or nothing (all zero, version 0)."""

    def __init__(self, path: Path | None) -> None:
        self.path = path

    def _read(self) -> dict:
        if self.path is None or not self.path.exists():
            return {}
        try:
            data = json.loads(self.path.read_text())
        except json.JSONDecodeError as exc:
            raise ConfigError(self.path, "", f"the simulated unit's memory as JSON ({exc})") from None
        if not isinstance(data, dict):
            raise ConfigError(self.path, "", "a JSON object")
        return data

    def load(self) -> Calibration:
        """The stored coefficients, as written (protocol units: read back bit for bit), with their version."""
        data = self._read()
        data.pop(POWER_ONS_KEY, None)
        if not data:
            return Calibration()
        stored = calfile.from_dict(data, self.path)
        stored.version = int(data.get("version", 0))
        return stored

    def power_ons(self) -> int:
        """Power-ons so far (0 for a new unit)."""
        count = self._read().get(POWER_ONS_KEY, 0)
        if not isinstance(count, int) or isinstance(count, bool) or count < 0:
            raise ConfigError(self.path, POWER_ONS_KEY, "a non-negative integer", count)
        return count

    def store(self, calibration: Calibration) -> Calibration:
        """Write ``calibration`` with the next version number; return what is now stored."""
        stored = Calibration(calibration.gyro, calibration.accel, self.load().version + 1)
        self._write({**calfile.to_dict(stored), POWER_ONS_KEY: self._read().get(POWER_ONS_KEY, 0)})
        return stored

    def count_power_on(self, power_ons: int) -> None:
        """Remember that the unit has been powered on ``power_ons`` times."""
        self._write({**self._read(), POWER_ONS_KEY: power_ons})

    def _write(self, data: dict) -> None:
        if self.path is None:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        # a temporary of this writer's own: two writers of one memory (a campaign and the one resuming it, two
        # processes on one unit folder) once shared a name, and the second's rename found the first's gone
        temporary = self.path.with_name(f"{self.path.name}.{os.getpid()}-{threading.get_ident()}.tmp")
        temporary.write_text(json.dumps(data, indent=2))
        os.replace(temporary, self.path)  # a crash leaves the old memory or the new one, never half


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
        self.in_use = self.stored
        """The coefficients in use as the bench wrote them (the model runs on their SI conversion)."""
        self.unit = SimulatedUnit(definition, site, motion, seed, to_si(self.stored),
                                  power_ons=self.memory.power_ons())
        self.memory.count_power_on(self.unit.power_ons)
        self.output = OutputConfig()
        self.from_nvm = True
        """The coefficients in use are the stored ones (factory or stored): flag CALIBRATION_FROM_NVM."""
        self._raw_sum = IncrementSum()
        self._latest: Output | None = None
        """The computer's last update since power-on or alignment start (None before the first)."""
        self._since_latest = np.zeros((0, 3))
        """Corrected gyro increments of the samples after ``_latest`` up to the end of the last block."""

    def identity(self) -> Identity:
        d = self.definition
        return Identity(d.serial, d.model, d.firmware, self.stored.version, d.sample_rate_hz)

    def advance(self) -> list[Attitude | RawData]:
        first = self.unit.motion_samples + 1  # the stamp's sample count survives power cycles
        step = self.unit.step(self.block_samples)
        power_on_offset = self.unit.motion_samples - self.unit.samples
        outputs = {round(o.time * self.sample_rate_hz): o for o in step.outputs}
        messages: list[Attitude | RawData] = []
        attitude_every, raw_every, nmea_every = self.output.decimations(self.sample_rate_hz)  # once a block
        latest_k: int | None = None
        for k in self._visits(first, power_on_offset, outputs, (attitude_every, raw_every, nmea_every)):
            index = first + k
            if raw_every:
                self._raw_sum += step.dtheta[k], step.dv[k]
                if index % raw_every == 0:
                    messages.append(self._raw(index))
            output = outputs.get(index - power_on_offset)
            if output is not None:
                self._latest, latest_k = output, k
            if (attitude_every and index % attitude_every == 0) or (nmea_every and index % nmea_every == 0):
                if output is not None:
                    messages.append(self._attitude(output, index))
                elif self._latest is not None:
                    since = (step.dtheta[latest_k + 1:k + 1] if latest_k is not None
                             else np.vstack([self._since_latest, step.dtheta[:k + 1]]))
                    messages.append(self._attitude(self._propagated(self._latest, since), index))
        if self._latest is not None:
            self._since_latest = (step.dtheta[latest_k + 1:] if latest_k is not None
                                  else np.vstack([self._since_latest, step.dtheta]))
        return messages

    def _visits(self, first: int, power_on_offset: int, outputs: dict[int, Output],
                decimations: tuple[int | None, int | None, int | None]) -> range | list[int]:
        """The samples of the block :meth:`advance` has anything to do at: every one while raw output sums
        them, else only those with a computer update or a message due (a tenth of them, or fewer, at 10 Hz)."""
        attitude_every, raw_every, nmea_every = decimations
        if raw_every:
            return range(self.block_samples)
        due = {k for every in (attitude_every, nmea_every) if every
               for k in range(-first % every, self.block_samples, every)}
        due.update(k for k in (key + power_on_offset - first for key in outputs) if 0 <= k < self.block_samples)
        return sorted(due)

    def _propagated(self, update: Output, dtheta: np.ndarray) -> Output:
        """The attitude ``len(dtheta)`` samples after ``update``: body turned by the increments, the
        navigation frame by the Earth's rate (at the unit's own latitude)."""
        if not update.status & Status.ATTITUDE_VALID:
            return update
        body = att.IDENTITY
        for row in dtheta.tolist():
            body = att.multiply(body, att.from_rotation_vector(*row))
        elapsed = len(dtheta) / self.sample_rate_hz
        lat = update.latitude
        earth = att.from_rotation_vector(-EARTH_RATE * math.cos(lat) * elapsed, 0.0,
                                         EARTH_RATE * math.sin(lat) * elapsed)
        q = att.multiply(earth, att.multiply(update.attitude, body))
        euler = att.to_euler(q)
        status = update.status | Status.GIMBAL_LOCK if euler.gimbal_lock else update.status & ~Status.GIMBAL_LOCK
        return dataclasses.replace(update, heading=euler.heading, pitch=euler.pitch, roll=euler.roll, attitude=q,
                                   status=status)

    def restart(self) -> None:
        self.stored = self.in_use = self.memory.load()
        self.unit.calibration = to_si(self.stored)
        self.from_nvm = True
        self.unit.power_on()
        self.memory.count_power_on(self.unit.power_ons)
        self._latest, self._since_latest = None, np.zeros((0, 3))

    def start_alignment(self) -> None:
        self.unit.start_alignment()
        self._latest, self._since_latest = None, np.zeros((0, 3))

    def read_calibration(self) -> Calibration:
        return Calibration(self.in_use.gyro, self.in_use.accel, self.stored.version)

    def write_calibration(self, calibration: Calibration) -> None:
        calibration.check()
        si = to_si(calibration)
        si.check()
        self.unit.calibration = si
        self.in_use = Calibration(calibration.gyro, calibration.accel)
        self.from_nvm = False

    def store_calibration(self) -> None:
        self.stored = self.in_use = self.memory.store(self.in_use)
        self.unit.calibration = to_si(self.stored)
        self.from_nvm = True

    def set_output(self, config: OutputConfig) -> None:
        """Any rate dividing the sample rate (the server checked that). Raw increments are summed on
        across a rate change (the next message covers every sample since the previous one: nothing is
        lost, section 5.2); switching raw output off drops the sum, so output switched on again starts
        with a period of its own."""
        if not (config.raw_rate_hz and self.output.raw_rate_hz):
            self._raw_sum = IncrementSum()
        self.output = config

    def _stamp(self, index: int) -> int:
        return round(index * 1e6 / self.sample_rate_hz)

    def _attitude(self, output: Output, index: int) -> Attitude:
        flags = _flags(int(output.status), self.from_nvm)
        return Attitude(self._stamp(index), math.degrees(output.heading), math.degrees(output.pitch),
                        math.degrees(output.roll), output.attitude, int(output.stage), flags,
                        math.degrees(output.latitude))

    def _raw(self, index: int) -> RawData:
        """Corrected increments summed since the previous raw message."""
        dtheta, dv, samples = self._raw_sum.take()
        return RawData(self._stamp(index), round(samples * 1e6 / self.sample_rate_hz),
                       tuple(float(v) for v in dtheta), tuple(float(v) for v in dv),
                       self.definition.temperature_c)


@lru_cache(maxsize=64)
def _flags(status: int, from_nvm: bool) -> StatusFlags:
    """The message's status flags (an enum built once per combination, not at every sample)."""
    flags = StatusFlags(status)
    return flags | StatusFlags.CALIBRATION_FROM_NVM if from_nvm else flags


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
