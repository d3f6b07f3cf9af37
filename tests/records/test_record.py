"""Records: durable appends, an append-only results log across resumes, the campaign lock, clear errors."""

import json
import os
import subprocess
import sys

import pytest

from bench.checked_toml import ConfigError
from bench.engine.events import Measurement, State, StateChanged
from bench.errors import BenchError
from bench.records.lock import RecordLock
from bench.records.record import EVENTS, LOCK, RESULTS, SNAPSHOT, Record, RecordError, software_identity


def two_runs(tmp_path):
    record = Record.create(tmp_path / "c1", {"procedure": "run_to_run"})
    record.add("run 1", {"heading_deg": 0.12})
    record.add("run 2", {"heading_deg": -0.03})
    return tmp_path / "c1" / RESULTS


def test_a_torn_tail_is_left_in_place_skipped_and_never_glued_to(tmp_path):
    results = two_runs(tmp_path)
    with results.open("a") as handle:   # a crash in the middle of a write
        handle.write('{"key": "run 3", "head')
    before = results.read_bytes()
    again = Record.open(tmp_path / "c1")
    assert list(again.finished) == ["run 1", "run 2"] and again.snapshot == {"procedure": "run_to_run"}
    assert again.problems == ["results.jsonl line 3: a torn write, skipped"]
    assert results.read_bytes() == before   # opening never rewrites
    again.add("run 3", {"heading_deg": 0.05})
    after = results.read_bytes()
    assert after.startswith(before)         # appended only: the earlier bytes unchanged
    assert after[len(before):] == b'\n{"heading_deg": 0.05, "key": "run 3"}\n'
    third = Record.open(tmp_path / "c1")    # the torn line now inside the log: still skipped, resumable again
    assert list(third.finished) == ["run 1", "run 2", "run 3"] and third.finished["run 3"]["heading_deg"] == 0.05
    with pytest.raises(ValueError, match="nothing is measured twice"):
        third.add("run 2", {"heading_deg": 0.0})


def test_a_last_line_that_lost_only_its_newline_is_kept_and_repaired_by_appending_one(tmp_path):
    results = two_runs(tmp_path)
    os.truncate(results, results.stat().st_size - 1)   # truncate -s -1
    before = results.read_bytes()
    again = Record.open(tmp_path / "c1")
    assert list(again.finished) == ["run 1", "run 2"] and again.problems == []
    again.add("run 3", {"heading_deg": 0.05})
    after = results.read_bytes()
    assert after.startswith(before) and after[len(before):len(before) + 1] == b"\n"
    assert [json.loads(line)["key"] for line in after.decode().splitlines()] == ["run 1", "run 2", "run 3"]


def test_a_key_recorded_twice_keeps_its_first_value_and_is_reported(tmp_path):
    results = two_runs(tmp_path)
    with results.open("a") as handle:   # two processes on one record, as before the lock
        handle.write('{"heading_deg": 9.9, "key": "run 1"}\n')
    before = results.read_bytes()
    again = Record.open(tmp_path / "c1")
    assert again.finished["run 1"]["heading_deg"] == 0.12
    assert again.problems == ["results.jsonl line 3: 'run 1' recorded again, the first value kept"]
    assert results.read_bytes() == before


def test_a_corrupt_line_inside_the_log_is_an_error_naming_file_and_line(tmp_path):
    record = Record.create(tmp_path / "c", {})
    record.add("a", {})
    (tmp_path / "c" / RESULTS).write_bytes(b'garbage\n{"key": "a"}\n')
    with pytest.raises(ConfigError, match=r"results.jsonl: line 1"):
        Record.open(tmp_path / "c")
    (tmp_path / "c" / RESULTS).write_bytes(b'\xff\xfe\x00\x01\n{"key": "a"}\n')
    with pytest.raises(ConfigError, match=r"results.jsonl: line 1"):
        Record.open(tmp_path / "c")


@pytest.mark.parametrize("damage", [b"", b'{"procedure": "run_to', b"\xff\xfe\x00garbage", b"[1, 2]"])
def test_a_damaged_snapshot_is_an_error_naming_the_file(tmp_path, damage):
    Record.create(tmp_path / "c", {"procedure": "run_to_run"})
    (tmp_path / "c" / SNAPSHOT).write_bytes(damage)
    with pytest.raises(RecordError) as error:
        Record.open(tmp_path / "c")
    assert str(tmp_path / "c" / SNAPSHOT) in str(error.value) and isinstance(error.value, BenchError)


def test_create_refuses_an_existing_campaign_and_open_a_missing_one(tmp_path):
    Record.create(tmp_path / "c", {})
    with pytest.raises(ConfigError, match="--resume"):
        Record.create(tmp_path / "c", {})
    with pytest.raises(ConfigError, match="campaign record"):
        Record.open(tmp_path / "none")


def test_the_lock_refuses_a_second_holder_naming_the_pid_and_follows_a_rename(tmp_path):
    lock = RecordLock(tmp_path / "incoming").acquire()
    with pytest.raises(RecordError, match=f"process {os.getpid()} holds it"):
        RecordLock(tmp_path / "incoming").acquire()
    (tmp_path / "incoming").rename(tmp_path / "SERIAL")   # the record named once the unit is known
    with pytest.raises(RecordError, match="no other campaign is using"):
        RecordLock(tmp_path / "SERIAL").acquire()
    lock.release()
    assert not (tmp_path / "SERIAL" / LOCK).exists()  # removed where the rename took it: no stale pid file
    with RecordLock(tmp_path / "SERIAL"):
        assert (tmp_path / "SERIAL" / LOCK).read_text() == f"{os.getpid()}\n"
    assert not (tmp_path / "SERIAL" / LOCK).exists() and (tmp_path / "SERIAL").is_dir()


def test_the_lock_of_another_process_is_refused_and_dies_with_it(tmp_path):
    holder = subprocess.Popen([sys.executable, "-c", (
        "import time; from pathlib import Path; from bench.records.lock import RecordLock\n"
        f"lock = RecordLock(Path({str(tmp_path / 'c')!r})).acquire(); print('held', flush=True); time.sleep(60)")],
        stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(RecordError, match=f"process {holder.pid} holds it"):
            RecordLock(tmp_path / "c").acquire()
    finally:
        holder.kill()   # SIGKILL: the kernel drops the lock, none is left stale
        holder.wait()
    with RecordLock(tmp_path / "c"):
        pass


def test_events_are_logged_as_plain_json_with_the_measurements_verdict(tmp_path):
    record = Record.create(tmp_path / "c", {})
    record.log_event(StateChanged(State.RUNNING))
    record.log_event(Measurement("sigma", 0.06, "deg", None, 0.054))
    rows = [json.loads(line) for line in (tmp_path / "c" / EVENTS).read_text().splitlines()]
    assert rows[0]["type"] == "StateChanged" and rows[0]["state"] == "running"
    assert rows[1]["value"] == 0.06 and rows[1]["high"] == 0.054 and rows[1]["verdict"] == "FAIL"


def test_software_identity_names_the_commit(tmp_path):
    identity = software_identity(tmp_path)  # not a checkout
    assert identity["commit"] == "unknown" and identity["version"]


def _bench(*args, cwd=None):  # noqa: ANN001, ANN202
    return subprocess.run([sys.executable, "-m", "bench.cli.main", *args], capture_output=True, text=True,
                          timeout=120, cwd=cwd)


@pytest.mark.parametrize("name, damage", [(SNAPSHOT, b'{"procedure": "run_to'), (RESULTS, b'garbage\n{"key": "a"}\n')])
def test_a_damaged_record_is_a_message_naming_the_file_and_exit_2_never_a_traceback(tmp_path, name, damage):
    record = Record.create(tmp_path / "c", {"procedure": "run_to_run", "parameters": {}})
    record.add("run 1", {"heading_deg": 0.1})
    (tmp_path / "c" / name).write_bytes(damage)
    for args in (["run", "run_to_run", "--resume", str(tmp_path / "c"), "--history", str(tmp_path / "h.sqlite")],
                 ["report", str(tmp_path / "c")]):
        done = _bench(*args)
        assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
        named = name if args[0] == "run" or name == SNAPSHOT else "results.json"  # a report reads the summary
        assert str(tmp_path / "c" / named) in done.stderr
