"""Records: durable appends, resume after a torn write, nothing recorded twice."""

import json

import pytest

from bench.config import ConfigError
from bench.engine.events import Measurement, StateChanged, State
from bench.records.record import EVENTS, RESULTS, Record, software_identity


def test_results_survive_and_resume_skips_what_is_finished(tmp_path):
    record = Record.create(tmp_path / "c1", {"procedure": "run_to_run"})
    record.add("run 1", {"heading_deg": 0.12})
    record.add("run 2", {"heading_deg": -0.03})
    with (tmp_path / "c1" / RESULTS).open("a") as handle:   # a crash in the middle of a write
        handle.write('{"key": "run 3", "head')
    again = Record.open(tmp_path / "c1")
    assert list(again.finished) == ["run 1", "run 2"]
    assert again.snapshot == {"procedure": "run_to_run"}
    again.add("run 3", {"heading_deg": 0.05})
    lines = (tmp_path / "c1" / RESULTS).read_text().splitlines()
    assert [json.loads(line)["key"] for line in lines] == ["run 1", "run 2", "run 3"]
    with pytest.raises(ValueError, match="nothing is measured twice"):
        again.add("run 2", {"heading_deg": 0.0})


def test_a_corrupt_line_inside_the_log_is_an_error_not_a_silent_skip(tmp_path):
    record = Record.create(tmp_path / "c", {})
    record.add("a", {})
    (tmp_path / "c" / RESULTS).write_text('garbage\n{"key": "a"}\n')
    with pytest.raises(ConfigError, match="line 1"):
        Record.open(tmp_path / "c")


def test_create_refuses_an_existing_campaign_and_open_a_missing_one(tmp_path):
    Record.create(tmp_path / "c", {})
    with pytest.raises(ConfigError, match="--resume"):
        Record.create(tmp_path / "c", {})
    with pytest.raises(ConfigError, match="campaign record"):
        Record.open(tmp_path / "none")


def test_events_are_logged_as_plain_json(tmp_path):
    record = Record.create(tmp_path / "c", {})
    record.log_event(StateChanged(State.RUNNING))
    record.log_event(Measurement("sigma", 0.05, "deg", None, 0.054))
    rows = [json.loads(line) for line in (tmp_path / "c" / EVENTS).read_text().splitlines()]
    assert rows[0]["type"] == "StateChanged" and rows[0]["state"] == "running"
    assert rows[1]["value"] == 0.05 and rows[1]["high"] == 0.054


def test_software_identity_names_the_commit(tmp_path):
    identity = software_identity(tmp_path)  # not a checkout
    assert identity["commit"] == "unknown" and identity["version"]
