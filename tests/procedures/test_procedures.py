"""Procedure logic in-process on a scripted station: plans, keyed steps, measurements, verdicts, resume."""

from __future__ import annotations

import math
import threading
from pathlib import Path

import numpy as np
import pytest

from bench.checked_toml import ConfigError
from bench.engine.engine import MemoryStore
from bench.engine.events import Measurement, Progress, State, StepStarted
from bench.engine.procedure import load_procedure
from bench.records.summary import key_figures
from fake_session import FakeSession, run_procedure

SWEEP = {"headings": "4", "dwell_s": "0"}


def measurements(run) -> dict[str, Measurement]:  # noqa: ANN001
    return {m.name: m for m in run.engine.context.measurements}


def test_heading_sweep_judges_every_heading_and_the_worst_one_fails_the_campaign():
    run = run_procedure("heading_sweep", SWEEP, errors=lambda angles, n: (0.1 + angles[0] / 1000.0, 0.0, 0.0))
    taken = measurements(run)
    assert [round(m.value, 6) for m in taken.values()] == [0.1, 0.19, 0.28, 0.37]
    assert [m.verdict for m in taken.values()] == ["PASS", "PASS", "PASS", "FAIL"]
    assert all((m.low, m.high) == (-0.34, 0.34) for m in taken.values())
    assert taken["heading error at outer 90 deg"].step == "heading at outer 90 deg"
    assert run.results["verdict"] == "FAIL" and run.results["heading_sweep"]["verdict"] == "FAIL"
    assert run.results["heading_sweep"]["failures"] == ["heading error at outer 270 deg 0.37 deg exceeds 0.34 deg"]
    assert key_figures(run.results) == {"worst_heading_error_deg": pytest.approx(0.37)}
    assert run.session.moves == [(0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (90.0, 0.0, 0.0), (180.0, 0.0, 0.0),
                                 (270.0, 0.0, 0.0)]


def test_a_negative_error_beyond_the_limit_fails_too():
    run = run_procedure("heading_sweep", SWEEP, errors=lambda angles, n: (-0.5 if angles[0] == 180.0 else 0.0, 0, 0))
    assert [m.verdict for m in measurements(run).values()] == ["PASS", "PASS", "FAIL", "PASS"]
    assert run.results["verdict"] == "FAIL"


def test_progress_is_exact_from_the_start_and_reaches_its_total():
    run = run_procedure("heading_sweep", SWEEP)
    progress = [e for e in run.events if isinstance(e, Progress)]
    assert {e.total for e in progress} == {5}
    assert [e.done for e in progress] == [0, 1, 2, 3, 4, 5]
    assert progress[-1].phase == "heading at outer 270 deg" and run.results["verdict"] == "PASS"


def test_a_resumed_sweep_takes_only_the_missing_headings_and_its_progress_still_reaches_the_total():
    store = MemoryStore()

    def stop_after_two(engine) -> None:  # noqa: ANN001 - a safe stop once two headings are recorded
        engine.bus.subscribe(lambda e: engine.stop() if isinstance(e, Progress) and e.done == 3 else None)

    first = run_procedure("heading_sweep", SWEEP, store=store, on_start=stop_after_two)
    assert first.state is State.FAILED and list(store.finished) == ["heading at outer 0 deg", "heading at outer 90 deg"]
    again = run_procedure("heading_sweep", SWEEP, store=store)
    assert again.state is State.FINISHED
    assert [e.name for e in again.events if isinstance(e, StepStarted)] == [
        "align at the start", "heading at outer 180 deg", "heading at outer 270 deg"]
    progress = [e for e in again.events if isinstance(e, Progress)]
    assert progress[0].done == 2 and progress[-1].done == progress[-1].total == 5
    assert len(again.results["measurements"]) == 4   # the earlier attempt's two, read back, and two new
    assert [m["step"] for m in again.results["measurements"]] == [
        "heading at outer 0 deg", "heading at outer 90 deg", "heading at outer 180 deg", "heading at outer 270 deg"]


def test_pause_holds_between_steps_and_resume_finishes():
    gate = threading.Event()
    paused = threading.Event()

    def pause_in_first_heading(engine) -> None:  # noqa: ANN001
        def on(event) -> None:  # noqa: ANN001
            if isinstance(event, StepStarted) and event.name == "heading at outer 0 deg" and not gate.is_set():
                gate.set()
                engine.pause()
            if getattr(event, "state", None) is State.PAUSED:
                paused.set()
                threading.Timer(0.05, engine.resume).start()
        engine.bus.subscribe(on)

    run = run_procedure("heading_sweep", SWEEP, on_start=pause_in_first_heading)
    assert paused.is_set() and run.state is State.FINISHED and len(run.results["measurements"]) == 4


def test_run_to_run_sigma_and_spread_from_the_scripted_headings():
    offsets = [0.0, 0.05, -0.04, 0.02, 0.01]
    run = run_procedure("run_to_run", {"runs": "5", "average_s": "10"},
                        errors=lambda angles, n: (offsets[n - 1], 0.0, 0.0))
    section = run.results["run_to_run"]
    assert section["sigma_heading_deg"] == pytest.approx(np.std(offsets, ddof=1))
    assert section["spread_heading_deg"] == pytest.approx(0.09)
    assert section["n_runs"] == 5 and section["headings_deg"] == pytest.approx([o % 360.0 for o in offsets])
    taken = measurements(run)
    assert (taken["run-to-run sigma of heading"].high, taken["run-to-run spread of heading"].high) == (0.054, 0.3)
    assert section["verdict"] == run.results["verdict"] == "PASS"   # sigma 0.034 and spread 0.09 within


def test_run_to_run_passes_within_its_limits_and_fails_beyond():
    small = run_procedure("run_to_run", {"runs": "3"}, errors=lambda angles, n: ([0.0, 0.01, -0.01][n - 1], 0, 0))
    large = run_procedure("run_to_run", {"runs": "3"}, errors=lambda angles, n: ([0.0, 0.1, -0.1][n - 1], 0, 0))
    assert small.results["verdict"] == "PASS" and large.results["verdict"] == "FAIL"
    assert small.results["run_to_run"]["verdict"] == "PASS"


def test_the_static_characteristic_takes_its_worst_position_and_its_plan_is_exact():
    given = {"passes": "2", "outer_step_deg": "120", "middle_step_deg": "60", "inner_step_deg": "120", "dwell_s": "0"}
    run = run_procedure("static_characteristic", given, errors=lambda angles, n: (0.001 * angles[0], 0.0, 0.0))
    section = run.results["static_characteristic"]
    assert len(section["positions"]) == 7 and section["passes"] == 2
    assert section["max_abs_heading_error_deg"] == pytest.approx(0.24)
    assert run.results["verdict"] == "PASS"
    assert [e.total for e in run.events if isinstance(e, Progress)][-1] == 1 + 2 * 7 + 1


def test_acceptance_namespaces_its_parts_parameters_and_runs_both():
    acceptance = load_procedure("acceptance")
    p = acceptance.PARAMETERS.resolve({"static.average_s": "30", "run_to_run.average_s": "90"})
    assert (p.static.average_s, p.run_to_run.average_s) == (30.0, 90.0)
    assert p["static.settle_s"] == 5.0 and "average_s" not in p
    with pytest.raises(ConfigError, match="average_s"):
        acceptance.PARAMETERS.resolve({"average_s": "30"})
    given = {"static.passes": "1", "static.outer_step_deg": "180", "static.middle_step_deg": "90",
             "static.middle_max_deg": "0", "static.inner_step_deg": "180", "static.dwell_s": "0",
             "run_to_run.runs": "3"}
    run = run_procedure(acceptance, given, errors=lambda angles, n: (0.01 * n, 0.0, 0.0))
    assert {"static_characteristic", "run_to_run", "error_inversion"} <= set(run.results)
    assert {m.section for m in run.engine.context.measurements} == {"static_characteristic", "run_to_run"}
    assert run.results["verdict"] == "PASS"


def test_calibration_refuses_a_rate_whose_revolutions_are_not_whole_raw_periods_before_anything_runs():
    calibration = load_procedure("calibration")
    with pytest.raises(ConfigError, match="rate_deg_s"):
        calibration.PARAMETERS.resolve({"rate_deg_s": "7", "revolutions": "1", "raw_rate_hz": "10"})
    assert "estimate" in calibration.plan(calibration.PARAMETERS.resolve({}))


@pytest.mark.parametrize("procedure, name", [("heading_sweep", "average_s"), ("run_to_run", "average_s"),
                                             ("noise", "duration_s"), ("calibration", "static_s")])
def test_a_number_must_be_finite(procedure, name):
    with pytest.raises(ConfigError, match=name):
        load_procedure(procedure).PARAMETERS.resolve({name: "inf"})


def test_a_procedure_that_only_measures_gets_its_verdict_from_its_measurements(tmp_path):
    script = tmp_path / "only_measures.py"
    script.write_text(
        "from bench.parameters import Parameters\n"
        "PARAMETERS = Parameters()\n"
        "def plan(p):\n    return ['look']\n"
        "def run(session, p):\n"
        "    session.step('look', lambda: session.ctx.measure('gap', 0.2, 'mm', high=0.5) and None)\n")
    run = run_procedure(str(script))
    assert run.results["verdict"] == "PASS" and run.results["measurements"][0]["verdict"] == "PASS"


def test_a_step_outside_the_plan_fails_the_run_naming_it(tmp_path):
    script = tmp_path / "unplanned.py"
    script.write_text(
        "from bench.parameters import Parameters\n"
        "PARAMETERS = Parameters()\n"
        "def plan(p):\n    return ['a']\n"
        "def run(session, p):\n    session.step('b', lambda: None)\n")
    run = run_procedure(str(script))
    assert run.state is State.FAILED and "step 'b' is not in the procedure's plan" in run.engine.detail


def test_the_fake_table_reports_the_commanded_attitude():
    session = FakeSession(None, None)
    assert session.move_to(30.0, 10.0, -5.0).reference["heading_deg"] == 30.0
    assert math.isclose(session.average(1.0).heading_deg, 30.0)


def test_the_shortest_procedure_in_the_docs_runs_and_judges(tmp_path):
    text = (Path(__file__).parents[2] / "docs" / "procedures.md").read_text()
    script = tmp_path / "shortest.py"
    script.write_text(text.split("```python\n", 1)[1].split("```", 1)[0])
    run = run_procedure(str(script), {"outer_deg": "90"}, errors=lambda angles, n: (0.5, 0.0, 0.0))
    assert run.state is State.FINISHED and run.results["verdict"] == "FAIL"
    assert key_figures(run.results) == {"heading_error_deg": pytest.approx(0.5)}
