"""A unit's true static error: a noise-free campaign of that unit in the procedure's own mode.

The seed paper's steady-state equations give the static error of a unit that has settled; a tracking campaign's
unit may not have (the bench's own χ² rejects the steady-state model there), and the transient is as much the
unit's as its biases are. So the truth is measured the way the procedure measures, on the unit without any of
its random parts (white noise, random walks, flicker, turn-on repeatability, quantization) and on a table
without encoder noise: one pass suffices where nothing is random.
"""

from __future__ import annotations

import os
import shutil
import tomllib
from pathlib import Path

from bench.campaign.runner import run_campaign
from bench.sim.station import NVM_DIRECTORY_ENV
from bench.study.population import to_toml

RANDOM_KEYS = {"gyro": ("bias_repeatability_dph", "bias_instability_dph", "arw_deg_rth", "rrw_dph_rth",
                        "quantization_arcsec"),
               "accel": ("bias_repeatability_ug", "bias_instability_ug", "noise_ug_rthz", "random_walk_ug_rth",
                         "quantization_um_s")}
"""The unit file's keys of random errors (bench/sim/unit/definition.py): zero in the noise-free unit."""


def quiet_unit(unit_file: Path, path: Path) -> Path:
    """``unit_file`` without its random errors, at ``path``."""
    document = tomllib.loads(unit_file.read_text())
    for section, keys in RANDOM_KEYS.items():
        for key in keys:
            if key in document.get(section, {}):
                value = document[section][key]
                document[section][key] = [0.0] * len(value) if isinstance(value, list) else 0.0
    path.write_text(f"# {unit_file} without its random errors (the study's static truth)\n" + to_toml(document))
    return path


def quiet_station(station_file: Path, path: Path) -> Path:
    """``station_file`` with exact encoders (the simulated table's position noise 0)."""
    lines = ["position_noise_arcsec = 0.0" if line.strip().startswith("position_noise_arcsec") else line
             for line in station_file.read_text().splitlines()]
    path.write_text("\n".join(lines) + "\n")
    return path


def static_error_deg(station_file: Path, unit_file: Path, assignments: list[str], folder: Path) -> float:
    """max |heading error| of a one-pass static characteristic of the noise-free unit (``assignments``: the
    static part's own parameters, ``NAME=VALUE``)."""
    shutil.rmtree(folder, ignore_errors=True)  # an attempt cut short: start anew
    folder.mkdir(parents=True)
    station = quiet_station(station_file, folder / "station.toml")
    unit = quiet_unit(unit_file, folder / "unit.toml")
    previous = os.environ.get(NVM_DIRECTORY_ENV)
    os.environ[NVM_DIRECTORY_ENV] = str(folder / "sim-nvm")
    try:
        outcome = run_campaign("static_characteristic", station, sim_unit=unit,
                               assignments=[*[a for a in assignments if not a.startswith("passes=")], "passes=1"],
                               out=folder / "record", history=folder / "history.sqlite")
    finally:
        if previous is None:
            os.environ.pop(NVM_DIRECTORY_ENV, None)
        else:
            os.environ[NVM_DIRECTORY_ENV] = previous
    return float(outcome.results["static_characteristic"]["max_abs_heading_error_deg"])
