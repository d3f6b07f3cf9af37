"""``bench simulate`` through the real entry point."""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[2]
KEYS = {"heading_deg", "pitch_deg", "roll_deg", "latitude_deg", "heading_error_deg", "pitch_error_deg",
        "roll_error_deg", "latitude_error_deg", "stage", "sim_seconds", "wall_seconds"}


def bench(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "bench.cli.main", *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=300)


def test_simulate_prints_one_json_object():
    done = bench("simulate", "--unit", "fixtures/units/sim-ideal.toml", "--heading", "123", "--pitch", "-40",
                 "--roll", "75", "--latitude", "51.53", "--seed", "3", "--json")
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert KEYS <= set(result)
    assert abs(result["heading_deg"] - 123.0) < 0.005
    assert abs(result["heading_error_deg"]) < 0.005
    assert result["stage"] == 3
    assert result["sim_seconds"] == 660.0


def test_simulate_tumbling_option(tmp_path):
    done = bench("simulate", "--unit", "fixtures/units/sim-ideal.toml", "--duration", "700", "--average", "60",
                 "--tumble-axis", "y", "--tumble-rate", "10", "--json")
    assert done.returncode == 0, done.stderr
    assert abs(json.loads(done.stdout)["max_abs_heading_error_deg"]) < 0.05


def test_bad_unit_file_is_a_clear_error(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[unit]\nserial = "X"\n[gyro]\nbias_dph = [1, 2]\n')
    done = bench("simulate", "--unit", str(bad))
    assert done.returncode == 2
    assert str(bad) in done.stderr and "gyro.bias_dph" in done.stderr
    assert "Traceback" not in done.stderr


def test_bad_arguments_are_clear_errors():
    done = bench("simulate", "--unit", "fixtures/units/sim-ideal.toml", "--duration", "100")
    assert done.returncode == 2 and "--duration" in done.stderr and "Traceback" not in done.stderr
    done = bench("simulate", "--unit", "fixtures/units/sim-ideal.toml", "--latitude", "90")
    assert done.returncode == 2 and "--latitude" in done.stderr
    done = bench("simulate", "--unit", "fixtures/units/sim-ideal.toml", "--seed", "-1")
    assert done.returncode == 2 and "--seed" in done.stderr and "Traceback" not in done.stderr
