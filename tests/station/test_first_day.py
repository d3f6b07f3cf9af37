"""The README's "Real hardware" chapter (docs/hardware.md) followed on python-can's ``virtual`` interface:
the hardware example station file copied and filled in as a lab would, a simulated table serving that bus
and a simulated unit on a pseudo-terminal behind it, then a first ``bench table status``, ``bench unit info``
and a first campaign with an operator, through the CLI as on hardware (real-time pacing, no [simulation])."""

import contextlib
import io
import json
import re

import pytest

from bench.cli.main import main
from bench.sim.station import SimulatedStation
from bench.sim.unit.definition import load_unit
from bench.station import REPO_ROOT, load_station

QUICK_ALIGNMENT = """
[algorithm]
coarse_alignment_s = 2.0
fine_alignment_s = 4.0
fine_settling_period_s = 4.0
moving_average_s = 2.0
"""
"""The reference unit with an alignment of seconds, not minutes: a hardware-paced campaign runs in real time."""


def bench(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main([str(a) for a in argv])
    return code, out.getvalue(), err.getvalue()


@pytest.fixture
def lab_table(tmp_path, monkeypatch):
    """A simulated station serving its table on a virtual channel and its unit on a pty, as hardware would."""
    monkeypatch.setenv("BENCH_SIM_NVM", str(tmp_path / "nvm"))
    unit_file = tmp_path / "quick-unit.toml"
    reference = (REPO_ROOT / "fixtures/units/sim-paper.toml").read_text()
    unit_file.write_text(reference.replace('serial = "SIM-PAPER-0001"', 'serial = "FIRST-DAY-0001"') + QUICK_ALIGNMENT)
    simulated = SimulatedStation(load_station(REPO_ROOT / "fixtures/stations/sim.toml"), load_unit(unit_file),
                                 memory=tmp_path / "nvm.json", speed=1.0)
    simulated.table.held_to_samples = True
    simulated.table.sample_lead = simulated.table.trajectory_sample_lead = 0.05
    try:
        yield simulated
    finally:
        simulated.close()


def filled_in(template: str, **keys: str) -> str:
    """The example station file with ``section.key = value`` replaced, as the chapter's table says."""
    for dotted, value in keys.items():
        section, key = dotted.split(".")
        block = re.search(rf"^\[{section}\]\n(.*?)(?=^\[|\Z)", template, re.S | re.M)
        assert block, section
        body = block.group(1)
        line = re.compile(rf"^{key} = .*$", re.M)
        body = line.sub(f"{key} = {value}", body) if line.search(body) else f"{key} = {value}\n" + body
        template = template[:block.start(1)] + body + template[block.end(1):]
    return template


def test_the_hardware_chapter_on_a_virtual_bus_up_to_a_first_campaign(lab_table, tmp_path):
    # 3. the station file: the hardware example copied, its bus, port and lab filled in
    station = tmp_path / "my-table.toml"
    example = (REPO_ROOT / "fixtures/stations/socketcan-lab.toml").read_text()
    station.write_text(filled_in(example, **{"station.lab": '"fixtures/labs/sim-lab.toml"',
                                             "can.interface": '"virtual"', "can.channel": f'"{lab_table.channel}"',
                                             "unit.port": f'"{lab_table.unit_url}"'}))
    assert load_station(station).simulation is None  # a hardware station to the bench

    # a CAN interface that cannot open is one line naming it (the example's own can0 on this machine)
    code, out, err = bench("table", "status", "--station", REPO_ROOT / "fixtures/stations/socketcan-lab.toml")
    assert code == 2 and err.startswith("bench: error: cannot open CAN interface 'socketcan' channel 'can0'")

    # 6. a first status, then the unit
    code, out, err = bench("table", "status", "--station", station, "--json", "--can-log", tmp_path / "status.asc")
    assert code == 0, err
    assert {name: axis["state"] for name, axis in json.loads(out)["axes"].items()} == \
        dict.fromkeys(("outer", "middle", "inner"), json.loads(out)["axes"]["outer"]["state"])
    code, out, err = bench("unit", "info", "--station", station, "--json")
    assert code == 0, err
    assert json.loads(out)["identity"]["serial_number"] == "FIRST-DAY-0001"

    # a first campaign, with its operator, into a record whose snapshot names the lab
    record = tmp_path / "record"
    code, out, err = bench("run", "heading_sweep", "--station", station, "--operator", "A. Operator", "--out", record,
                           "--history", tmp_path / "history.sqlite", "--param", "headings=2",
                           "--param", "dwell_s=0", "--param", "average_s=2", "--param", "settle_s=0",
                           "--param", "alignment_limit_s=60")
    assert code in (0, 1), err  # a finished campaign, passed or failed
    snapshot = json.loads((record / "snapshot.json").read_text())
    assert snapshot["operator"] == "A. Operator" and snapshot["lab"]["name"] == "Bench Simulation Laboratory"
    assert (record / "report.pdf").exists() and "record" in out

    # 5. the report signed: the record has its operator and its lab
    code, out, err = bench("approve", record, "--by", "Q. Manager", "--role", "quality manager")
    assert code == 0, err
    assert "Before this report is signed" not in (record / "report-r2.html").read_text(encoding="utf-8")
