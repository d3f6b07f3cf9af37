"""Population files, the seed copied into a station file, the units' truth and the Wilson intervals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bench.cli.main import main
from bench.checked_toml import ConfigError
from bench.physics.earth import DEG_PER_HOUR, EARTH_RATE, Site
from bench.sensors.error_model import TriadErrors
from bench.sim.unit.definition import UnitDefinition, load_unit
from bench.station import DEFAULT_STATION, REPO_ROOT, load_station
from bench.study.population import load_population
from bench.study.runner import TRUTHS, StudySpec, _truth, station_with_seed
from bench.study.statistics import rate
from bench.study.truth import truth

POPULATION = REPO_ROOT / "fixtures" / "populations" / "sim-paper.toml"


def test_members_are_drawn_reproducibly_and_differ(tmp_path):
    population = load_population(POPULATION)
    first = population.write_member(3, tmp_path / "a.toml")
    population.write_member(3, tmp_path / "b.toml")
    other = population.write_member(4, tmp_path / "c.toml")
    assert (tmp_path / "a.toml").read_text().splitlines()[1:] == (tmp_path / "b.toml").read_text().splitlines()[1:]
    assert first.serial == "SIM-POP-0003" and other.serial == "SIM-POP-0004"
    assert not np.allclose(first.gyro.bias, other.gyro.bias)
    nominal = load_unit(REPO_ROOT / "fixtures" / "units" / "sim-paper.toml")
    assert np.array_equal(first.gyro.white_noise, nominal.gyro.white_noise)  # undrawn keys keep the nominal value
    biases = np.array([population.member(k)["gyro"]["bias_dph"] for k in range(400)])
    assert biases.std() == pytest.approx(0.03, rel=0.1)  # the file's sigma


@pytest.mark.parametrize("text, key", [
    ('[population]\nunit = "fixtures/units/sim-paper.toml"\n[draw.gyro.bias_dph]\ndistribution = "lognormal"\n',
     "draw.gyro.bias_dph.distribution"),
    ('[population]\nunit = "fixtures/units/sim-paper.toml"\n[draw.gyro.bias_dph]\ndistribution = "normal"\n'
     'sigma = [1.0, 2.0]\n', "draw.gyro.bias_dph.sigma"),
    ('[population]\nunit = "fixtures/units/sim-paper.toml"\n[draw.unit.serial]\ndistribution = "normal"\n', "draw.unit"),
    ('[population]\nunit = "nowhere.toml"\n[draw.gyro.bias_dph]\ndistribution = "normal"\nsigma = 1.0\n',
     "population.unit"),
    ('[population]\nunit = "fixtures/units/sim-paper.toml"\n[draw.gyro.bias_dph]\ndistribution = "normal"\n'
     'sigma = 1.0\nspread = 2.0\n', "draw.gyro.bias_dph.spread"),
])
def test_a_bad_population_file_names_the_key(tmp_path, text, key):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ConfigError) as error:
        load_population(path)
    assert error.value.key == key and str(path) in str(error.value)


def test_the_cli_refuses_a_bad_population_before_any_worker(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text('[population]\nunit = "fixtures/units/sim-paper.toml"\n')
    assert main(["study", "acceptance", "--population", str(path), "--seeds", "2", "--out", str(tmp_path / "s")]) == 2
    assert "draw" in capsys.readouterr().err


PAPER = REPO_ROOT / "fixtures" / "units" / "sim-paper.toml"


def test_the_station_copy_carries_the_seed(tmp_path):
    copy = station_with_seed(DEFAULT_STATION, 17, tmp_path / "station.toml")
    station, original = load_station(copy), load_station(DEFAULT_STATION)
    assert station.simulation.seed == 17 and original.simulation.seed != 17
    assert station.simulation.unit == original.simulation.unit and station.site == original.site


def test_truth_follows_the_error_equations():
    """An east gyro drift alone: heading error -eps_E / (U cos phi) at heading 0; sigma from the repeatability."""
    site = Site(math.radians(51.53), 9.8118)
    unit = UnitDefinition(serial="T", gyro=TriadErrors(bias=np.array([0.0, 0.02, 0.0]) * DEG_PER_HOUR,
                                                       bias_repeatability=np.array([0.0, 0.004, 0.0]) * DEG_PER_HOUR))
    t = truth(unit, site, [(0.0, 0.0, 0.0)], "realign", (0.0, 0.0, 0.0), 0.34, 0.054)
    horizontal = EARTH_RATE * math.cos(site.latitude)
    assert t.static_max_abs_heading_error_deg == pytest.approx(math.degrees(0.02 * DEG_PER_HOUR / horizontal), rel=1e-6)
    assert t.run_to_run_sigma_heading_deg == pytest.approx(math.degrees(0.004 * DEG_PER_HOUR / horizontal), rel=1e-6)
    assert t.good
    assert not truth(unit, site, [(0.0, 0.0, 0.0)], "realign", (0.0, 0.0, 0.0), 0.05, 0.054).good
    # noise-free: the power-ons measured on the model add nothing to the turn-on part
    measured = truth(unit, site, [(0.0, 0.0, 0.0)], "realign", (0.0, 0.0, 0.0), 0.34, 0.054, noise_runs=3)
    assert measured.run_to_run_sigma_heading_deg == pytest.approx(t.run_to_run_sigma_heading_deg, rel=1e-9)


def test_the_noise_part_of_the_truth_is_measured_on_the_model():
    site = Site(math.radians(51.53), 9.8118)
    noisy = UnitDefinition(serial="N", gyro=TriadErrors(white_noise=np.full(3, 0.0016) * math.radians(1.0) / 60.0))
    t = truth(noisy, site, [(0.0, 0.0, 0.0)], "realign", (0.0, 0.0, 0.0), 0.34, 0.054, noise_runs=4, seed=2)
    assert t.run_to_run_sigma_heading_deg > 0.005  # ARW of sim-paper alone: a few hundredths of a degree
    again = truth(noisy, site, [(0.0, 0.0, 0.0)], "realign", (0.0, 0.0, 0.0), 0.34, 0.054, noise_runs=4, seed=2)
    assert again == t  # reproducible: the truth does not depend on where it is computed


def test_wilson_intervals():
    r = rate(0, 10)  # the textbook case: Wilson's upper bound for 0 of 10 at 95 % is 0.2775
    assert (r.low, round(r.high, 4)) == (0.0, 0.2775)
    r = rate(20, 40)
    assert r.value == 0.5 and r.low == pytest.approx(0.3520, abs=1e-4) and r.high == pytest.approx(0.6480, abs=1e-4)


def test_every_seed_of_one_unit_has_the_units_truth_computed_once_with_its_uncertainty(tmp_path):
    """The noise runs draw from the unit's own seed (its serial), not the campaign's, and the static truth is a
    noise-free campaign of the unit: two station seeds, one truth; the second from the study folder's truths/."""
    short = ["static.passes=2", "static.outer_step_deg=90", "static.middle_max_deg=0", "static.inner_step_deg=360",
             "static.mode=realign", "static.dwell_s=30", "run_to_run.average_s=10", "run_to_run.settle_s=1"]
    spec = StudySpec("acceptance", str(DEFAULT_STATION), 2, short, sim_unit=str(PAPER), noise_runs=3)
    unit = load_unit(PAPER)
    first = _truth(spec, station_with_seed(DEFAULT_STATION, 3, tmp_path / "a.toml"), PAPER, unit, tmp_path)
    assert (tmp_path / TRUTHS / f"{unit.serial}.json").exists()
    again = _truth(spec, station_with_seed(DEFAULT_STATION, 11, tmp_path / "b.toml"), PAPER, unit, tmp_path)
    assert again == first
    low, high = first["run_to_run_sigma_interval_deg"]
    assert low < first["run_to_run_sigma_heading_deg"] < high and first["run_to_run_sigma_u_deg"] > 0
    assert first["certain"] == (not low <= 0.054 < high)
    # realign mode: the noise-free campaign meets the paper's equations (which hold there) to a few millidegrees
    assert first["static_max_abs_heading_error_deg"] == pytest.approx(first["static_model_deg"], abs=0.005)
    # computed anew elsewhere from another seed: the same σ (the noise runs are the unit's)
    fresh = _truth(spec, station_with_seed(DEFAULT_STATION, 11, tmp_path / "b.toml"), PAPER, unit, tmp_path / "x")
    assert fresh["run_to_run_sigma_heading_deg"] == first["run_to_run_sigma_heading_deg"]
