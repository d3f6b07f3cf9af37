"""The operator's journal: every confirmation asked in the window (a move, a homing, a campaign's start)
with its answer and time, one JSON line each, beside the history database (``reports/operator.jsonl``).

A campaign's own confirmation also goes into its record (an ``operator confirmed: …`` LogLine in
``events.jsonl``); moves between campaigns have no record, so this file is where they are kept.
"""

from __future__ import annotations

import datetime as dt
import getpass
import json
from pathlib import Path

JOURNAL = "operator.jsonl"


class OperatorJournal:
    def __init__(self, path: Path) -> None:
        self.path = path

    def add(self, question: str, answer: bool) -> None:
        try:
            user = getpass.getuser()
        except (KeyError, OSError):  # no login name in this environment
            user = "?"
        entry = {"time": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"), "user": user,
                 "question": question, "answer": "yes" if answer else "no"}
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self.path.open("a", encoding="utf-8") as handle:
            handle.write(json.dumps(entry) + "\n")

    def entries(self) -> list[dict]:
        if not self.path.exists():
            return []
        return [json.loads(line) for line in self.path.read_text(encoding="utf-8").splitlines() if line.strip()]
