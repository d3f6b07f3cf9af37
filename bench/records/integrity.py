"""What a record must be before a resume goes on in it or a report is rendered from it.

A resume goes on only in an unfinished, unapproved record whose results and snapshot are as the campaign wrote
them (checked against ``manifest.json`` before any frame or power-on: a refused record is left byte-identical);
a lost or changed log beside them is a warning, kept in the manifest. A report is rendered only from a finished
record that matches its manifest; an unfinished one is named as such, with the command that resumes it.
"""

from __future__ import annotations

from pathlib import Path

from bench.records.lock import RecordLock
from bench.records.manifest import Manifest
from bench.records.record import APPROVALS, RESULTS, SNAPSHOT, SUMMARY, Record, RecordError, read_json

ESSENTIAL = (RESULTS, SNAPSHOT)
"""A resume builds on these: one changed by hand is refused, not warned."""


def check_resumable(record: Record) -> None:
    """Refuse a finished, approved or hand-changed record; a changed log beside the results becomes a warning
    (in :attr:`Record.problems`) that the manifest keeps."""
    directory = record.directory
    RecordLock.refuse_if_held(directory)
    if (directory / APPROVALS).exists():
        raise RecordError(directory, "", f"an unfinished campaign to resume (this one is finished and approved: "
                                         f"{APPROVALS}; nothing is measured again)")
    if (directory / SUMMARY).exists():
        raise RecordError(directory, "", f"an unfinished campaign to resume (this one is finished: {SUMMARY} is "
                                         f"written; `bench report {directory}` renders its report again)")
    essential = [p for p in record.damage if p.split(":")[0] in ESSENTIAL]
    if essential:
        raise RecordError(directory, "", changed_text(essential))
    if record.damage:
        record.problems += [f"the record was changed since its last step: {p}" for p in record.damage]
        record.manifest.note(record.damage)


def check_reportable(directory: Path) -> list[str]:
    """Refuse an unfinished record, or one that differs from its manifest; returns what earlier checks found
    (a resume that went on after a lost log), for the report's reader."""
    directory = Path(directory)
    if (directory / SNAPSHOT).is_file() and not (directory / SUMMARY).exists():
        snapshot = read_json(directory / SNAPSHOT)
        steps = sum(1 for line in (directory / RESULTS).read_text(errors="replace").splitlines() if line.strip()) \
            if (directory / RESULTS).is_file() else 0
        resume = f"bench run {snapshot.get('procedure')} --resume {directory}"
        raise RecordError(directory, "", f"a finished campaign (this one is unfinished: {steps} step(s) recorded, "
                                         f"no {directory / SUMMARY}; resume it with: {resume})")
    manifest = Manifest.load(directory)
    damage = manifest.verify()
    if damage:
        raise RecordError(directory, "", changed_text(damage))
    return manifest.problems


def changed_text(damage: list[str]) -> str:
    return "the record as its campaign wrote it (manifest.json); " + "; ".join(damage)
