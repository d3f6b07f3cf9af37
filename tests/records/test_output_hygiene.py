"""Identity strings between the bench and its readers: control characters refused at input, CSV cells a
spreadsheet would run quoted (OWASP CSV injection), terminal lines with non-printables escaped."""

from __future__ import annotations

import csv
import io
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from bench.campaign.runner import run_campaign
from bench.cli.main import main
from bench.cli.run import ProgressPrinter
from bench.checked_toml import ConfigError
from bench.engine.events import LogLine
from bench.history import Entry, History
from bench.history.export import to_csv
from bench.sgunit import codec
from bench.sgunit.driver import UnitDriver
from bench.sgunit.messages import Identity

ROOT = Path(__file__).parents[2]
PROCEDURE = str(ROOT / "tests" / "campaign" / "procedures" / "phases.py")
HOSTILE = "=cmd|' /C calc'!A0"


def entry(serial: str, station: str = "sim") -> Entry:
    return Entry("r/1", serial, "acceptance", "20261201T080000Z", "20261201T090000Z", "PASS",
                 {"max_abs_heading_error_deg": -0.2}, station, "SG", "h")


@pytest.mark.parametrize("cell", [HOSTILE, "+1+1", "-2+3", "@SUM(A1:A9)", "\t=1"])
def test_a_csv_cell_a_spreadsheet_would_run_is_quoted_and_numbers_are_not(cell):
    rows = list(csv.DictReader(io.StringIO(to_csv([entry(cell, station=cell)]))))
    assert rows[0]["unit_serial"] == "'" + cell and rows[0]["station"] == "'" + cell
    assert rows[0]["max_abs_heading_error_deg"] == "-0.2"  # a number is a number, not a formula


def test_the_history_listing_shows_escape_sequences_and_newlines_escaped(tmp_path, capsys):
    database = f"sqlite:///{tmp_path / 'h.sqlite'}"
    History(database, queue_dir=tmp_path / "q").finish(entry("U\x1b[2J1\nforged"))
    assert main(["history", "--history", database]) == 0
    out = capsys.readouterr().out
    assert "\x1b" not in out and "U\\x1b[2J1\\nforged" in out and len(out.strip().splitlines()) == 1


def test_the_progress_printer_escapes_non_printables_but_keeps_its_own_lines():
    stream = io.StringIO()
    ProgressPrinter(stream)(LogLine("error", "unit \x1b]0;owned\x07 went away\nsecond line"))
    assert stream.getvalue() == "\nunit \\x1b]0;owned\\x07 went away\nsecond line\n"


def test_a_nul_inside_an_identity_field_is_kept_not_cut():
    frame = codec._encode_identity(Identity("A\0B", "SG-1", "1.0", 1, 100, 1))
    assert codec._decode_identity(frame, 0).serial_number == "A\x00B"  # was "A"


@pytest.mark.parametrize("serial", ["A\\u0000B", "\\u001b[31mRED", "two\\nlines"])
def test_a_simulated_unit_whose_serial_holds_control_characters_is_refused_and_leaves_no_record(tmp_path, serial):
    ideal = (ROOT / "fixtures/units/sim-ideal.toml").read_text()
    line = next(line for line in ideal.splitlines() if line.startswith("serial"))
    unit = tmp_path / "unit.toml"
    unit.write_text(ideal.replace(line, f'serial = "{serial}"'))
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "run", PROCEDURE, "--sim-unit", str(unit),
                           "--out", str(tmp_path / "record"), "--history", str(tmp_path / "h.sqlite")],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert f"bench: error: {unit}: unit.serial: expected 1 to 16 printable ASCII characters" in done.stderr
    assert not (tmp_path / "record").exists()


def test_a_unit_that_sends_an_escape_sequence_in_its_identity_is_refused_before_the_record(tmp_path, monkeypatch):
    identity = UnitDriver.identity
    monkeypatch.setattr(UnitDriver, "identity", lambda self: replace(identity(self), serial_number="X\x1b[2J"))
    with pytest.raises(ConfigError, match=r"the unit's IDENTITY: serial_number: expected printable text .*X\\\\x1b"):
        run_campaign(PROCEDURE, None, out=tmp_path / "record", history=tmp_path / "h.sqlite")
    assert not (tmp_path / "record").exists()  # neither its logs nor the lock's directory


def test_an_operator_name_with_control_characters_is_refused_before_the_station_opens(tmp_path):
    with pytest.raises(ConfigError, match=r"--operator: NAME: expected printable text"):
        run_campaign(PROCEDURE, None, out=tmp_path / "record", history=tmp_path / "h.sqlite", operator="Jo\x1b[8m")
    assert not (tmp_path / "record").exists()
