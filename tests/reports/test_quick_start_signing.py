"""The quick start's record can be signed (issue 30): the embedded default station names a (fictitious,
simulated) lab file, `make demo` records an operator, and `bench approve` renders the signed revision."""

from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path

from bench.cli.main import main

ROOT = Path(__file__).resolve().parents[2]


def bench(*argv: object) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main([str(a) for a in argv])
    return code, out.getvalue(), err.getvalue()


def test_make_demo_records_an_operator():
    demo = re.search(r"^demo:.*\n\t(.*)$", (ROOT / "Makefile").read_text(), re.M).group(1)
    assert "bench run acceptance --operator " in demo


def test_the_quick_start_record_is_approved_and_rendered_as_a_signed_revision(tmp_path, monkeypatch):
    monkeypatch.setenv("BENCH_SIM_NVM", str(tmp_path / "nvm"))
    record = tmp_path / "record"
    code, out, err = bench("run", "run_to_run", "--operator", "Demo Operator (make demo)", "--out", record,
                           "--history", tmp_path / "history.sqlite", "--param", "runs=2", "--param", "average_s=10")
    assert code in (0, 1), err
    snapshot = json.loads((record / "snapshot.json").read_text())
    assert snapshot["lab"]["name"] == "Bench Simulation Laboratory" and "Nowhere" in snapshot["lab"]["address"]
    first = (record / "report.html").read_text(encoding="utf-8")
    assert "Before this report is signed" not in first and "<th>Operator</th><td>Demo Operator (make demo)" in first

    code, out, err = bench("approve", record, "--by", "Q. Manager", "--role", "quality manager")
    assert code == 0, err
    assert out.split() == [str(record / "report-r2.html"), str(record / "report-r2.pdf")]
    signed = (record / "report-r2.html").read_text(encoding="utf-8")
    assert "Q. Manager" in signed and "replaces revision 1" in signed
    assert "Before this report is signed" not in signed
    assert (record / "report-r2.pdf").read_bytes().startswith(b"%PDF")
