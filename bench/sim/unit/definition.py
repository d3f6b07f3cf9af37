"""A simulated unit's definition file (``fixtures/units/*.toml``), read into SI units.

Every key is documented in fixtures/units/README.md; an absent error key means zero, an
unknown key or a wrong shape is a :class:`bench.checked_toml.ConfigError` naming file and key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path


from bench.checked_toml import Table, load_toml
from bench.gyrocompass.config import AlgorithmConfig
from bench.physics.earth import DEG_PER_HOUR, MICRO_G, STANDARD_GRAVITY
from bench.sensors.error_model import TriadErrors

ARCSEC = math.radians(1.0 / 3600.0)


@dataclass(frozen=True)
class UnitDefinition:
    serial: str
    model: str = "SG-SIM"
    firmware: str = "sim-1.0"
    sample_rate_hz: float = 100.0
    temperature_c: float = 25.0
    clock_drift: float = 0.0
    """The unit's clock rate against true (station) time, minus one: its stamps count samples at the nominal
    rate while the samples are ``1 + clock_drift`` times as frequent in true time."""
    gyro: TriadErrors = field(default_factory=TriadErrors)
    accel: TriadErrors = field(default_factory=TriadErrors)
    algorithm: AlgorithmConfig = field(default_factory=AlgorithmConfig)
    source: str = "<built in code>"


def load_unit(path: str | Path) -> UnitDefinition:
    """Read and validate a unit file."""
    root = load_toml(path)
    unit = root.table("unit", required=True)
    definition = UnitDefinition(
        serial=_identity_text(unit, "serial", None),
        model=_identity_text(unit, "model", "SG-SIM"),
        firmware=_identity_text(unit, "firmware", "sim-1.0"),
        sample_rate_hz=unit.float("sample_rate_hz", 100.0, minimum=1.0, maximum=10000.0),
        temperature_c=unit.float("temperature_c", 25.0),
        clock_drift=unit.float("clock_drift_ppm", 0.0, minimum=-1000.0, maximum=1000.0) * 1e-6,
        gyro=_gyro(root.table("gyro")),
        accel=_accel(root.table("accel")),
        algorithm=_algorithm(root.table("algorithm")),
        source=str(path),
    )
    root.close()
    _check_rates(root, definition)
    return definition


IDENTITY_CHARS = 16
"""The identity message carries serial, model and firmware as 16 ASCII characters each."""


def _identity_text(t: Table, key: str, default: str | None) -> str:
    value = t.str(key) if default is None else t.str(key, default)
    if not value.isascii() or not value.isprintable() or not 0 < len(value) <= IDENTITY_CHARS:
        raise t.error(key, f"1 to {IDENTITY_CHARS} printable ASCII characters (the identity message's field)", value)
    return value


def _gyro(t: Table) -> TriadErrors:
    return TriadErrors(
        bias=t.vector("bias_dph", 3, None) * DEG_PER_HOUR,
        bias_repeatability=t.vector("bias_repeatability_dph", 3, None, minimum=0.0) * DEG_PER_HOUR,
        bias_instability=t.vector("bias_instability_dph", 3, None, minimum=0.0) * DEG_PER_HOUR,
        bias_instability_band=_band(t),
        white_noise=t.vector("arw_deg_rth", 3, None, minimum=0.0) * math.radians(1.0) / 60.0,
        rate_random_walk=t.vector("rrw_dph_rth", 3, None, minimum=0.0) * DEG_PER_HOUR / 60.0,
        scale_factor=t.vector("scale_factor_ppm", 3, None) * 1e-6,
        misalignment=t.matrix("misalignment_mrad", 3, None, zero_diagonal=True) * 1e-3,
        g_sensitivity=t.matrix("g_sensitivity_dph_per_g", 3, None) * DEG_PER_HOUR / STANDARD_GRAVITY,
        quantization=t.float("quantization_arcsec", 0.0, minimum=0.0) * ARCSEC,
    )


def _accel(t: Table) -> TriadErrors:
    return TriadErrors(
        bias=t.vector("bias_ug", 3, None) * MICRO_G,
        bias_repeatability=t.vector("bias_repeatability_ug", 3, None, minimum=0.0) * MICRO_G,
        bias_instability=t.vector("bias_instability_ug", 3, None, minimum=0.0) * MICRO_G,
        bias_instability_band=_band(t),
        white_noise=t.vector("noise_ug_rthz", 3, None, minimum=0.0) * MICRO_G,
        rate_random_walk=t.vector("random_walk_ug_rth", 3, None, minimum=0.0) * MICRO_G / 60.0,
        scale_factor=t.vector("scale_factor_ppm", 3, None) * 1e-6,
        misalignment=t.matrix("misalignment_mrad", 3, None, zero_diagonal=True) * 1e-3,
        quantization=t.float("quantization_um_s", 0.0, minimum=0.0) * 1e-6,
    )


def _band(t: Table) -> tuple[float, float]:
    band = t.vector("bias_instability_band_s", 2, [1.0, 10000.0], minimum=1e-3)
    if band[1] <= band[0] * 10.0:
        raise t.error("bias_instability_band_s", "[shortest, longest] with longest >= 10 x shortest",
                      band.tolist())
    return float(band[0]), float(band[1])


def _algorithm(t: Table) -> AlgorithmConfig:
    d = AlgorithmConfig()
    positive = {"minimum": 0.0, "exclusive_minimum": True}
    return AlgorithmConfig(
        update_rate_hz=t.float("update_rate_hz", d.update_rate_hz, **positive),
        coarse_alignment_s=t.float("coarse_alignment_s", d.coarse_alignment_s, **positive),
        fine_alignment_s=t.float("fine_alignment_s", d.fine_alignment_s, minimum=0.0),
        fine_settling_period_s=t.float("fine_settling_period_s", d.fine_settling_period_s, **positive),
        fine_damping=t.float("fine_damping", d.fine_damping, minimum=0.05, maximum=0.95),
        moving_average_s=t.float("moving_average_s", d.moving_average_s, **positive),
        motion_threshold_dps=t.float("motion_threshold_dps", d.motion_threshold_dps, **positive),
    )


def _check_rates(root: Table, definition: UnitDefinition) -> None:
    """Cross-key check: a whole number of samples per update."""
    ratio = definition.sample_rate_hz / definition.algorithm.update_rate_hz
    if abs(ratio - round(ratio)) > 1e-9:
        raise root.error("algorithm.update_rate_hz", "a divisor of unit.sample_rate_hz",
                         definition.algorithm.update_rate_hz)
