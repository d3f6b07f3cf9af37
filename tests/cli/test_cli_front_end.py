"""The command line as a new user meets it (issue 16): each command through the real entry point in a
subprocess, good and bad input; every front-end error one line ``bench: error: …`` with exit 2."""

import json
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from bench import __version__
from bench.campaign.runner import load_procedure

ROOT = Path(__file__).parents[2]
UNIT = "fixtures/units/sim-paper.toml"


def bench(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "bench.cli.main", *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=300, env=env)


def error_line(done: subprocess.CompletedProcess) -> str:
    """The one error line: exit 2, no traceback, ``bench: error:`` (after argparse's usage, if any)."""
    assert done.returncode == 2, (done.returncode, done.stderr)
    assert "Traceback" not in done.stderr and done.stdout == ""
    lines = [line for line in done.stderr.splitlines() if line.startswith("bench: error:")]
    assert len(lines) == 1, done.stderr
    return lines[0]


@pytest.mark.parametrize("option, value", [("--heading", "nan"), ("--roll", "inf"), ("--pitch=", "-inf"),
                                           ("--duration", "nan"), ("--average", "nan"), ("--tumble-rate", "nan"),
                                           ("--latitude", "90"), ("--average", "0"), ("--duration", "-5"),
                                           ("--gravity", "0"), ("--seed", "-1"), ("--heading", "ten")])
def test_simulate_refuses_numbers_that_are_not_finite_or_sensible_before_running(option, value):
    args = [option + value] if option.endswith("=") else [option, value]
    line = error_line(bench("simulate", "--unit", UNIT, *args))
    assert f"argument {option.rstrip('=')}" in line and repr(value) in line and "expected" in line


def test_a_tumble_rate_without_an_axis_is_refused_not_ignored():
    line = error_line(bench("simulate", "--unit", UNIT, "--tumble-rate", "10"))
    assert "--tumble-rate" in line and "--tumble-axis" in line


def test_simulate_help_shows_the_defaults():
    done = bench("simulate", "--help")
    assert done.returncode == 0
    help_text = " ".join(done.stdout.split())
    for shown in ("(default: 51.53)", "(default: 60.0)", "(default: 9.80665)", "(default: 0.0)"):
        assert shown in help_text


@pytest.mark.parametrize("args, option", [(("rate", "--axis", "outer", "--rate", "5", "--duration", "-1"),
                                           "--duration"),
                                          (("rate", "--axis", "outer", "--rate", "nan"), "--rate"),
                                          (("move", "--outer", "inf"), "--outer")])
def test_table_refuses_bad_numbers_before_the_bus_is_opened(args, option):
    line = error_line(bench("table", *args))
    assert f"argument {option}" in line


def test_a_move_with_no_axis_is_refused():
    assert "at least one of --outer" in error_line(bench("table", "move"))


def test_a_simulated_table_says_it_starts_fresh_and_points_at_sim_serve():
    done = bench("table", "status")
    assert done.returncode == 0, done.stderr
    assert "fault            none" in done.stdout and "None" not in done.stdout
    assert "bench sim serve" in done.stderr and "starts at home for each command" in done.stderr


def test_a_port_that_does_not_exist_is_one_error_with_exit_2(tmp_path):
    line = error_line(bench("unit", "info", "--port", str(tmp_path / "ttyNONEXISTENT")))
    assert "cannot open the unit's port" in line and "ttyNONEXISTENT" in line and line.count("[Errno") == 1


def test_a_can_interface_that_cannot_open_names_bus_channel_and_cause():
    done = bench("table", "status", "--station", "fixtures/stations/socketcan-lab.toml")
    line = error_line(done)
    assert "cannot open CAN interface 'socketcan' channel 'can0'" in line and line.count("[Errno") <= 1


def test_version_and_the_procedures_with_their_parameters():
    done = bench("--version")
    assert done.returncode == 0 and done.stdout.strip() == f"bench {__version__}"
    done = bench("procedures", "--json")
    assert done.returncode == 0, done.stderr
    listed = json.loads(done.stdout)
    assert set(listed) == {p.stem for p in (ROOT / "procedures").glob("*.py")}
    for name, described in listed.items():             # what is listed is what each script declares
        declared = list(load_procedure(name).PARAMETERS)
        assert [p["name"] for p in described["parameters"]] == [p.name for p in declared]
        assert [(p["default"], p["unit"], p["minimum"], p["maximum"]) for p in described["parameters"]] == \
            [(p.default, p.unit, p.minimum, p.maximum) for p in declared]
    text = bench("procedures", "run_to_run").stdout
    assert "runs" in text and "default 26" in text and "an integer in [2, 500]" in text
    assert "limit_sigma_deg" in text and "deg" in text and "bench run PROCEDURE --param" in text
    assert "known: acceptance" in error_line(bench("procedures", "no_such"))


def test_history_refuses_a_missing_or_non_database_file_and_creates_nothing(tmp_path):
    missing = tmp_path / "histroy.sqlite"
    assert "expected an existing history database" in error_line(bench("history", "--history", str(missing)))
    assert not missing.exists()
    text_file = tmp_path / "notes.txt"
    text_file.write_text("not a database")
    assert "notes.txt" in error_line(bench("history", "--history", str(text_file)))
    other = tmp_path / "other.sqlite"
    with sqlite3.connect(other) as db:
        db.execute("CREATE TABLE something (x)")
    assert "no campaigns table" in error_line(bench("history", "--history", str(other)))
    with sqlite3.connect(other) as db:                  # and it was not changed
        assert [row[0] for row in db.execute("SELECT name FROM sqlite_master")] == ["something"]


def test_sim_reset_forgets_a_simulated_units_stored_coefficients(tmp_path):
    env = {**__import__("os").environ, "BENCH_SIM_NVM": str(tmp_path)}
    memory = tmp_path / "SIM-DEGRADED-01.json"
    memory.write_text("{}")
    (tmp_path / "SIM-PAPER-0001.json").write_text("{}")
    done = bench("sim", "reset", "--sim-unit", "fixtures/units/sim-degraded.toml", env=env)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"removed {memory}" and not memory.exists()
    assert (tmp_path / "SIM-PAPER-0001.json").exists()
    assert "nothing to reset" in bench("sim", "reset", "--sim-unit", "fixtures/units/sim-degraded.toml",
                                       env=env).stdout
    done = bench("sim", "reset", "--all", env=env)
    assert done.returncode == 0 and list(tmp_path.iterdir()) == []
