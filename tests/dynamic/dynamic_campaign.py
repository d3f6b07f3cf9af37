"""A dynamic procedure's campaign through the CLI on the simulated station (what the procedure tests share)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[2]


def dynamic_campaign(tmp_path: Path, procedure: str, unit: str | Path, params: list[str]) -> tuple[int, dict, str]:
    """``bench run PROCEDURE`` on unit ``unit`` (a fixture's name, or a unit file): its exit code, results.json and
    report.html. The campaign must finish (exit 0 or 1, whatever its verdict): no fault through the motion."""
    path = unit if isinstance(unit, Path) else ROOT / "fixtures" / "units" / f"{unit}.toml"
    record = tmp_path / path.stem
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "run", procedure, "--sim-unit", str(path), *params, "--out", str(record), "--history",
                           str(tmp_path / "history.sqlite")], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode in (0, 1), done.stderr
    return done.returncode, json.loads((record / "results.json").read_text()), (record / "report.html").read_text()


def with_clock_drift(tmp_path: Path, unit: str, drift_ppm: float) -> Path:
    """A copy of fixture ``unit`` whose clock runs ``drift_ppm`` fast against the station's."""
    text = (ROOT / "fixtures" / "units" / f"{unit}.toml").read_text()
    path = tmp_path / f"{unit}-drift.toml"
    path.write_text(text.replace("[unit]\n", f"[unit]\nclock_drift_ppm = {drift_ppm}\n", 1))
    return path
