"""Whether a noise record resolves the terms read from it, and how long it would have to be.

The bias instability is the flat part of the Allan deviation: the curve must reach its minimum and
rise again (rate random walk) inside the record. When σ_min sits at the longest τ the record never
reached the flat part, so B (and K) are extrapolations of the fitted model, not read-offs. The
length asked for keeps this record's ratio of length to longest τ and puts the fitted model's
minimum a factor ``BEYOND`` inside the longest τ.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar

from bench.analysis.noise_model import FLICKER_FLOOR, basis
from bench.analysis.sensor_noise import READ_OFFS

BEYOND = 3.0
"""How far past the minimum the longest τ must reach for the rise after it to be seen."""
SEARCH_DECADES = 4.0
"""How far beyond the record's longest τ the fitted model's minimum is looked for."""


def model_adev(section: dict[str, Any], sensor: str, axis: int, tau: np.ndarray) -> np.ndarray:
    """The fitted IEEE 952 model's Allan deviation at ``tau`` (°/h or µg), rebuilt from the section's terms."""
    names = {key.split("_", 1)[1]: key for key, _, s, _, _ in READ_OFFS if s == sensor}
    if sensor == "gyro":
        q, n = section[names["quantization_arcsec"]][axis], section[names["arw_deg_rth"]][axis] * 60.0
        b, k = section[names["bias_instability_dph"]][axis], section[names["rrw_dph_rth"]][axis] / 60.0
    else:
        q, n = 0.0, section[names["vrw_ug_rthz"]][axis]
        b, k = section[names["bias_instability_ug"]][axis], section[names["random_walk_ug_rth"]][axis] / 60.0
    return np.sqrt(basis(tau) @ np.array([3.0 * q**2, n**2, (FLICKER_FLOOR * b) ** 2, k**2 / 3.0]))


def resolution_warnings(section: dict[str, Any]) -> list[str]:
    """One warning per gyro axis whose σ_min lies at the record's longest τ, with the record length needed."""
    tau = np.asarray(section["allan"]["tau_s"], dtype=float)
    duration = float(section["duration_s"])
    ratio = duration / tau[-1]
    warnings = []
    for axis, name in enumerate("xyz"):
        if section["gyro_allan_min_tau_s"][axis] < tau[-1] * (1.0 - 1e-9):
            continue
        b, u_b = section["gyro_bias_instability_dph"][axis], section["gyro_bias_instability_u_dph"][axis]
        text = (f"gyro {name}: σ_min lies at the longest τ ({tau[-1]:.4g} s) of this {_hours(duration)} record, so "
                f"the flat part of the Allan deviation is not reached and B = {b:.2g} ± {u_b:.2g} °/h (and the rate "
                "random walk K) are not resolved")
        grid = np.logspace(np.log10(tau[0]), np.log10(tau[-1]) + SEARCH_DECADES, 400)
        model = model_adev(section, "gyro", axis, grid)
        lowest = int(np.argmin(model))
        if lowest < len(grid) - 1 and grid[lowest] > tau[-1] / BEYOND:
            bracket = np.log10(grid[[max(lowest - 1, 0), lowest + 1]])
            best = minimize_scalar(lambda x: float(model_adev(section, "gyro", axis, np.array([10.0**x]))[0]),
                                   bounds=tuple(bracket), method="bounded", options={"xatol": 1e-6})
            lowest_tau = 10.0 ** best.x
            needed = BEYOND * lowest_tau * ratio
            text += (f"; the fitted model's minimum is near τ = {lowest_tau:.3g} s, so the record would have to be "
                     f"at least {_hours(needed)} long")
        else:
            text += (f"; the fitted model has no minimum within {SEARCH_DECADES:g} decades, so the record would have "
                     f"to be at least {_hours(BEYOND * duration)} long ({BEYOND:g}× this one), and longer while σ "
                     "still falls at the longest τ")
        warnings.append(text)
    return warnings


def _hours(seconds: float) -> str:
    return f"{seconds / 3600.0:.3g} h"
