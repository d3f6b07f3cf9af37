"""Acceptance reports rendered from a campaign record directory alone (HTML and PDF, fully offline)."""

from bench.reports.render import render_report

__all__ = ["render_report"]
