"""The noise procedure end to end on the simulated station: the unit file's noise terms come back."""

import copy
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from bench.checked_toml import ConfigError
from bench.physics.earth import DEG_PER_HOUR, MICRO_G
from bench.reports.record import load_results
from bench.sim.unit.definition import load_unit

ROOT = Path(__file__).parents[2]
EXIT = {"PASS": 0, "FAIL": 1}
"""The exit code of a finished campaign, by its verdict."""
UNIT = ROOT / "fixtures" / "units" / "sim-noise.toml"


@pytest.fixture(scope="module")
def campaign(tmp_path_factory) -> tuple[int, Path, dict]:
    """A 4-h record at 10 Hz (sim-noise's floor is read from ~7 s to 1600 s): ~25 s wall on an idle machine."""
    tmp = tmp_path_factory.mktemp("noise")
    out = tmp / "record"
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "run", "noise", "--sim-unit", str(UNIT),
                           "--param", "duration_s=14400", "--param", "chunk_s=3600", "--out", str(out),
                           "--history", str(tmp / "history.sqlite")],
                          cwd=ROOT, capture_output=True, text=True, timeout=600, check=False)
    results = json.loads((out / "results.json").read_text())
    assert done.returncode == EXIT[results["verdict"]], done.stderr
    return done.returncode, out, results


def test_noise_recovers_the_unit_files_arw_bias_instability_and_vrw(campaign):
    code, out, results = campaign
    noise, unit = results["noise"], load_unit(UNIT)
    arw = unit.gyro.white_noise / math.radians(1.0) * 60.0  # °/√h
    instability = unit.gyro.bias_instability / DEG_PER_HOUR
    vrw = unit.accel.white_noise / MICRO_G
    for key, truth in (("gyro_arw_deg_rth", arw), ("gyro_bias_instability_dph", instability),
                       ("accel_vrw_ug_rthz", vrw)):
        for axis in range(3):
            assert abs(noise[key][axis] - truth[axis]) < 0.1 * truth[axis], (key, noise[key], truth)
    assert noise["segments"] == 1 and noise["samples"] == 144000  # the chunks join without a lost period
    assert all(sigma == pytest.approx(60.0 * arw[0], rel=0.5) for sigma in noise["gyro_sigma_raw_1s_dph"])
    assert max(noise["gyro_sigma_filtered_dph"]) < noise["limit_sigma_filtered_dph"]
    assert code == 0 and noise["verdict"] == results["verdict"] == "PASS"
    assert sorted(p.name for p in out.glob("noise-*.npz")) == [f"noise-00{n}.npz" for n in range(1, 5)]


def test_the_report_draws_the_allan_plot_from_the_record_alone(campaign):
    _, out, results = campaign
    allan = results["noise"]["allan"]
    assert len(allan["tau_s"]) >= 10 and allan["tau_s"][-1] > 1000.0
    assert all(low <= adev <= high for low, adev, high in zip(allan["gyro_ci_low_dph"][0], allan["gyro_adev_dph"][0],
                                                              allan["gyro_ci_high_dph"][0]))
    html = (out / "report.html").read_text()
    section = html[html.index("Sensor noise (Allan deviation)"):]
    assert "<svg" in section[:section.index("</table>")] and "Allan deviation" in section
    assert (out / "report.pdf").read_bytes().startswith(b"%PDF")


def test_a_wrong_allan_curve_in_the_record_is_named(campaign, tmp_path):
    results = copy.deepcopy(campaign[2])
    results["noise"]["allan"]["gyro_adev_dph"][1] = results["noise"]["allan"]["gyro_adev_dph"][1][:-1]
    bad = tmp_path / "results.json"
    bad.write_text(json.dumps(results))
    with pytest.raises(ConfigError, match="noise.allan.gyro_adev_dph"):
        load_results(bad)
