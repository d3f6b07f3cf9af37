"""Bad input across every command (issue 30): each case gives exactly one line ``bench: error: …`` on stderr,
nothing on stdout, exit 2, no usage block, no traceback, and it comes back (each bounded at 30 s).

Most cases run in-process through :func:`bench.cli.main.main` (fast: no interpreter start-up each); a handful
go through the real entry point in a subprocess, to show the same line reaches a terminal."""

import contextlib
import io
import shlex
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from bench.cli.main import main
from bench.history import History
from bench.history.entry import Entry

ROOT = Path(__file__).parents[2]
HANG_GUARD_S = 30.0
UNIT = "fixtures/units/sim-paper.toml"
LAB_STATION = "fixtures/stations/socketcan-lab.toml"
SIMULATE = f"simulate --unit {UNIT}"
ACCEPTANCE = "study acceptance --sim-unit " + UNIT

# {dir} an existing directory, {file} an existing text file, {binary} a binary file, {bad} a TOML syntax error,
# {missing} a path that does not exist, {ro} a place no file can be created in (even as root), {hist} a history
# with one campaign of unit CHECK-1 on station lab, {tmp} a fresh folder
CASES = [
    # the command itself
    "", "nosuch", "--nosuch", "Run acceptance", "--version=1",
    # simulate
    "simulate", "simulate --unit", "simulate --unit {missing}", "simulate --unit ''", "simulate --unit {dir}",
    "simulate --unit {binary}", "simulate --unit {bad}", "simulate --unit {file}",
    f"{SIMULATE} --heading nan", f"{SIMULATE} --heading inf", f"{SIMULATE} --heading 1e308",
    f"{SIMULATE} --heading 400",
    f"{SIMULATE} --heading ten", f"{SIMULATE} --pitch 91", f"{SIMULATE} --pitch -inf", f"{SIMULATE} --roll 181",
    f"{SIMULATE} --latitude 90", f"{SIMULATE} --latitude -90", f"{SIMULATE} --gravity 0", f"{SIMULATE} --gravity 20",
    f"{SIMULATE} --duration nan", f"{SIMULATE} --duration 0", f"{SIMULATE} --duration -5",
    f"{SIMULATE} --duration 1e308",
    f"{SIMULATE} --duration 1", f"{SIMULATE} --average 0", f"{SIMULATE} --average 1e9", f"{SIMULATE} --seed -1",
    f"{SIMULATE} --seed 1.5", f"{SIMULATE} --seed abc", f"{SIMULATE} --tumble-axis w", f"{SIMULATE} --tumble-rate nan",
    f"{SIMULATE} --tumble-rate 1e6", f"{SIMULATE} --tumble-rate 10", f"{SIMULATE} --json extra", f"{SIMULATE} --foo",
    # unit
    "unit", "unit nosuch", "unit info", "unit info --station {missing}", "unit info --station ''",
    "unit info --station {dir}", "unit info --station {binary}", "unit info --station {bad}", "unit info --port ''",
    "unit info --port {missing}", "unit info --baudrate 0", "unit info --baudrate -1", "unit info --baudrate abc",
    "unit info --baudrate 99999999999", "unit info --sim-unit {missing} --port {missing}",
    "unit stream --port {missing}",
    "unit stream --seconds 0", "unit stream --seconds -1", "unit stream --seconds nan", "unit stream --seconds inf",
    "unit stream --seconds 1e308", "unit stream --seconds abc", "unit stream --seconds 1 --print-every -1",
    "unit stream --seconds 1 --print-every nan", "unit stream --seconds 1 --attitude-rate -1",
    "unit stream --seconds 1 --attitude-rate 1000000", "unit stream --seconds 1 --attitude-rate 65536",
    "unit stream --seconds 1 --attitude-rate 1.5", "unit stream --seconds 1 --raw-rate 1000000",
    "unit stream --seconds 1 --nmea-rate 1000000", "unit stream --seconds 1 --csv {dir}",
    "unit stream --seconds 1 --csv {ro}/x.csv", "unit stream --seconds 1 --csv {file}/x.csv",
    "unit stream --seconds 1 --record {dir}", "unit stream --seconds 1 --record {ro}/x.sgraw",
    "unit calibration --write {missing}", "unit calibration --write {dir}", "unit calibration --write ''",
    "unit calibration --store --write",
    # table
    "table", "table nosuch", "table status --station {missing}", "table status --station ''",
    "table status --station {dir}", "table status --station {binary}", "table status --station {bad}",
    "table status --station {file}", f"table status --station {LAB_STATION}", "table move",
    "table move --outer nan", "table move --outer inf", "table move --outer 1e308", "table move --outer abc",
    "table move --middle 4000", "table move --inner -4000", "table rate --rate 5", "table rate --axis w --rate 5",
    "table rate --axis outer --rate nan", "table rate --axis outer --rate 1e6",
    "table rate --axis outer --rate 5 --duration 0", "table rate --axis outer --rate 5 --duration -1",
    "table rate --axis outer --rate 5 --duration 1e308", "table status --can-log {dir}",
    "table status --can-log {tmp}/x.txt", "table status --can-log {ro}/x.asc", "table stop --station {dir}",
    "table home --station ''", "table commission --station {dir}", "table commission --station {binary}",
    "table commission --can-log {ro}/x.asc",
    # sim
    "sim", "sim nosuch", "sim serve --station {missing}", "sim serve --station ''", "sim serve --station {dir}",
    "sim serve --station {binary}", f"sim serve --station {LAB_STATION}", "sim serve --unit-transport usb",
    "sim serve --unit-port -1", "sim serve --unit-port 70000", "sim serve --can-port 70000", "sim serve --seconds 0",
    "sim serve --seconds nan", "sim serve --seconds inf", "sim serve --seconds 1e308",
    "sim serve --write-station {ro}/x.toml", "sim serve --write-station {dir}", "sim serve --write-station {tmp}/x.txt",
    "sim serve --sim-unit {missing}", "sim serve --memory {dir}", "sim reset --station {missing}",
    f"sim reset --station {LAB_STATION}", "sim reset --sim-unit {missing}", "sim reset --sim-unit ''",
    # run
    "run", "run nosuchprocedure", "run ''", "run acceptance --station {missing}", "run acceptance --station ''",
    "run acceptance --station {dir}", "run acceptance --station {binary}", "run acceptance --station {bad}",
    "run acceptance --sim-unit {missing}", "run acceptance --sim-unit ''", "run acceptance --param x",
    "run acceptance --param nosuch=1", "run acceptance --param static.passes=abc",
    "run acceptance --param static.passes=0",
    "run acceptance --param static.passes=nan", "run acceptance --param static.passes=1e308",
    "run acceptance --out {file}", "run acceptance --out {ro}/record", "run acceptance --out {file}/record",
    "run acceptance --out ''", f"run acceptance --station {LAB_STATION}", "run acceptance --resume {missing}",
    "run acceptance --resume {file}",
    "run acceptance --resume {dir}", "run acceptance --resume ''", "run acceptance --history nosuch://x",
    # history
    "history --verdict MAYBE", "history --method cusum", "history --since notadate --history {hist}",
    "history --until 2026-13-40 --history {hist}", "history --history {missing}", "history --history {dir}",
    "history --history {binary}", "history --station-file {missing}", "history --station-file {dir}",
    "history --rebuild {missing}", "history --rebuild {file}", "history --rebuild {dir} --history {tmp}/h.sqlite",
    "history --rebuild", "history --chart x --history {hist}",
    "history --chart nosuchfigure --unit CHECK-1 --station lab --history {hist}",
    "history --chart sigma_deg --unit NOBODY --station lab --history {hist}", "history --baseline 1",
    "history --baseline abc", "history --baseline -1", "history --plot x.jpg",
    "history --plot {tmp}/x.png --history {hist}",
    "history --json --csv", "history --rebuild {dir} --flush", "history --alarms --history {hist}",
    f"history --alarms --station-file {LAB_STATION} --history {{hist}}",
    # report, approve
    "report", "report {missing}", "report {file}", "report {dir}", "report ''", "approve {dir}",
    "approve {missing} --by a --role b", "approve {dir} --by a --role b", "approve {file} --by a --role b",
    "approve '' --by a --role b",
    # gui (every case refused before a window opens)
    "gui --sim-speed 0", "gui --sim-speed nan", "gui --sim-speed inf", "gui --sim-speed 1e308", "gui --sim-speed -1",
    "gui --sim-speed abc", "gui --station {missing}", "gui --station ''", "gui --station {dir}",
    "gui --station {binary}",
    "gui --sim-unit {missing}", "gui --procedure nosuchprocedure",
    # study
    "study", "study acceptance", f"{ACCEPTANCE}", f"{ACCEPTANCE} --seeds 0", f"{ACCEPTANCE} --seeds -1",
    f"{ACCEPTANCE} --seeds nan", f"{ACCEPTANCE} --seeds abc", f"{ACCEPTANCE} --seeds 1e308",
    f"{ACCEPTANCE} --seeds 2 --workers 0", f"{ACCEPTANCE} --seeds 2 --workers -1",
    f"{ACCEPTANCE} --seeds 2 --noise-runs -1", f"{ACCEPTANCE} --seeds 2 --scheduler garbage",
    f"{ACCEPTANCE} --seeds 2 --scheduler tcp://", f"{ACCEPTANCE} --seeds 2 --scheduler tcp://127.0.0.1:99999",
    f"{ACCEPTANCE} --seeds 2 --scheduler http://127.0.0.1:8786", "study acceptance --sim-unit {missing} --seeds 2",
    "study acceptance --population {missing} --seeds 2", f"{ACCEPTANCE} --population {UNIT} --seeds 2",
    f"{ACCEPTANCE} --seeds 2 --station {{missing}}", f"{ACCEPTANCE} --seeds 2 --out {{file}}",
    f"study nosuchprocedure --sim-unit {UNIT} --seeds 2 --out {{tmp}}/s",
    # procedures
    "procedures ''", "procedures '  '", "procedures nosuch", "procedures acceptance extra",
]

SUBPROCESS_CASES = ["", "simulate --unit {bad}", "table move --outer 1e308", "unit stream --seconds 1e308",
                    "history --rebuild {missing}", "procedures ''"]


@pytest.fixture(scope="module")
def places(tmp_path_factory) -> dict[str, str]:
    base = tmp_path_factory.mktemp("bad-input")
    (base / "dir").mkdir()
    (base / "binary.toml").write_bytes(bytes(range(256)) * 4)
    (base / "bad.toml").write_text("[station\nname =")
    (base / "file.txt").write_text("a text file\n")
    history = History(base / "history.sqlite")
    history.finish(Entry("/lab/check/1", "CHECK-1", "run_to_run", "20261201T000000Z", "20261201T000000Z", "PASS",
                         {"sigma_deg": 0.05}, station="lab"))
    return {"dir": str(base / "dir"), "binary": str(base / "binary.toml"), "bad": str(base / "bad.toml"),
            "file": str(base / "file.txt"), "missing": str(base / "missing"), "ro": "/sys/bench-bad-input",
            "hist": str(base / "history.sqlite"), "tmp": str(base)}


def in_process(argv: list[str]) -> tuple[object, str, str]:
    """``main(argv)`` with its output captured, in a thread so that a hang fails the case instead of the run."""
    out, err, result = io.StringIO(), io.StringIO(), {}

    def target() -> None:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                result["code"] = main(argv)
            except SystemExit as exc:
                result["code"] = exc.code
            except BaseException as exc:  # noqa: BLE001 - the case's failure, reported below
                result["code"] = f"raised {type(exc).__name__}: {exc}"

    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    thread.join(HANG_GUARD_S)
    return ("hung" if thread.is_alive() else result.get("code")), out.getvalue(), err.getvalue()


def assert_one_error_line(code: object, out: str, err: str) -> str:
    assert code == 2, (code, err)
    assert out == "", out
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("bench: error: "), err
    assert "usage:" not in err and "Traceback" not in err and "details in" not in err, err
    return lines[0]


def test_there_are_at_least_150_cases_and_no_duplicates():
    assert len(CASES) >= 150 and len(set(CASES)) == len(CASES)


@pytest.mark.parametrize("case", CASES)
def test_a_bad_input_is_one_error_line_and_exit_2(case, places):
    argv = [a.format(**places) for a in shlex.split(case)]
    assert_one_error_line(*in_process(argv))


@pytest.mark.parametrize("case", SUBPROCESS_CASES)
def test_through_the_real_entry_point_too(case, places):
    argv = [a.format(**places) for a in shlex.split(case)]
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", *argv], capture_output=True, text=True, cwd=ROOT,
                          timeout=HANG_GUARD_S)
    assert_one_error_line(done.returncode, done.stdout, done.stderr)


@pytest.mark.parametrize("case, says", [
    ("unit info --station {dir}", "argument --station: expected a station file (TOML), got '{dir}' (a directory)"),
    ("table status --station ''", "expected a station file (TOML), got ''"),
    ("run acceptance --out {file}", "argument --out: expected a record directory, got '{file}' (an existing file)"),
    ("run acceptance --out {ro}/record", "cannot create a file in /sys"),
    ("unit stream --seconds 1 --attitude-rate 1000000", "argument --attitude-rate: expected an integer in [0, 65535]"),
    ("unit stream --seconds 1e308", "argument --seconds: expected a finite number in (0, 604800] s"),
    (f"{ACCEPTANCE} --seeds 2 --workers 0", "argument --workers: expected an integer in [1, 256], got '0'"),
    (f"{ACCEPTANCE} --seeds 2 --scheduler garbage", "expected a Dask scheduler address"),
    ("history --rebuild {missing}", "argument --rebuild: expected a directory of records, got '{missing}' (no such"),
    ("history --chart nosuchfigure --unit CHECK-1 --station lab --history {hist}",
     "--chart: expected a key figure of CHECK-1 on lab (sigma_deg), got 'nosuchfigure'"),
    ("procedures ''", "argument NAME: expected a procedure name, got ''"),
    (f"run acceptance --station {LAB_STATION}",
     f"cannot open CAN interface 'socketcan' channel 'can0' ({LAB_STATION}):"),
])
def test_the_line_names_the_option_or_file_and_what_was_expected(case, says, places):
    argv = [a.format(**places) for a in shlex.split(case)]
    line = assert_one_error_line(*in_process(argv))
    assert says.format(**places) in line, line


def test_a_binary_station_file_is_named_as_such(places):
    line = assert_one_error_line(*in_process(["sim", "reset", "--station", places["binary"]]))
    assert line.startswith(f"bench: error: {places['binary']}: expected a TOML text file in UTF-8") and "binary" in line
