"""``bench table``: JSON and text output, exit codes, errors without tracebacks."""

from __future__ import annotations

import json

import pytest

import bench.cli.main as cli

from turntable_helpers import STATIONS


@pytest.fixture(autouse=True)
def only_table_command(monkeypatch):
    monkeypatch.setattr(cli, "COMMANDS", ("table",))  # other commands are not this module's concern


def run(capsys, *argv):
    code = cli.main(["table", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_move_prints_the_settled_angles_as_json(capsys, tmp_path):
    code, out, err = run(capsys, "move", "--station", str(STATIONS / "sim.toml"), "--outer", "350", "--middle", "-12.5",
                         "--inner", "33", "--json", "--can-log", str(tmp_path / "move.asc"))
    assert code == 0, err
    result = json.loads(out)
    assert result["settled"] is True
    assert result["outer_deg"] == pytest.approx(350, abs=1 / 3600)
    assert result["middle_deg"] == pytest.approx(-12.5, abs=1 / 3600)
    assert result["inner_deg"] == pytest.approx(33, abs=1 / 3600)
    assert 0.5 < result["sim_seconds"] < 10
    assert (tmp_path / "move.asc").stat().st_size > 0


def test_status_rate_home_stop(capsys, tmp_path):
    log = ["--can-log", str(tmp_path / "s.asc")]
    code, out, _ = run(capsys, "status", "--json", *log)  # read-only: a fresh drive stays as it booted
    assert code == 0 and json.loads(out)["axes"]["middle"]["state"] == "SWITCH_ON_DISABLED"
    code, out, _ = run(capsys, "rate", "--axis", "inner", "--rate", "-25", "--duration", "2", "--json", *log)
    result = json.loads(out)
    assert code == 0 and result["mean_rate_deg_s"] == pytest.approx(-25, rel=1e-4)
    assert result["reached_deg_s"] == pytest.approx(-25, rel=1e-3) and result["u_rate_deg_s"] < 1e-3
    for action in ("home", "stop"):
        code, out, _ = run(capsys, action, *log)
        assert code == 0 and "OPERATION_ENABLED" in out


def test_soft_limit_and_bad_station_exit_2_with_a_message(capsys, tmp_path):
    code, out, err = run(capsys, "move", "--middle", "120", "--can-log", str(tmp_path / "x.asc"))
    assert code == 2 and "turntable.middle: target" in err and "Traceback" not in err
    bad = tmp_path / "bad.toml"
    bad.write_text((STATIONS / "sim.toml").read_text().replace("node_id = 2", "node_id = 200"))
    code, out, err = run(capsys, "status", "--station", str(bad))
    assert code == 2 and f"{bad}: turntable.middle.node_id: expected a value <= 127, got 200" in err


def test_a_fault_exits_2_naming_axis_and_cause(capsys, tmp_path):
    station = tmp_path / "faulty.toml"
    station.write_text((STATIONS / "sim.toml").read_text()
                       + '\n[simulation.fault]\naxis = "inner"\nkind = "drive_fault"\nat_s = 0.5\n')
    code, out, err = run(capsys, "move", "--station", str(station), "--inner", "90", "--can-log", str(tmp_path / "f.asc"))
    assert code == 2  # a fault is an unfinished command, as everywhere else (bench.cli.arguments.fail)
    assert "bench: error: table fault: axis inner: drive in FAULT" in err and "0x2310" in err


def test_commission_on_the_simulated_station_finds_every_drive_able_to_run(capsys, tmp_path):
    code, out, err = run(capsys, "commission", "--station", str(STATIONS / "sim.toml"), "--can-log",
                         str(tmp_path / "c.asc"))
    assert code == 0, err
    assert out.count("missing      none: it can run") == 3
    assert "identity     vendor 0x00000000, product 0x42454E43, revision 0x00010000, serial 0x00000001" in out
    assert "supported drive modes 0x6502 0x00000065" in out
