"""``bench history`` as an operator uses it: queries, CSV/JSON export, --rebuild, and bad databases as messages."""

import csv
import io
import json
import subprocess
import sys
from pathlib import Path

import pytest

from bench.cli.main import main
from bench.history import Entry, History
from tests.history.test_history import make_record

ROOT = Path(__file__).parents[2]


@pytest.fixture
def bench(capsys):
    """``bench history ARGS`` in this process: (exit code, stdout, stderr)."""
    def run(*args: str) -> subprocess.CompletedProcess:
        code = main(["history", *args])
        out, err = capsys.readouterr()
        return subprocess.CompletedProcess(args, code, out, err)
    return run


def test_queries_and_exports(bench, database, tmp_path):
    history = History(database, queue_dir=tmp_path / "q")
    history.finish(Entry("r/1", "U1", "acceptance", "20261201T080000Z", "20261201T090000Z", "PASS",
                         {"max_abs_heading_error_deg": 0.2}, "sim", "SG", "h"))
    history.finish(Entry("r/2", "U2", "run_to_run", "20261202T080000Z", "20261202T090000Z", "FAIL",
                         {"sigma_heading_deg": 0.07}, "kpa5", "SG", "h"))
    listed = json.loads(bench("--history", database, "--json", "--unit", "U2").stdout)
    assert [(e["record_path"], e["station"], e["verdict"]) for e in listed] == [("r/2", "kpa5", "FAIL")]
    rows = list(csv.DictReader(io.StringIO(bench("--history", database, "--csv").stdout)))
    assert [(r["unit_serial"], r["max_abs_heading_error_deg"], r["sigma_heading_deg"]) for r in rows] == [
        ("U1", "0.2", ""), ("U2", "", "0.07")]
    text = bench("--history", database, "--station", "sim", "--since", "2026-12-01", "--verdict", "PASS").stdout
    assert "r/1" in text and "r/2" not in text
    assert bench("--history", database, "--until", "2026-11-30").stdout.strip() == "no campaigns match"


def test_rebuild_writes_the_rows_of_the_records(bench, database, tmp_path):
    make_record(tmp_path / "reports" / "U9" / "20261205T080000Z", unit="U9", started="20261205T080000Z",
                results={"verdict": "PASS", "measurements": [{"name": "static max", "value": 0.3,
                                                              "figure": "max_abs_heading_error_deg"}]})
    done = bench("--history", database, "--rebuild", str(tmp_path / "reports"))
    assert done.returncode == 0 and "1 record(s) written" in done.stdout, done.stderr
    assert [(e.unit_serial, e.verdict, e.key_figures) for e in History(database).entries()] == [
        ("U9", "PASS", {"max_abs_heading_error_deg": 0.3})]


def test_bad_databases_are_one_line_messages_with_exit_2_and_nothing_is_created(bench, tmp_path):
    misspelt = tmp_path / "reprots" / "history.sqlite"
    done = bench("--history", str(misspelt))
    assert done.returncode == 2 and str(misspelt) in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "reprots").exists()
    text_file = tmp_path / "station.toml"
    text_file.write_text("[station]\n")
    for target in (str(text_file), f"sqlite:///{text_file}", "mysql://x@y/z"):
        done = bench("--history", target)
        assert done.returncode == 2 and "Traceback" not in done.stderr and done.stderr.startswith("bench: error:"), \
            (target, done.stderr)
    assert str(text_file) in bench("--history", str(text_file)).stderr
    assert text_file.read_text() == "[station]\n"


def test_the_installed_command_prints_no_traceback_for_a_non_database(tmp_path):
    (tmp_path / "notes.txt").write_text("hello")
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "history", "--history", str(tmp_path / "notes.txt")],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and done.stderr.strip() == (
        f"bench: error: {tmp_path / 'notes.txt'}: expected an SQLite database (this file is not one)")
