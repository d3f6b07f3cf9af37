"""The simulated SG unit: sensors with their errors, stored coefficients, and the onboard computer.

It is fed by a true motion (a static base, a tumble, or the simulated turntable) and the site,
and steps in whole samples. A power-on draws new turn-on biases from a seed that depends only
on the unit's seed and the power-on count, so every run is reproducible; the calibration
coefficients survive power-ons, as a real unit's non-volatile memory does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bench.gyrocompass.calibration import SiCalibration
from bench.gyrocompass.computer import Gyrocompass
from bench.gyrocompass.output import Output
from bench.sensors.triad import SensorTriad
from bench.sim.unit.definition import UnitDefinition
from bench.physics.earth import Site
from bench.sim.unit.motion import Motion


@dataclass(frozen=True)
class Step:
    """One stretch of unit time: sensor increments (n, 3), raw and as corrected, and the outputs."""

    start: float
    raw_dtheta: np.ndarray
    raw_dv: np.ndarray
    dtheta: np.ndarray
    dv: np.ndarray
    outputs: list[Output]


class SimulatedUnit:
    computer_class: type = Gyrocompass
    """The onboard computer's loop: the compiled one (the benchmark and a test swap in the reference)."""
    sensor_class: type = SensorTriad
    """The sensors' arithmetic: the compiled one (likewise)."""

    def __init__(self, definition: UnitDefinition, site: Site, motion: Motion, seed: int = 0,
                 calibration: SiCalibration | None = None, power_ons: int = 0) -> None:
        compile_kernels()
        self.definition = definition
        self.site = site
        self.motion = motion
        self.seed = seed
        self.dt = 1.0 / definition.sample_rate_hz
        self.calibration = calibration or SiCalibration()
        """The stored coefficients in use (the firmware corrects the raw data with them)."""
        self.power_ons = power_ons
        """Power cycles so far: with the seed and the serial it selects this power-on's random draws."""
        self._serial_entropy = tuple(definition.serial.encode())
        """The serial's bytes: two units of one definition and seed but other serials draw differently."""
        self.motion_samples = 0
        """Samples since the simulation began: the motion's clock, which power cycles do not reset."""
        self.power_on()

    def power_on(self) -> None:
        """A power cycle as the sensors see it: new turn-on biases, the computer starts at stage 1."""
        rng_gyro, rng_accel = (np.random.default_rng(s) for s in
                               np.random.SeedSequence([self.seed, self.power_ons, *self._serial_entropy]).spawn(2))
        self.power_ons += 1
        self.gyro = self.sensor_class(self.definition.gyro, self.dt, rng_gyro)
        self.accel = self.sensor_class(self.definition.accel, self.dt, rng_accel)
        self.samples = 0
        self.start_alignment()

    def start_alignment(self) -> None:
        """Restart the computer (stage 1) without a power cycle of the sensors."""
        self.computer = self.computer_class(self.definition.algorithm, self.definition.sample_rate_hz)
        self.computer.time = self.time

    @property
    def calibration(self) -> SiCalibration:
        return self._calibration

    @calibration.setter
    def calibration(self, value: SiCalibration) -> None:
        self._calibration = value
        self._correct_gyro = not value.gyro.is_identity  # checked once, not at every step
        self._correct_accel = not value.accel.is_identity

    @property
    def time(self) -> float:
        """Unit time since power-on, s."""
        return self.samples * self.dt

    def step(self, n: int) -> Step:
        """Run ``n`` samples."""
        start = self.time
        true_dt = self.dt / (1.0 + self.definition.clock_drift)  # a fast clock samples more often in true time
        true_dtheta, true_dv = self.motion.increments(self.site, self.motion_samples * true_dt, n, true_dt)
        raw_dtheta = self.gyro.measure(true_dtheta, true_dv)
        raw_dv = self.accel.measure(true_dv)
        self.samples += n
        self.motion_samples += n
        dtheta, dv = self._corrected(raw_dtheta, raw_dv)
        return Step(start, raw_dtheta, raw_dv, dtheta, dv, self.computer.process(dtheta, dv))

    def _corrected(self, raw_dtheta: np.ndarray, raw_dv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Raw data corrected with the stored coefficients, as the unit's firmware does."""
        cal = self.calibration
        dtheta = cal.gyro.correct(raw_dtheta, self.dt) if self._correct_gyro else raw_dtheta
        dv = cal.accel.correct(raw_dv, self.dt) if self._correct_accel else raw_dv
        return dtheta, dv

    def run(self, seconds: float, chunk_seconds: float = 1.0) -> list[Output]:
        """Run for ``seconds`` of unit time in chunks; return every output."""
        outputs: list[Output] = []
        total = int(round(seconds / self.dt))
        chunk = max(1, int(round(chunk_seconds / self.dt)))
        while total > 0:
            n = min(chunk, total)
            outputs.extend(self.step(n).outputs)
            total -= n
        return outputs


_compiled = False


def compile_kernels() -> None:
    """Compile (or load from numba's cache) every kernel the unit runs, once per process.

    Done when the first unit is built, before a serial server answers for it: compiling in the
    middle of the first step would stall the unit's first replies by seconds.
    """
    global _compiled
    if _compiled:
        return
    _compiled = True
    from scipy.spatial.transform import Rotation

    from bench.sim.unit.motion import Static, Tumbling

    definition = UnitDefinition(serial="WARM-UP")
    site = Site(0.9)
    for motion in (Static(Rotation.identity()), Tumbling(Rotation.identity(), np.array([0.0, 0.0, 1.0]), 0.1, 0.0)):
        SimulatedUnit(definition, site, motion).run(0.2)
