"""A second study in the folder of one with other options is refused in the command line's words (issue 30)."""

from __future__ import annotations

from pathlib import Path

import pytest

from bench.checked_toml import ConfigError
from bench.study.runner import StudySpec, prepare

ROOT = Path(__file__).resolve().parents[2]


def test_a_study_with_other_parameters_is_refused_naming_the_options_as_given(tmp_path):
    station, unit = str(ROOT / "fixtures/stations/sim.toml"), str(ROOT / "fixtures/units/sim-paper.toml")
    first = StudySpec("run_to_run", station, 3, ["runs=2"], sim_unit=unit, noise_runs=0)
    assert prepare(first, tmp_path) == [0, 1, 2]
    assert prepare(StudySpec("run_to_run", station, 5, ["runs=2"], sim_unit=unit, noise_runs=0), tmp_path) == \
        [0, 1, 2, 3, 4]  # more seeds: the same study, resumed
    other = StudySpec("run_to_run", station, 3, ["runs=3", "average_s=10"], sim_unit=unit, noise_runs=0)
    with pytest.raises(ConfigError) as caught:
        prepare(other, tmp_path)
    text = str(caught.value)
    assert "it was started with --param runs=2, this command asks for --param runs=3 average_s=10" in text
    assert "give --out DIR for a new study" in text and "[" not in text and "(" in text


def test_the_progress_of_a_resumed_study_says_what_was_already_done():
    import io

    from bench.cli.study import StudyProgress

    stream = io.StringIO()
    progress = StudyProgress(stream)
    for done in (3, 4):
        progress(done, 4)
    lines = stream.getvalue().splitlines()
    assert lines[0] == "resuming: 3 of 4 campaigns already finished in this study folder"
    assert [line.split("]")[1].split()[0] for line in lines[1:]] == ["3/4", "4/4"]
