"""A report section plug-in: what a section reads from results.json, draws and adds to the conformity statement.

Light on purpose (no plotting imports): a procedure script declares its own sections with it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from bench.checked_toml import Table


def _no_figures(section: dict[str, Any]) -> dict[str, str]:
    return {}


def _no_rows(section: dict[str, Any]) -> list[dict[str, Any]]:
    return []


@dataclass(frozen=True)
class Section:
    key: str
    """Its key in results.json, and the name of its template."""
    title: str
    load: Callable[[Table], dict[str, Any]]
    figures: Callable[[dict[str, Any]], dict[str, str]] = field(default=_no_figures)
    conformity: Callable[[dict[str, Any]], list[dict[str, Any]]] = field(default=_no_rows)
    """Rows {"specification", "result", "limit", "verdict"} (result and limit as text) for the statement."""
    html: str | None = None
    """The section's Jinja template text (a procedure's own section); None: templates/sections/<key>.html.j2."""

    @property
    def template(self) -> str:
        return f"sections/{self.key}.html.j2"


SECTIONS: list[Section] = []
"""The built-in sections, in the order the report shows them: filled by the modules of
:mod:`bench.reports.sections` as that package imports them."""


def register(section: Section) -> Section:
    SECTIONS.append(section)
    return section
