"""Heading sweep: the heading error at N headings on a level table, each against the limit.

The unit aligns once at the start (table level, outer axis at 0); then the outer axis turns to
each of ``headings`` equally spaced headings. At each the procedure waits for the table to
settle and ``dwell_s`` of unit time for the unit's output to settle, averages the unit's heading
over ``average_s`` and compares it with the reference heading from the table's actual angles.
Every heading's error must lie within ±``limit_deg``. Durations are unit time.
"""

from __future__ import annotations

from bench.campaign.session import Session, wrap_deg
from bench.engine.measurements import Spec
from bench.checked_toml import Table
from bench.parameters import Parameter, Parameters, Values
from bench.reports.section import Section

REQUIRES = {"power_cycle"}  # each alignment starts from a power cycle (bench/unit_interface, bench/unit_drivers); refused before the table moves

PARAMETERS = Parameters(
    Parameter("headings", int, 8, minimum=2, maximum=72, doc="equally spaced headings over the full turn"),
    Parameter("settle_s", float, 5.0, unit="s", minimum=0.0, doc="unit time after the table settled"),
    Parameter("dwell_s", float, 300.0, unit="s", minimum=0.0, doc="unit time for the output to settle"),
    Parameter("average_s", float, 60.0, unit="s", minimum=1.0, maximum=3600.0,
              doc="averaging window of the output after the dwell"),
    Parameter("alignment_limit_s", float, 1800.0, unit="s", minimum=60.0, doc="longest the unit may take to align"),
    Parameter("limit_deg", float, 0.34, unit="deg", minimum=0.0, doc="limit on each |heading error|"),
)

ERROR = Spec("heading error at outer {outer:g} deg", "deg", low=lambda p: -p.limit_deg, high="limit_deg",
             section="heading_sweep", figure="worst_heading_error_deg",
             doc="unit heading minus the reference heading from the table's actual angles")

COLUMNS = ("outer_deg", "reference_deg", "heading_deg", "error_deg")


def _load(table: Table) -> dict:
    """The section read strictly: a row of the four angles per heading."""
    rows = table.data.get("rows")
    if not isinstance(rows, list) or not rows:
        raise table.error("rows", "a non-empty list of headings", rows)
    return {"rows": [{key: Table(row, table.source, table.key_path(f"rows[{i}]")).float(key) for key in COLUMNS}
                     for i, row in enumerate(rows)]}


SECTIONS = [Section("heading_sweep", "Heading sweep", _load, html="""
<table>
<thead><tr><th>Outer</th><th>Reference heading</th><th>Unit heading</th><th>Error</th></tr></thead>
{% for r in section.rows %}<tr><td class="num">{{ "%.1f"|format(r.outer_deg) }}°</td>
<td class="num">{{ "%.4f"|format(r.reference_deg) }}°</td><td class="num">{{ "%.4f"|format(r.heading_deg) }}°</td>
<td class="num">{{ "%.4f"|format(r.error_deg) }}°</td></tr>{% endfor %}
</table>
""")]
"""A report section of its own: the headings table (the measurements table lists the verdicts)."""


def outers(p: Values) -> list[float]:
    return [i * 360.0 / p.headings for i in range(p.headings)]


def plan(p: Values) -> list[str]:
    return ["align at the start", *(f"heading at outer {outer:g} deg" for outer in outers(p))]


def run(session: Session, p: Values) -> dict:
    first, *keys = plan(p)
    session.step(first, lambda: (session.move_to(0.0, 0.0, 0.0), session.wait(p.settle_s),
                                 session.restart_and_align(p.alignment_limit_s)), repeat=True)
    rows = [session.step(key, lambda: _heading(session, outer, p)) for key, outer in zip(keys, outers(p))]
    return {"heading_sweep": {"rows": [{key: row[key] for key in COLUMNS} for row in rows]}}


def _heading(session: Session, outer: float, p: Values) -> dict:
    moved = session.move_to(outer, 0.0, 0.0)
    session.wait(p.settle_s + p.dwell_s)
    mean = session.average(p.average_s)
    error = wrap_deg(mean.heading_deg - moved.reference["heading_deg"])
    session.measure(ERROR, error, outer=outer, uncertainty=moved.reference["u_heading_deg"])
    return {"outer_deg": outer, "reference_deg": moved.reference["heading_deg"], "heading_deg": mean.heading_deg,
            "error_deg": error}
