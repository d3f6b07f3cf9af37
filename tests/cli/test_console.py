"""The console beside the report (issue 30): a header naming station, unit and operator; each verdict with its
decision rule and specific risk; a time-left figure that only falls; the README's step count the progress's."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

from bench.campaign.runner import load_procedure
from bench.cli.console import TimeLeft, decision_text
from bench.cli.main import main
from bench.engine.events import Progress

ROOT = Path(__file__).parents[2]


def test_the_time_left_shown_only_falls_while_the_estimate_jumps_about():
    now = [0.0]
    left = TimeLeft(clock=lambda: now[0])
    shown = []
    for t, estimate in ((0, 100.0), (5, 120.0), (10, 95.0), (20, 30.0), (21, 45.0), (40, 20.0), (80, 5.0)):
        now[0] = t
        shown.append(left(Progress(1, 10, estimate * 60, estimate)))
    walls = [s[1] for s in shown]
    assert walls == sorted(walls, reverse=True)
    assert walls == [100.0, 95.0, 90.0, 30.0, 29.0, 10.0, 0.0]  # counted down, or the estimate where lower
    assert [s[0] for s in shown] == [6000.0, 6000.0, 5700.0, 1800.0, 1800.0, 1200.0, 300.0]
    assert left(Progress(1, 10, None, None)) is None


def test_a_verdict_states_its_rule_and_its_specific_risk():
    m = {"verdict": "FAIL", "value": 0.35, "high": 0.34, "rule": "simple acceptance (ILAC-G8:2019, guard band w = 0):"
         " PASS when the result is within its limits", "risk": 0.38, "interval": [0.31, 0.39]}
    assert decision_text(m) == ("rule: simple acceptance; specific false-reject risk 38 %; the limit lies inside the "
                                "result's 95 % interval [0.31, 0.39]")
    assert decision_text({**m, "verdict": "PASS", "risk": 0.0004, "interval": None}) == \
        "rule: simple acceptance; specific false-accept risk < 0.1 %"
    assert decision_text({"verdict": "PASS", "rule": "", "risk": None}) == "specific risk not stated (no uncertainty)"
    assert "statement: conditional fail" in decision_text({**m, "statement": "conditional fail"})


def test_the_readme_states_the_steps_the_progress_counts():
    module = load_procedure("acceptance")
    steps = len(module.plan(module.PARAMETERS.resolve({})))
    stated = re.search(r"default simulated station \((\d+) steps", (ROOT / "README.md").read_text()).group(1)
    assert int(stated) == steps


def test_a_campaign_begins_with_its_header_and_each_verdict_has_its_rule_and_risk(tmp_path, monkeypatch):
    monkeypatch.setenv("BENCH_SIM_NVM", str(tmp_path / "nvm"))
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["run", "run_to_run", "--param", "runs=2", "--param", "average_s=10", "--operator", "A. Operator",
                     "--out", str(tmp_path / "r"), "--history", str(tmp_path / "h.sqlite")])
    assert code in (0, 1), err.getvalue()
    first = err.getvalue().splitlines()[0]
    assert first.startswith("bench run run_to_run: station sim (") and "sim.toml)" in first
    assert "unit SIM-PAPER-0001 (SG-SIM, firmware sim-1.0)" in first and first.endswith("operator A. Operator")
    lines = out.getvalue().splitlines()
    verdicts = [i for i, line in enumerate(lines) if line.startswith(("  PASS", "  FAIL"))]
    assert verdicts and all(lines[i + 1].startswith("        rule: simple acceptance; statement: ")
                            and "; specific false-" in lines[i + 1] for i in verdicts)


def test_scipy_s_gimbal_lock_warning_stays_off_the_terminal_and_other_warnings_do_not():
    import warnings

    from scipy.spatial.transform import Rotation

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with contextlib.redirect_stdout(io.StringIO()):
            assert main(["procedures", "noise"]) == 0
        Rotation.from_euler("ZYX", [10.0, 90.0, 0.0], degrees=True).as_euler("ZYX")  # the calibration's pitch 90°
        warnings.warn("something else", UserWarning)
    assert [str(w.message) for w in caught] == ["something else"]
