"""The report's laboratory, accreditation, certificate and operator from the record's snapshot; what is missing
for a signature flagged; parameters with their units and descriptions; no last page holding only the closing line."""

from __future__ import annotations

import subprocess
from pathlib import Path

from bench.lab import load_lab
from bench.reports import render_report
from test_report import SNAPSHOT, _record, _results

ROOT = Path(__file__).resolve().parents[2]
LAB = load_lab(ROOT / "fixtures" / "labs" / "sim-lab.toml").to_dict()


def test_the_lab_s_identity_and_the_operator_are_stated_and_nothing_is_flagged(tmp_path: Path) -> None:
    record = _record(tmp_path, _results(), {**SNAPSHOT, "lab": LAB, "operator": "O. Perator"})
    html = render_report(record)[0].read_text(encoding="utf-8")
    for text in ("Bench Simulation Laboratory, 1 Test Street", "none (simulation), No. SIM-0000",
                 "<th>Operator</th><td>O. Perator</td>", "SIM-TT-0001, due 2027-12-31"):
        assert text in html, text
    assert "Before this report is signed" not in html
    assert "<th>Laboratory</th><td>lab-table-1" not in html  # the station's name is not the lab's


def test_a_record_without_lab_or_operator_says_not_recorded_and_flags_both(tmp_path: Path) -> None:
    html = render_report(_record(tmp_path, _results()))[0].read_text(encoding="utf-8")
    assert "<th>Laboratory</th><td>not recorded</td>" in html and "<th>Operator</th><td>not recorded</td>" in html
    assert "Before this report is signed" in html
    assert "no lab file was named by the station" in html and "the operator was not recorded" in html


def test_an_expired_certificate_is_warned_of_in_the_report(tmp_path: Path) -> None:
    lab = {**LAB, "certificate": {**LAB["certificate"], "due": "2026-11-30"}}  # the campaign: 2026-12-13
    html = render_report(_record(tmp_path, _results(), {**SNAPSHOT, "lab": lab, "operator": "O"}))[0].read_text()
    assert "SIM-TT-0001 expired on 2026-11-30 (13 days before 2026-12-13)" in html


def test_parameters_are_listed_with_unit_and_description(tmp_path: Path) -> None:
    snapshot = {**SNAPSHOT, "parameters": {"static.dwell_s": 60.0, "run_to_run.runs": 26, "gone": 1}}
    html = render_report(_record(tmp_path, _results(), snapshot))[0].read_text(encoding="utf-8")
    assert "<th>Unit</th><th>Description</th>" in html
    assert '<td class="mono">static.dwell_s</td><td class="num">60.0</td><td class="q">s</td>' in html
    assert ('<td class="mono">gone</td><td class="num">1</td><td class="q"></td>'
            "<td>not declared by the procedure now</td>") in html


def test_the_last_page_holds_more_than_the_closing_line(tmp_path: Path) -> None:
    for name, results in (("both", _results()), ("runs", _results(static=False))):
        pdf = render_report(_record(tmp_path / name, results))[1]
        info = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True, check=True).stdout
        pages = int(next(line.split()[1] for line in info.splitlines() if line.startswith("Pages:")))
        last = subprocess.run(["pdftotext", "-f", str(pages), "-l", str(pages), str(pdf), "-"], capture_output=True,
                              text=True, check=True).stdout
        assert "End of report" in last and "Authorisation" in last, last


def test_every_procedure_parameter_has_a_description_for_the_report() -> None:
    from bench.engine.procedure import PROCEDURES, load_procedure

    missing = [f"{path.stem}: {name}" for path in sorted(PROCEDURES.glob("*.py")) if not path.name.startswith("_")
               for name, p in load_procedure(path.stem).PARAMETERS.declared.items() if not p.doc.strip()]
    assert missing == []
