"""Benchmark: do the calibration's uncertainties cover the truth? (issue 27)

Members of a population of simulated units (default fixtures/populations/sim-paper.toml: the biases and the
turn-on repeatability drawn per unit), each calibrated once through the simulated station (its own station
seed, a fresh unit memory), with the member's turn-on bias repeatability given as the datasheet's
(``gyro_turn_on_dph``, ``accel_turn_on_ug``: the largest of its three axes). Every estimated instrument error
(biases, scale factors, misalignments off the diagonal, g-sensitivity: 33 a unit) is compared with the unit
file's truth: the fraction within 2 u (≈ 95 % expected for a normal estimate), and the largest |error| / u per
group. Prints figures; asserts nothing.
Run: .venv/bin/python benchmarks/calibration_coverage.py [UNITS=10] [STATIC_S=30] [POPULATION]
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from bench.physics.earth import DEG_PER_HOUR, MICRO_G, STANDARD_GRAVITY
from bench.study.population import load_population

ROOT = Path(__file__).resolve().parents[1]
OFF = ~np.eye(3, dtype=bool)


def truths(unit) -> dict[str, np.ndarray]:  # noqa: ANN001 - a UnitDefinition
    """The unit file's errors in results.json's keys and units (a fresh unit: no coefficients stored)."""
    out = {}
    for sensor, suffix, scale in (("gyro", "dph", DEG_PER_HOUR), ("accel", "ug", MICRO_G)):
        triad = getattr(unit, sensor)
        gain = triad.gain - np.eye(3)
        out[f"{sensor}_bias_{suffix}"] = triad.bias / scale
        out[f"{sensor}_scale_factor_ppm"] = np.diag(gain) * 1e6
        out[f"{sensor}_misalignment_mrad"] = (gain * 1e3)[OFF]
    out["gyro_g_sensitivity_dph_per_g"] = (unit.gyro.g_sensitivity * STANDARD_GRAVITY / DEG_PER_HOUR).ravel()
    return out


def u_key(key: str) -> str:
    for suffix in ("dph_per_g", "dph", "ug", "ppm", "mrad"):
        if key.endswith(suffix):
            return f"{key[:-len(suffix)]}u_{suffix}"
    raise KeyError(key)


def calibrate(work: Path, index: int, unit_file: Path, unit, static_s: float) -> dict | None:  # noqa: ANN001
    station = work / f"station-{index}.toml"
    station.write_text((ROOT / "fixtures" / "stations" / "sim.toml").read_text().replace("seed = 1",
                                                                                        f"seed = {index + 1}"))
    turn_on = {"gyro_turn_on_dph": max(unit.gyro.bias_repeatability) / DEG_PER_HOUR,
               "accel_turn_on_ug": max(unit.accel.bias_repeatability) / MICRO_G}
    out = work / f"record-{index}"
    options = [a for k, v in {"static_s": static_s, **turn_on}.items() for a in ("--param", f"{k}={v}")]
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "run", "calibration", "--station", str(station),
                           "--sim-unit", str(unit_file), "--out", str(out), "--history", str(work / "h.sqlite"),
                           *options], cwd=ROOT, check=False, capture_output=True, text=True, timeout=1800,
                          env={**os.environ, "BENCH_SIM_NVM": str(work / f"nvm-{index}")})
    if not (out / "results.json").exists():
        lines = done.stderr.strip().splitlines()
        print(f"unit {index}: no results ({lines[-1] if lines else done.returncode}), left out", flush=True)
        return None
    return json.loads((out / "results.json").read_text())["calibration"]


def main(units: int, static_s: float, population_file: str) -> None:
    population = load_population(ROOT / population_file)
    z: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for index in range(units):
            unit_file = work / f"unit-{index}.toml"
            unit = population.write_member(index, unit_file)
            section = calibrate(work, index, unit_file, unit, static_s)
            if section is None:
                continue
            mine = []
            for key, truth in truths(unit).items():
                estimate, u = np.ravel(section[key]), np.ravel(section[u_key(key)])
                if key.endswith("misalignment_mrad"):
                    estimate, u = estimate[OFF.ravel()], u[OFF.ravel()]
                z.setdefault(key, []).extend(((estimate - truth) / u).tolist())
                mine.extend(np.abs((estimate - truth) / u))
            print(f"unit {index}: {np.mean(np.array(mine) <= 2):.0%} within 2 u, max {max(mine):.2f} u", flush=True)
    every = np.concatenate([np.asarray(v) for v in z.values()])
    print(f"{units} units, static_s = {static_s:g} s: {np.mean(np.abs(every) <= 2):.1%} of {every.size} estimates "
          f"within 2 u of the truth")
    for key, values in z.items():
        values = np.abs(values)
        print(f"  {key:34s} within 2 u {np.mean(values <= 2):6.1%}   max |error|/u {values.max():.2f}")


if __name__ == "__main__":
    args = sys.argv[1:]
    main(int(args[0]) if args else 10, float(args[1]) if len(args) > 1 else 30.0,
         args[2] if len(args) > 2 else "fixtures/populations/sim-paper.toml")
