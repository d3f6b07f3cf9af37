"""Calibration coefficients as a file (JSON or TOML) an operator can read, edit and write to a unit.

The shape is the one ``bench unit calibration --json`` prints, so a read can be edited and
written back. Units are in the key names because they differ per triad.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from bench.checked_toml import ConfigError, Table, load_toml, read_text
from bench.sgunit.messages import Calibration, TriadCalibration

_BIAS_KEY = {"gyro": "bias_deg_h", "accel": "bias_ug"}


def to_dict(calibration: Calibration) -> dict[str, Any]:
    def triad(name: str, t: TriadCalibration) -> dict[str, Any]:
        return {_BIAS_KEY[name]: list(t.bias), "scale_ppm": list(t.scale_ppm),
                "misalignment_mrad": [list(row) for row in t.misalignment_mrad]}

    return {"gyro": triad("gyro", calibration.gyro), "accel": triad("accel", calibration.accel),
            "version": calibration.version}


def load(path: str | Path) -> Calibration:
    """Read a coefficient file; a missing triad or key is an error, not a silent zero."""
    path = Path(path)
    if path.suffix == ".toml":
        root = load_toml(path)
    else:
        try:
            data = json.loads(read_text(path, "calibration (JSON)"))
        except json.JSONDecodeError as exc:
            raise ConfigError(path, "", f"valid JSON ({exc})") from None
        return from_dict(data, path)
    return _from_table(root)


def from_dict(data: object, source: str | Path) -> Calibration:
    """Coefficients from the parsed JSON shape of :func:`to_dict`; errors name ``source``."""
    if not isinstance(data, dict):
        raise ConfigError(source, "", "a JSON object with 'gyro' and 'accel'")
    return _from_table(Table(data, source))


def _from_table(root: Table) -> Calibration:
    triads = {}
    for name in ("gyro", "accel"):
        table = root.table(name, required=True)
        triads[name] = TriadCalibration(
            _vector(table, _BIAS_KEY[name]), _vector(table, "scale_ppm"),
            tuple(tuple(float(v) for v in row) for row in table.matrix("misalignment_mrad", zero_diagonal=True)),
        )  # type: ignore[arg-type]
    root.int("version", 0)  # written by the unit; accepted so a read can be written back (version 0 here)
    root.close()
    return Calibration(triads["gyro"], triads["accel"])


def _vector(table: Table, key: str) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in table.vector(key))
    return (x, y, z)
