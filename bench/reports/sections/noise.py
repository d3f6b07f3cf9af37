"""The report's noise section: the Allan plot redrawn from results.json, noise terms and σ against limits."""

from __future__ import annotations

from typing import Any

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bench.analysis.noise_resolution import model_adev, resolution_warnings
from bench.analysis.sensor_noise import READ_OFFS
from bench.checked_toml import Table
from bench.reports.figures import STYLE, svg
from bench.reports.section import Section, register

SIGMAS = ("gyro_sigma_raw_1s_dph", "gyro_sigma_filtered_dph")
CURVES = ("gyro_adev_dph", "gyro_ci_low_dph", "gyro_ci_high_dph", "accel_adev_ug", "accel_ci_low_ug", "accel_ci_high_ug")
AXES = ("x", "y", "z")
COLOURS = ("tab:blue", "tab:orange", "tab:green")


def _rows(table: Table, key: str, n: int) -> list[list[float]]:
    """A 3 × n list of finite non-negative numbers (one row per axis)."""
    value = table.data.get(key)
    if not (isinstance(value, list) and len(value) == 3 and all(isinstance(r, list) and len(r) == n for r in value)):
        raise table.error(key, f"3 lists of {n} numbers", value)
    numbers = all(isinstance(x, (int, float)) and not isinstance(x, bool) for row in value for x in row)
    array = np.array(value, dtype=float) if numbers else None
    if array is None or not np.all(np.isfinite(array)) or np.any(array < 0.0):
        raise table.error(key, f"3 lists of {n} finite numbers >= 0", value)
    return array.tolist()


def load(table: Table) -> dict[str, Any]:
    section: dict[str, Any] = {
        "duration_s": table.float("duration_s", minimum=0.0, exclusive_minimum=True),
        "sample_period_s": table.float("sample_period_s", minimum=0.0, exclusive_minimum=True),
        "segments": table.int("segments", minimum=1),
        "moving_average_s": table.float("moving_average_s", minimum=0.0, exclusive_minimum=True),
        "limit_sigma_raw_dph": table.float("limit_sigma_raw_dph", minimum=0.0),
        "limit_sigma_filtered_dph": table.float("limit_sigma_filtered_dph", minimum=0.0),
        "paper_sigma_raw_dph": table.vector("paper_sigma_raw_dph", 2, minimum=0.0).tolist(),
        "paper_sigma_filtered_dph": table.vector("paper_sigma_filtered_dph", 2, minimum=0.0).tolist(),
        "verdict": table.str("verdict", choices=("PASS", "FAIL")),
    }
    for key, u_key, *_ in READ_OFFS:
        section[key] = table.vector(key, 3, minimum=0.0).tolist()
        section[u_key] = table.vector(u_key, 3, minimum=0.0).tolist()
    for key in (*SIGMAS, "gyro_bias_instability_readoff_dph", "gyro_allan_min_tau_s"):
        section[key] = table.vector(key, 3, minimum=0.0).tolist()
    allan = table.table("allan", required=True)
    tau = allan.data.get("tau_s")
    if not isinstance(tau, list) or len(tau) < 2:
        raise allan.error("tau_s", "a list of at least 2 averaging times", tau)
    section["allan"] = {"tau_s": allan.vector("tau_s", len(tau), minimum=0.0).tolist(),
                        **{key: _rows(allan, key, len(tau)) for key in CURVES}}
    section["resolution_warnings"] = resolution_warnings(section)
    return section


def figures(section: dict[str, Any]) -> dict[str, str]:
    """The Allan plot: each axis's ADEV with its 1σ band, and the fitted model dashed."""
    allan = section["allan"]
    tau = np.array(allan["tau_s"])
    smooth = np.logspace(np.log10(tau[0]), np.log10(tau[-1]), 200)
    with matplotlib.rc_context({**STYLE, "svg.hashsalt": "noise"}):
        fig = Figure(figsize=(6.6, 3.0))
        FigureCanvasAgg(fig)
        for column, (sensor, unit, title) in enumerate((("gyro", "dph", "gyros, °/h"), ("accel", "ug", "accelerometers, µg"))):
            ax = fig.add_subplot(1, 2, column + 1)
            for axis, (name, colour) in enumerate(zip(AXES, COLOURS)):
                ax.fill_between(tau, allan[f"{sensor}_ci_low_{unit}"][axis], allan[f"{sensor}_ci_high_{unit}"][axis],
                                color=colour, alpha=0.2, linewidth=0)
                ax.loglog(tau, allan[f"{sensor}_adev_{unit}"][axis], "o", color=colour, markersize=3, label=name)
                ax.loglog(smooth, model_adev(section, sensor, axis, smooth), "--", color=colour, linewidth=0.8)
            ax.set_xlabel("τ, s")
            ax.set_ylabel(f"Allan deviation, {title.split(', ')[1]}")
            ax.set_title(title.split(",")[0], fontsize=9)
            ax.grid(alpha=0.3, which="both")
            ax.legend(loc="upper right", fontsize=7)
        return {"allan": svg(fig)}


def conformity(section: dict[str, Any]) -> list[dict[str, Any]]:
    """One row: the gyros' σ (largest axis) against both limits, with the verdict the engine gave them."""
    raw, filtered = max(section["gyro_sigma_raw_1s_dph"]), max(section["gyro_sigma_filtered_dph"])
    return [{"specification": f"Noise: gyro σ at 1 s; after the {section['moving_average_s']:g}-s moving average "
                              "(largest axis)",
             "result": f"{raw:.4f} °/h; {filtered:.4f} °/h",
             "limit": f"{section['limit_sigma_raw_dph']:g} °/h; {section['limit_sigma_filtered_dph']:g} °/h",
             "verdict": section["verdict"]}]


SECTION = register(Section("noise", "Sensor noise (Allan deviation)", load, figures, conformity))
