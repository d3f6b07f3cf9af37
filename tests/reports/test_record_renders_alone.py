"""A record carries what its report takes from the procedure script (its kind, its parameters' units and
descriptions), so it renders as it was run once the script has changed or gone; a record from before it
kept them still renders, from the script as it is today."""

from __future__ import annotations

from pathlib import Path

from bench.campaign.runner import report_needs
from bench.engine.procedure import load_procedure
from bench.reports import render_report
from tests.reports.test_report import MEASUREMENTS, SERIAL, SNAPSHOT, _record


def _results(procedure: str) -> dict:
    return {"procedure": procedure, "unit_serial": SERIAL, "latitude_deg": 51.53, "verdict": "FAIL",
            "measurements": MEASUREMENTS}


def test_a_record_from_before_the_record_kept_its_report_still_renders(tmp_path: Path) -> None:
    snapshot = {**SNAPSHOT, "procedure": "noise", "parameters": {"dwell_s": 600.0}}  # no "report": the old layout
    html, pdf = render_report(_record(tmp_path, _results("noise"), snapshot))
    text = html.read_text(encoding="utf-8")
    assert "Noise characterisation report" in text  # the kind, from today's procedures/noise.py
    assert "heading error at outer 90 deg" in text and pdf.read_bytes().startswith(b"%PDF")


def test_a_record_renders_as_it_was_run_without_its_procedure_script(tmp_path: Path) -> None:
    snapshot = {**SNAPSHOT, "procedure": "retired_sweep", "parameters": {"dwell_s": 60.0},
                "report": {"kind": ["RSW", "Retired sweep"],
                           "parameters": {"dwell_s": {"unit": "s", "doc": "rest at each heading before the reading"}}}}
    html, _ = render_report(_record(tmp_path, _results("retired_sweep"), snapshot))
    text = html.read_text(encoding="utf-8")
    assert "Retired sweep report" in text
    assert "rest at each heading before the reading" in text and "not declared by the procedure now" not in text


def test_a_new_record_keeps_the_kind_and_the_parameters_of_its_script() -> None:
    needs = report_needs(load_procedure("noise"))
    assert needs["kind"] == ["NOI", "Noise characterisation"]
    declared = load_procedure("noise").PARAMETERS.declared
    assert needs["parameters"] == {name: {"unit": p.unit, "doc": p.doc} for name, p in declared.items()}
    assert needs["parameters"]  # the noise procedure declares parameters
