"""The calibration and table sections of results.json, in the units of the unit files.

Errors are those of the unit's output before this calibration (its stored coefficients applied),
in the convention measured = (I + S + M) true + b: biases in deg/h and micro-g, scale factors in
ppm, misalignments in mrad (a zero diagonal), g-sensitivity in deg/h per g.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from bench.analysis.calibration.fit import Estimate
from bench.analysis.calibration.model import TABLE_GROUPS, Geometry
from bench.physics.earth import DEG_PER_HOUR, MICRO_G, STANDARD_GRAVITY

BIAS_UNITS = {"gyro": ("dph", DEG_PER_HOUR), "accel": ("ug", MICRO_G)}


def _off_diagonal(matrix: np.ndarray) -> list[list[float]]:
    return (matrix * (1.0 - np.eye(3))).tolist()


def triad_errors(estimate: Estimate, sensor: str, turn_on: float = 0.0) -> dict[str, Any]:
    """Bias, scale factor and misalignment of one triad with their standard uncertainties; the bias u holds the
    fit's covariance and, in quadrature, the unit's ``turn_on`` bias repeatability (in the bias's unit): the fit
    finds this power-on's bias, the unit's own differs from it by a turn-on draw."""
    suffix, unit = BIAS_UNITS[sensor]
    gain, u_gain = estimate.value(f"{sensor}.gain"), estimate.uncertainty(f"{sensor}.gain")
    u_fit = estimate.uncertainty(f"{sensor}.bias") / unit
    return {
        f"{sensor}_bias_{suffix}": (estimate.value(f"{sensor}.bias") / unit).tolist(),
        f"{sensor}_bias_u_{suffix}": np.hypot(u_fit, turn_on).tolist(),
        f"{sensor}_bias_u_fit_{suffix}": u_fit.tolist(),
        f"{sensor}_scale_factor_ppm": (np.diag(gain) * 1e6).tolist(),
        f"{sensor}_scale_factor_u_ppm": (np.diag(u_gain) * 1e6).tolist(),
        f"{sensor}_misalignment_mrad": _off_diagonal(gain * 1e3),
        f"{sensor}_misalignment_u_mrad": _off_diagonal(u_gain * 1e3),
    }


def bias_u_text(turn_on: dict[str, float]) -> str:
    """What the biases' u hold, for the report."""
    if not any(turn_on.values()):
        return ("the fit's covariance only: the unit's turn-on repeatability is not stated (parameters "
                "gyro_turn_on_dph, accel_turn_on_ug), so u covers this power-on's bias, not the unit's")
    return (f"the fit's covariance and the unit's turn-on repeatability ({turn_on['gyro']:g} °/h, "
            f"{turn_on['accel']:g} µg, 1 sigma) in quadrature")


def g_sensitivity(estimate: Estimate) -> dict[str, Any]:
    scale = STANDARD_GRAVITY / DEG_PER_HOUR
    return {"gyro_g_sensitivity_dph_per_g": (estimate.value("gyro.g_sensitivity") * scale).tolist(),
            "gyro_g_sensitivity_u_dph_per_g": (estimate.uncertainty("gyro.g_sensitivity") * scale).tolist()}


def table_section(estimate: Estimate, geometry: Geometry) -> dict[str, Any]:
    """The table's installation: what the station file states plus what the calibration found."""
    stated = np.degrees(geometry.installation)
    found = [estimate.value(g)[0] for g in TABLE_GROUPS]
    u = [estimate.uncertainty(g)[0] for g in TABLE_GROUPS]
    return {
        "azimuth_offset_deg": float(stated[0] + math.degrees(found[0])),
        "azimuth_offset_u_deg": math.degrees(u[0]),
        "level_error_deg": [float(stated[1] + math.degrees(found[1])), float(stated[2] + math.degrees(found[2]))],
        "level_error_u_deg": [math.degrees(u[1]), math.degrees(u[2])],
        "stated_azimuth_offset_deg": float(stated[0]),
        "stated_level_error_deg": [float(stated[1]), float(stated[2])],
        "correlation_azimuth_gyro_bias_y": estimate.correlation("table.azimuth_offset", "gyro.bias[1]"),
    }
