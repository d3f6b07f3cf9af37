"""The lab file a station names: read and checked (file, key, expected), its certificate's due date warned of,
its decision rule and history database taking their places in a campaign."""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import pytest

from bench.campaign.runner import HISTORY, _with_lab_rule, history_target
from bench.checked_toml import ConfigError
from bench.engine.procedure import load_procedure
from bench.lab import TableCertificate, certificate_warning, lab_of, load_lab
from bench.station import load_station

ROOT = Path(__file__).resolve().parents[2]
SIM_LAB = ROOT / "fixtures" / "labs" / "sim-lab.toml"


def test_the_shipped_lab_file_reads_and_sim_kpa5_names_it():
    lab = load_lab(SIM_LAB)
    assert lab.name == "Bench Simulation Laboratory" and lab.accreditation.number == "SIM-0000"
    assert lab.certificate == TableCertificate("SIM-TT-0001", dt.date(2027, 12, 31), 30)
    assert lab.decision_rule == {"decision_rule": "simple"} and lab.history == ""
    station = load_station(ROOT / "fixtures" / "stations" / "sim-kpa5.toml")
    assert station.lab.resolve() == SIM_LAB.resolve()  # relative to the repository, as every path of a station
    assert lab_of(station.source, station.lab).name == lab.name
    assert load_station(ROOT / "fixtures" / "stations" / "sim.toml").lab.resolve() == SIM_LAB.resolve()  # quick start


def _lab(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "lab.toml"
    path.write_text(text)
    return path


GOOD = '[lab]\nname = "L"\naddress = "A"\n'


@pytest.mark.parametrize(("text", "key", "expected"), [
    ('[lab]\naddress = "A"\n', "lab.name", "required"),
    (GOOD + '[table_certificate]\nid = "C"\ndue = "31.12.2027"\n', "table_certificate.due", "a date"),
    (GOOD + '[table_certificate]\ndue = 2027-12-31\n', "table_certificate.id", "required"),
    (GOOD + '[decision]\nrule = "lenient"\n', "decision.rule", "one of simple"),
    (GOOD + '[decision]\nguard_r = -1\n', "decision.guard_r", "a number in"),
    (GOOD + '[accreditation]\nbody = "B"\nnumber = ""\nscope = "S"\n', "accreditation.number", "non-empty"),
    (GOOD + 'colour = "blue"\n', "lab.colour", "no such key"),
])
def test_a_bad_lab_file_names_the_file_the_key_and_what_was_expected(tmp_path, text, key, expected):
    path = _lab(tmp_path, text)
    with pytest.raises(ConfigError) as caught:
        load_lab(path)
    assert caught.value.source == str(path) and caught.value.key == key and expected in caught.value.expected


def test_a_station_naming_a_missing_lab_file_names_the_station_and_its_key(tmp_path):
    station = tmp_path / "station.toml"
    station.write_text((ROOT / "fixtures" / "stations" / "sim.toml").read_text().replace(
        'lab = "fixtures/labs/sim-lab.toml"', 'lab = "labs/nowhere.toml"'))
    loaded = load_station(station)
    assert loaded.lab == ROOT / "labs" / "nowhere.toml"  # relative to the repository root
    with pytest.raises(ConfigError, match="station.lab: expected a lab file") as caught:
        lab_of(loaded.source, loaded.lab)
    assert caught.value.source == str(station)


def test_the_certificate_is_warned_of_when_expired_or_due_within_the_lab_s_days():
    certificate = TableCertificate("TT-1", dt.date(2027, 1, 31), warn_days=30)
    assert certificate_warning(certificate, dt.date(2026, 12, 31)) == ""
    due = certificate_warning(certificate, dt.date(2027, 1, 11))
    assert "TT-1 is due on 2027-01-31, in 20 days" in due
    expired = certificate_warning(certificate, dt.date(2027, 2, 2))
    assert "TT-1 expired on 2027-01-31 (2 days before 2027-02-02)" in expired and "not traceable" in expired
    assert certificate_warning(None, dt.date(2027, 2, 2)) == ""


def test_the_history_url_is_the_option_then_the_station_then_the_lab_then_the_default(tmp_path):
    station = load_station(ROOT / "fixtures" / "stations" / "sim.toml")
    assert history_target(None, station, "") == HISTORY
    assert history_target(None, station, "postgresql+psycopg://lab/h") == "postgresql+psycopg://lab/h"
    text = (ROOT / "fixtures" / "stations" / "sim.toml").read_text().replace(
        'name = "sim"', 'name = "sim"\nhistory = "sqlite:///station.sqlite"')
    (tmp_path / "s.toml").write_text(text)
    own = load_station(tmp_path / "s.toml")
    assert history_target(None, own, "postgresql+psycopg://lab/h") == "sqlite:///station.sqlite"
    assert history_target("given.sqlite", own, "postgresql+psycopg://lab/h") == "given.sqlite"


def test_the_lab_s_decision_rule_is_the_default_and_a_param_still_wins():
    acceptance = load_procedure("acceptance")
    rule = {"decision_rule": "guarded-acceptance", "guard_r": 0.5}
    p = _with_lab_rule(acceptance, [], rule)
    assert (p["decision_rule"], p["guard_r"]) == ("guarded-acceptance", 0.5)
    assert p.static.decision_rule == "guarded-acceptance"
    assert _with_lab_rule(acceptance, ["decision_rule=simple"], rule)["decision_rule"] == "simple"
    noise = load_procedure("noise")  # declares no rule parameters: the lab's rule is not forced on it
    assert "decision_rule" not in _with_lab_rule(noise, [], rule)


def test_a_served_station_s_client_file_names_the_same_lab(tmp_path):
    """``bench sim serve`` writes the client station elsewhere (reports/): its lab path is made absolute."""
    from bench.sim.serve import ServedStation

    served = ServedStation(load_station(ROOT / "fixtures" / "stations" / "sim-kpa5.toml"))
    try:
        served.write_client_station(tmp_path / "client.toml")
    finally:
        served.close()
    client = load_station(tmp_path / "client.toml")
    assert client.lab == SIM_LAB.resolve() and lab_of(client.source, client.lab).name == "Bench Simulation Laboratory"
