"""Approving a report: who, in what role, when, and the SHA-256 of the revision approved, then a signed revision.

An approval is one appended line of the record's ``approvals.jsonl``; the signed revision
(``report-r2.html`` / ``.pdf``, then r3 …) is rendered from the record like the first and names the
revision it replaces with that revision's digests. No revision is ever written over: an approval
of the latest revision makes the next one. A record without its operator or its lab is not approved: what
the report's "Before this report is signed" box asks for is there in every signed revision.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import json
import os
from pathlib import Path
from typing import Any

from bench.checked_toml import ConfigError
from bench.records.record import APPROVALS, SNAPSHOT, read_json, report_revision
from bench.reports.record import utc_text


def revisions(record_dir: Path) -> int:
    """The number of the latest revision of the report in ``record_dir`` (0: none rendered)."""
    number = 0
    while all((record_dir / name).is_file() for name in report_revision(number + 1)):
        number += 1
    return number


def approvals(record_dir: Path) -> list[dict[str, Any]]:
    path = record_dir / APPROVALS
    if not path.is_file():
        return []
    rows = []
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            raise ConfigError(path, f"line {n}", "one JSON object per approval", line[:60]) from None
    return rows


def approve(record_dir: Path, by: str, role: str, at: dt.datetime | None = None) -> tuple[Path, Path]:
    """Record the approval of the report's latest revision by ``by`` (``role``) and render the signed revision."""
    from bench.reports.render import render_report  # WeasyPrint only when a revision is rendered

    record_dir = Path(record_dir).resolve()
    for name, value in (("--by", by), ("--role", role)):
        if not value.strip():
            raise ConfigError("command line", name, "a name", value)
    snapshot = read_json(record_dir / SNAPSHOT)
    if not str(snapshot.get("operator") or "").strip():
        raise ConfigError(record_dir / SNAPSHOT, "operator", "the operator recorded at the start (bench run --operator "
                          "NAME, or the GUI's operator field): a report that does not say who measured is not signed")
    if not snapshot.get("lab"):
        raise ConfigError(record_dir / SNAPSHOT, "lab", "the lab file its station named at the start ([station] lab, "
                          "fixtures/labs/README.md): a report that does not say which laboratory measured is not "
                          "signed")
    latest = revisions(record_dir)
    if latest == 0:
        raise ConfigError(record_dir, "report.pdf", "a rendered report to approve (bench report DIR first)")
    html, pdf = (record_dir / name for name in report_revision(latest))
    entry = {"revision_approved": latest, "html_sha256": _sha256(html), "pdf_sha256": _sha256(pdf),
             "by": by.strip(), "role": role.strip(), "at": utc_text(at or dt.datetime.now(dt.UTC)),
             "revision_rendered": latest + 1}
    revision = {"number": latest + 1, "replaces": latest, "replaces_files": [html.name, pdf.name],
                "replaces_html_sha256": entry["html_sha256"], "replaces_pdf_sha256": entry["pdf_sha256"],
                "approvals": [*approvals(record_dir), entry]}
    written = render_report(record_dir, revision)  # first: an approval is recorded only with its revision
    with (record_dir / APPROVALS).open("a", encoding="utf-8") as handle:
        handle.write(json.dumps(entry, ensure_ascii=False) + "\n")
        handle.flush()
        os.fsync(handle.fileno())
    return written


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()
