"""Report sections of a calibration: the instrument errors with their uncertainties, the coefficients
before and after, the verification of a write; and the table's measured installation."""

from __future__ import annotations

from typing import Any

import numpy as np

from bench.checked_toml import ConfigError, Table
from bench.reports.section import Section, register
from bench.reports.sections.calibration_figures import figures

TRIAD_KEYS = {
    "gyro": (("bias", "gyro_bias_dph", "gyro_bias_u_dph", "°/h"),
             ("scale factor", "gyro_scale_factor_ppm", "gyro_scale_factor_u_ppm", "ppm")),
    "accel": (("bias", "accel_bias_ug", "accel_bias_u_ug", "µg"),
              ("scale factor", "accel_scale_factor_ppm", "accel_scale_factor_u_ppm", "ppm")),
}
AXES = "xyz"
VERIFIABLE = (("gyro_bias_dph", "gyro bias"), ("accel_bias_ug", "accel bias"),
              ("gyro_scale_factor_ppm", "gyro scale factor"), ("accel_scale_factor_ppm", "accel scale factor"),
              ("gyro_misalignment_mrad", "gyro misalignment"), ("accel_misalignment_mrad", "accel misalignment"))
"""The errors a verification may re-estimate (its keys) and their names in the report."""
LIMIT_KEYS = {"gyro_bias_dph": "gyro_bias_dph", "accel_bias_ug": "accel_bias_ug",
              "gyro_scale_factor_ppm": "scale_factor_ppm", "accel_scale_factor_ppm": "scale_factor_ppm",
              "gyro_misalignment_mrad": "misalignment_mrad", "accel_misalignment_mrad": "misalignment_mrad"}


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


def _residuals(table: Table | None) -> dict[str, Any] | None:
    """A fit's normalized residuals per window (None: a record from before they were kept)."""
    if table is None or not table.has("residuals"):
        return None
    given = table.table("residuals")
    names = given.data.get("windows")
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise given.error("windows", "a non-empty list of window names", names)
    values = given.data.get("normalized")
    if not isinstance(values, list) or len(values) != len(names):
        raise given.error("normalized", f"{len(names)} rows of 6 numbers (gyro x y z, accel x y z)", values)
    rows = [Table({"row": row}, given.source, given.key_path(f"normalized[{i}]")).vector("row", 6)
            for i, row in enumerate(values)]
    return {"windows": names, "normalized": np.array(rows)}


def verified_quantities(residual: Table | None) -> list[str]:
    """What the verification re-estimated (its keys), by the names of ERRORS' rows, in their order."""
    if residual is None:
        return []
    return [label for key, label in VERIFIABLE if residual.has(key)]


def load_calibration(table: Table) -> dict[str, Any]:
    written = table.bool("written")
    residual = table.table("verification") if table.has("verification") else None
    if written and residual is None:
        raise table.error("verification", "the verification of the written coefficients (written is true)")
    limits = table.table("limits")
    return {
        "verified": verified_quantities(residual),
        "residuals": _residuals(table), "verification_residuals": _residuals(residual),
        "before_after": _before_after(table, residual),
        "rows": _rows(table, residual), "written": written, "verdict": table.str("verdict", choices=("PASS", "FAIL")),
        "failures": [str(f) for f in table.data.get("failures", [])],
        "bias_u_holds": table.str("bias_u_holds", "") if table.data.get("bias_u_holds") is not None else "",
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
    """One row: after a write, only what the verification re-estimated (each against its limit); else the errors
    of the unit's output as estimated."""
    limits = section["limits"]
    limit_of = {"gyro bias": f"{limits['gyro_bias_dph']:g} °/h", "accel bias": f"{limits['accel_bias_ug']:g} µg",
                "gyro scale factor": f"{limits['scale_factor_ppm']:g} ppm",
                "accel scale factor": f"{limits['scale_factor_ppm']:g} ppm",
                "gyro misalignment": f"{limits['misalignment_mrad']:g} mrad",
                "accel misalignment": f"{limits['misalignment_mrad']:g} mrad"}
    if section["written"]:
        checked = section["verified"]
        others = [label for label in limit_of if label not in checked]
        specification = ("Calibration: residual errors after the write, re-estimated by the verification: "
                         + ", ".join(checked))
        specification += f" (not re-estimated, not judged: {', '.join(others)}, g-sensitivity)" if others else ""
        limit = "each residual's row above (the smaller of its limit and 3 u + 10 % of it)"
    else:
        checked = list(limit_of)
        specification = "Calibration: errors of the unit's output"
        limit = ", ".join(f"{label} {limit_of[label]}" for label in checked)
    result = "; ".join(section["failures"]) or "all within limits"
    return [{"specification": specification, "result": result, "limit": limit, "verdict": section["verdict"]}]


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


def _before_after(table: Table, residual: Table | None) -> list[dict[str, Any]]:
    """For each error the verification re-estimated: the worst |error| before the write (the estimate) and after
    it (the verification), each as a fraction of its limit."""
    if residual is None:
        return []
    limits = table.table("limits")
    rows = []
    for key, label in VERIFIABLE:
        if not residual.has(key):
            continue
        before, after = (np.abs(np.array(t.data[key], dtype=float)) for t in (table, residual))
        if before.ndim == 2:  # misalignments: the off-diagonal terms
            before, after = (m[~np.eye(3, dtype=bool)] for m in (before, after))
        limit = limits.float(LIMIT_KEYS[key], minimum=0.0)
        rows.append({"name": label, "before": float(before.max()), "after": float(after.max()), "limit": limit})
    return rows


register(Section("calibration", "Calibration of the instrument errors", load_calibration, figures=figures,
                 conformity=calibration_conformity))
register(Section("table", "Table installation measured by the calibration", load_table))
