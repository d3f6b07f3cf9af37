"""``bench approve``: an approval with the digest of what was approved, a signed revision, nothing overwritten."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import pytest

from bench.checked_toml import ConfigError
from bench.lab import load_lab
from bench.reports import render_report
from bench.reports.approval import approve, revisions
from test_report import SNAPSHOT, _record, _results

LAB = load_lab(Path(__file__).resolve().parents[2] / "fixtures" / "labs" / "sim-lab.toml").to_dict()
SIGNABLE = {**SNAPSHOT, "operator": "O. Perator", "lab": LAB}


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _bench(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bench.cli.main", *args], capture_output=True, text=True,
                          check=False, timeout=180)


def test_approve_renders_revision_2_naming_the_approver_and_revision_1_stays_byte_for_byte(tmp_path: Path) -> None:
    record = _record(tmp_path, _results(static=False), SIGNABLE)
    html1, pdf1 = render_report(record)
    before = {p.name: p.read_bytes() for p in (html1, pdf1)}
    done = _bench("approve", str(record), "--by", "A. Quality", "--role", "quality manager")
    assert done.returncode == 0, done.stderr
    html2, pdf2 = record / "report-r2.html", record / "report-r2.pdf"
    assert done.stdout.split() == [str(html2), str(pdf2)]
    assert {p.name: p.read_bytes() for p in (html1, pdf1)} == before
    text = html2.read_text(encoding="utf-8")
    digest = hashlib.sha256(before["report.pdf"]).hexdigest()
    assert "A. Quality" in text and "quality manager" in text and digest in text
    assert "replaces revision 1" in text and pdf2.read_bytes().startswith(b"%PDF")
    [entry] = [json.loads(line) for line in (record / "approvals.jsonl").read_text().splitlines()]
    assert entry["pdf_sha256"] == digest and entry["html_sha256"] == hashlib.sha256(before["report.html"]).hexdigest()
    assert (entry["by"], entry["role"], entry["revision_approved"], entry["revision_rendered"]) == (
        "A. Quality", "quality manager", 1, 2)
    assert revisions(record) == 2

    # a second approval signs revision 2 into revision 3; neither earlier revision changes
    second = {p.name: p.read_bytes() for p in (html2, pdf2)}
    approve(record, "B. Head", "head of laboratory")
    assert {p.name: p.read_bytes() for p in (html2, pdf2)} == second
    assert {p.name: p.read_bytes() for p in (html1, pdf1)} == before
    third = (record / "report-r3.html").read_text(encoding="utf-8")
    assert _sha(pdf2) in third and "A. Quality" in third and "B. Head" in third
    # revision 1 is not rendered again over an approved report, and the digests list no revision
    with pytest.raises(ConfigError, match="approvals.jsonl"):
        render_report(record)
    assert '<td class="mono">report-r2.pdf</td>' not in third and "approvals.jsonl" not in third


def test_approve_needs_a_report_and_a_name(tmp_path: Path) -> None:
    record = _record(tmp_path, _results(static=False), SIGNABLE)
    done = _bench("approve", str(record), "--by", "A. Quality", "--role", "quality manager")
    assert done.returncode == 2 and "bench report DIR first" in done.stderr
    with pytest.raises(ConfigError, match="--by"):
        approve(record, " ", "quality manager")
    assert not (record / "approvals.jsonl").exists()


def test_a_report_without_its_operator_is_not_approved(tmp_path: Path) -> None:
    record = _record(tmp_path, _results(static=False))
    render_report(record)
    done = _bench("approve", str(record), "--by", "A. Quality", "--role", "quality manager")
    assert done.returncode == 2
    assert "snapshot.json: operator: expected the operator recorded at the start" in done.stderr
    assert not (record / "approvals.jsonl").exists() and not (record / "report-r2.pdf").exists()


def test_a_report_without_its_lab_is_not_approved(tmp_path: Path) -> None:
    record = _record(tmp_path, _results(static=False), {**SNAPSHOT, "operator": "O. Perator"})
    render_report(record)
    with pytest.raises(ConfigError, match="lab: expected the lab file its station named"):
        approve(record, "A. Quality", "quality manager")
    assert not (record / "approvals.jsonl").exists() and not (record / "report-r2.pdf").exists()


def test_the_signed_revision_has_no_before_signing_box(tmp_path: Path) -> None:
    lab = {**LAB, "certificate": {**LAB["certificate"], "due": "2026-12-20"}}  # due within 30 days: flagged in r1
    record = _record(tmp_path, _results(static=False), {**SIGNABLE, "lab": lab})
    first = render_report(record)[0].read_text(encoding="utf-8")
    assert "Before this report is signed" in first
    signed = approve(record, "A. Quality", "quality manager")[0].read_text(encoding="utf-8")
    assert "Before this report is signed" not in signed and "A. Quality" in signed
    assert "SIM-TT-0001 is due on 2026-12-20" in signed  # still stated, beside the certificate
