"""Report sections of a calibration: the instrument errors with their uncertainties, the coefficients
before and after, the verification of a write; and the table's measured installation."""

from __future__ import annotations

from typing import Any

from bench.config import ConfigError, Table
from bench.reports.sections import Section, register

TRIAD_KEYS = {
    "gyro": (("bias", "gyro_bias_dph", "gyro_bias_u_dph", "°/h"),
             ("scale factor", "gyro_scale_factor_ppm", "gyro_scale_factor_u_ppm", "ppm")),
    "accel": (("bias", "accel_bias_ug", "accel_bias_u_ug", "µg"),
              ("scale factor", "accel_scale_factor_ppm", "accel_scale_factor_u_ppm", "ppm")),
}
AXES = "xyz"


def _rows(table: Table, residual: Table | None) -> list[dict[str, Any]]:
    """One row per parameter and axis: estimate, uncertainty and (after a write) the verified residual."""
    rows = []
    for sensor, vectors in TRIAD_KEYS.items():
        for label, key, u_key, unit in vectors:
            values, u = table.vector(key, 3), table.vector(u_key, 3, minimum=0.0)
            after = residual.vector(key, 3) if residual is not None and residual.has(key) else None
            for i in range(3):
                rows.append({"sensor": sensor, "name": f"{label} {AXES[i]}", "value": values[i], "u": u[i],
                             "unit": unit, "residual": None if after is None else after[i]})
        key = f"{sensor}_misalignment_mrad"
        after = residual.matrix(key, 3) if residual is not None and residual.has(key) else None
        rows += _matrix_rows(table, sensor, "misalignment {}{}", key, f"{sensor}_misalignment_u_mrad", "mrad", after,
                             off_diagonal_only=True)
    rows += _matrix_rows(table, "gyro", "g-sensitivity {}/{}", "gyro_g_sensitivity_dph_per_g",
                         "gyro_g_sensitivity_u_dph_per_g", "°/h/g", None, off_diagonal_only=False)
    return rows


def _matrix_rows(table: Table, sensor: str, name: str, key: str, u_key: str, unit: str, after: Any,
                 off_diagonal_only: bool) -> list[dict[str, Any]]:
    """Rows of a 3 x 3 parameter (``after``: the verified residuals, or None)."""
    values, u = table.matrix(key, 3), table.matrix(u_key, 3)
    return [{"sensor": sensor, "name": name.format(AXES[i], AXES[j]), "value": values[i][j], "u": u[i][j],
             "unit": unit, "residual": None if after is None else after[i][j]}
            for i in range(3) for j in range(3) if not (off_diagonal_only and i == j)]


def _coefficients(table: Table, key: str) -> dict[str, Any] | None:
    if not table.has(key):
        return None
    value = table.data[key]
    if not isinstance(value, dict) or not {"gyro", "accel"} <= set(value):
        raise ConfigError(table.source, table.key_path(key), "coefficients {gyro, accel, version}", value)
    return value


def _ratios(table: Table) -> dict[str, float]:
    ratios = table.table("birge_ratios")
    return {name: ratios.float(name, minimum=1.0) for name in ratios.data}


def load_calibration(table: Table) -> dict[str, Any]:
    written = table.bool("written")
    residual = table.table("verification") if table.has("verification") else None
    if written and residual is None:
        raise table.error("verification", "the verification of the written coefficients (written is true)")
    limits = table.table("limits")
    return {
        "rows": _rows(table, residual), "written": written, "verdict": table.str("verdict", choices=("PASS", "FAIL")),
        "failures": [str(f) for f in table.data.get("failures", [])],
        "chi2": table.float("chi2", minimum=0.0), "dof": table.int("dof", minimum=1),
        "birge_ratios": _ratios(table),
        "windows": table.int("windows", minimum=1),
        "limits": {k: limits.float(k, minimum=0.0) for k in ("gyro_bias_dph", "accel_bias_ug", "scale_factor_ppm",
                                                                 "misalignment_mrad")},
        "before": _coefficients(table, "coefficients_before"),
        "computed": _coefficients(table, "coefficients_computed"),
        "after": _coefficients(table, "coefficients_after"),
    }


def calibration_conformity(section: dict[str, Any]) -> list[dict[str, Any]]:
    rule = "residual errors after the write" if section["written"] else "errors of the unit's output"
    result = "; ".join(section["failures"]) or "all within limits"
    limits = section["limits"]
    return [{"specification": f"Calibration: {rule}", "result": result,
             "limit": f"{limits['gyro_bias_dph']:g} °/h, {limits['accel_bias_ug']:g} µg, "
                      f"{limits['scale_factor_ppm']:g} ppm, {limits['misalignment_mrad']:g} mrad",
             "verdict": section["verdict"]}]


def load_table(table: Table) -> dict[str, Any]:
    return {
        "azimuth_offset_deg": table.float("azimuth_offset_deg"),
        "azimuth_offset_u_deg": table.float("azimuth_offset_u_deg", minimum=0.0),
        "level_error_deg": [float(x) for x in table.vector("level_error_deg", 2)],
        "level_error_u_deg": [float(x) for x in table.vector("level_error_u_deg", 2, minimum=0.0)],
        "stated_azimuth_offset_deg": table.float("stated_azimuth_offset_deg"),
        "stated_level_error_deg": [float(x) for x in table.vector("stated_level_error_deg", 2)],
        "correlation": table.float("correlation_azimuth_gyro_bias_y", minimum=-1.0, maximum=1.0),
    }


register(Section("calibration", "Calibration of the instrument errors", load_calibration,
                 conformity=calibration_conformity))
register(Section("table", "Table installation measured by the calibration", load_table))
