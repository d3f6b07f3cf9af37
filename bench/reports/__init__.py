"""Acceptance reports rendered from a campaign record directory alone (HTML and PDF, fully offline).

``render_report`` is imported on first use: a procedure script declaring its own report section
(:mod:`bench.reports.section`) does not load WeasyPrint and matplotlib with it.
"""

from typing import Any

__all__ = ["render_report"]


def __getattr__(name: str) -> Any:
    if name == "render_report":
        from bench.reports.render import render_report

        return render_report
    raise AttributeError(name)
