"""A dynamic procedure's campaign through the CLI on the simulated station (what the procedure tests share)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[2]


def dynamic_campaign(tmp_path: Path, procedure: str, unit: str, params: list[str]) -> tuple[int, dict, str]:
    """``bench run PROCEDURE`` on unit ``unit``: its exit code, results.json and report.html. The campaign must
    finish (exit 0 or 1, whatever its verdict): no fault through the motion."""
    record = tmp_path / unit
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "run", procedure, "--sim-unit",
                           f"fixtures/units/{unit}.toml", *params, "--out", str(record), "--history",
                           str(tmp_path / "history.sqlite")], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode in (0, 1), done.stderr
    return done.returncode, json.loads((record / "results.json").read_text()), (record / "report.html").read_text()
