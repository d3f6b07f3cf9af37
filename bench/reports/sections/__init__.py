"""Report sections beyond the measurements table: plug-ins, built in (registered in SECTIONS) or brought
by a procedure script (its ``SECTIONS`` list).

A section reads its own key of ``results.json`` strictly (a wrong key is a ConfigError naming
the file and key), may draw figures, and may add rows to the conformity statement. Its HTML is
``templates/sections/<key>.html.j2`` (or, for a procedure's own section, the Jinja text in
``html``), rendered with ``section`` (the loaded data) and ``figures`` (name -> inline SVG) in the
context, after the acceptance sections and before the measurements and the conformity statement.
"""

from __future__ import annotations

from bench.reports.section import SECTIONS, Section, register
from bench.reports.sections import error_inversion  # noqa: F401 - registers its section, in this order
from bench.reports.sections import calibration  # noqa: F401
from bench.reports.sections import noise  # noqa: F401
from bench.reports.sections import dynamic  # noqa: F401
from bench.reports.sections import control_chart  # noqa: F401

__all__ = ["SECTIONS", "Section", "register"]
