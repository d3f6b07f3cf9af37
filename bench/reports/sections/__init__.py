"""Report sections beyond the measurements table: plug-ins, built in (registered in SECTIONS) or brought
by a procedure script (its ``SECTIONS`` list).

A section reads its own key of ``results.json`` strictly (a wrong key is a ConfigError naming
the file and key), may draw figures, and may add rows to the conformity statement. Its HTML is
``templates/sections/<key>.html.j2`` (or, for a procedure's own section, the Jinja text in
``html``), rendered with ``section`` (the loaded data) and ``figures`` (name -> inline SVG) in the
context, after the acceptance sections and before the measurements and the conformity statement.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from bench.config import Table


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
"""Filled by the section modules imported below, in the order the report shows them."""


def register(section: Section) -> Section:
    SECTIONS.append(section)
    return section


from bench.reports.sections import error_inversion  # noqa: E402,F401
from bench.reports.sections import calibration  # noqa: E402,F401
from bench.reports.sections import noise  # noqa: E402,F401
