"""Settling: settling time, settle-point error at equidistant headings with its RMS, and its repeatability between run-ups.

ISO 22090-1's definitions, with the unit's time scale as parameters: at each heading the unit is
power-cycled on the level table; after its alignment a reading (the mean heading over ``reading_s``)
is taken every ``interval_s``; it is *settled* once three consecutive readings lie within ``band_deg``
(the standard: three readings 30 min apart within 0.7°), and its settling time runs from the power
cycle to the third of them. The *settle point heading* is the mean of ``settle_readings`` readings at
``settle_interval_s`` after that (the standard: ten at 20-min intervals); the *settle point error* is it
minus the reference heading. Limits are scaled by sec φ where the standard scales them.
"""

from __future__ import annotations

import math

import numpy as np

from bench.campaign.session import Session, wrap_deg
from bench.checked_toml import Table
from bench.engine.measurements import Spec
from bench.parameters import Parameter, Parameters, Values
from bench.errors import ProcedureError
from bench.reports.section import Section

REQUIRES = {"power_cycle"}  # each run-up starts from a power cycle (bench/unit_interface, bench/unit_drivers); refused before the table moves

PARAMETERS = Parameters(
    Parameter("headings", int, 4, minimum=4, maximum=36, doc="equidistant headings (ISO 22090-1: four or more)"),
    Parameter("runups", int, 2, minimum=2, maximum=20, doc="run-ups at each heading, for the repeatability"),
    Parameter("interval_s", float, 30.0, unit="s", minimum=1.0,
              doc="between settling readings (ISO 22090-1: 30 min, scaled to the bench's unit)"),
    Parameter("band_deg", float, 0.7, unit="deg", minimum=0.0, doc="three readings within it: settled (ISO 22090-1)"),
    Parameter("reading_s", float, 2.0, unit="s", minimum=0.1, doc="averaging of one reading"),
    Parameter("settle_readings", int, 10, minimum=2, maximum=100, doc="readings of the settle point (ISO 22090-1: 10)"),
    Parameter("settle_interval_s", float, 20.0, unit="s", minimum=1.0,
              doc="between settle-point readings (ISO 22090-1: 20 min, scaled)"),
    Parameter("alignment_limit_s", float, 1800.0, unit="s", minimum=60.0, doc="longest the unit may take to align"),
    Parameter("settling_limit_s", float, 3600.0, unit="s", minimum=60.0,
              doc="settling time limit (ISO 22090-1: 6 h for a marine compass; scaled to the bench's unit)"),
    Parameter("limit_error_deg", float, 0.75, unit="deg", minimum=0.0,
              doc="|settle point error|, x sec(latitude) (ISO 22090-1: ±0.75° sec φ)"),
    Parameter("limit_rms_deg", float, 0.25, unit="deg", minimum=0.0,
              doc="RMS of the settle point errors about their mean, x sec(latitude) (ISO 22090-1: 0.25° sec φ)"),
    Parameter("limit_repeatability_deg", float, 0.25, unit="deg", minimum=0.0,
              doc="settle point error between run-ups at a heading, x sec(latitude) (ISO 22090-1: 0.25° sec φ)"),
)

SETTLING = Spec("settling time at {heading:g} deg, run-up {runup}", "s", high="settling_limit_s", section="settling")
ERROR = Spec("settle point error at {heading:g} deg, run-up {runup}", "deg", low=lambda p: -p.limit_error_deg,
             high="limit_error_deg", section="settling", figure="worst_settle_point_error_deg")
RMS = Spec("RMS of the settle point errors about their mean", "deg", high="limit_rms_deg", section="settling")
REPEAT = Spec("settle point repeatability at {heading:g} deg", "deg", high="limit_repeatability_deg",
              section="settling", doc="largest minus smallest settle point error over the run-ups")


ROW_KEYS = ("heading_deg", "settling_time_s", "settle_point_error_deg", "reference_deg")


def _load(table: Table) -> dict:
    """The section read strictly: a row per run-up and heading, the statistics, the scaled limits."""
    rows = table.data.get("rows")
    if not isinstance(rows, list) or not rows or not all(isinstance(r, dict) for r in rows):
        raise table.error("rows", "a non-empty list of run-ups", rows)
    loaded = [{"runup": Table(r, table.source, table.key_path(f"rows[{i}]")).int("runup", minimum=1),
               **{k: Table(r, table.source, table.key_path(f"rows[{i}]")).float(k) for k in ROW_KEYS}}
              for i, r in enumerate(rows)]
    failures = table.data.get("failures", [])
    if not isinstance(failures, list) or not all(isinstance(f, str) for f in failures):
        raise table.error("failures", "a list of texts", failures)
    repeat = table.data.get("repeatability_deg")
    if not isinstance(repeat, list) or not repeat:
        raise table.error("repeatability_deg", "a list of a range per heading", repeat)
    return {"rows": loaded, "rms_deg": table.float("rms_deg", minimum=0.0),
            "repeatability_deg": table.vector("repeatability_deg", len(repeat), minimum=0.0).tolist(),
            "latitude_deg": table.float("latitude_deg", minimum=-90.0, maximum=90.0),
            **{k: table.float(k, minimum=0.0) for k in ("limit_error_deg", "limit_rms_deg", "limit_repeatability_deg")},
            "verdict": table.str("verdict", choices=("PASS", "FAIL")), "failures": failures}


SECTIONS = [Section("settling", "Settling and settle point (ISO 22090-1)", _load, html="""
<p>At each heading the unit was power-cycled on the level table; it counts as settled once three readings in a row lie
within the band, and its settle point error is the mean of the settle-point readings minus the reference heading.
Limits at latitude {{ "%.2f"|format(section.latitude_deg) }}°, scaled by sec φ: |settle point error| ≤
{{ "%.3f"|format(section.limit_error_deg) }}°, RMS about their mean ≤ {{ "%.3f"|format(section.limit_rms_deg) }}°
(found {{ "%.3f"|format(section.rms_deg) }}°), repeatability between run-ups ≤ {{ "%.3f"|format(section.limit_repeatability_deg) }}°.</p>
{% if section.verdict == "FAIL" %}<p><strong>FAIL:</strong> {{ section.failures|join("; ") }}. The settle point errors
{% set errs = section.rows|map(attribute="settle_point_error_deg")|list %}range from {{ "%+.3f"|format(errs|min) }}° to
{{ "%+.3f"|format(errs|max) }}° over the headings{% if section.repeatability_deg|max <= section.limit_repeatability_deg %} 
while each heading repeats between run-ups (within {{ "%.3f"|format(section.repeatability_deg|max) }}°): a heading-dependent error
of the unit (its instrument errors), not a failure to settle{% else %}, and a heading's settle point moved by up to
{{ "%.3f"|format(section.repeatability_deg|max) }}° between run-ups{% endif %}.</p>{% endif %}
<table>
<thead><tr><th>Run-up</th><th>Heading</th><th>Settling time</th><th>Reference</th><th>Settle point error</th></tr></thead>
{% for r in section.rows %}<tr><td class="num">{{ r.runup }}</td><td class="num">{{ "%g"|format(r.heading_deg) }}°</td>
<td class="num">{{ "%.0f"|format(r.settling_time_s) }} s</td><td class="num">{{ "%.4f"|format(r.reference_deg) }}°</td>
<td class="num">{{ "%+.4f"|format(r.settle_point_error_deg) }}°</td></tr>{% endfor %}
</table>
""")]
"""A report section of its own (the measurements table lists the verdicts)."""


def headings(p: Values) -> list[float]:
    return [i * 360.0 / p.headings for i in range(p.headings)]


def plan(p: Values) -> list[str]:
    return [*(f"run-up {n} at {h:g} deg" for n in range(1, p.runups + 1) for h in headings(p)), "statistics"]


def run(session: Session, p: Values) -> dict:
    *keys, last = plan(p)
    cases = [(n, h) for n in range(1, p.runups + 1) for h in headings(p)]
    rows = [session.step(key, lambda: _runup(session, n, h, p)) for key, (n, h) in zip(keys, cases)]
    return session.step(last, lambda: _statistics(session, rows, p), repeat=True)


def _sec(session: Session) -> float:
    return 1.0 / math.cos(session.station.site.latitude)


def _reading(session: Session, p: Values) -> tuple[float, float]:
    mean = session.average(p.reading_s)
    return session.now(), mean.heading_deg


def _runup(session: Session, runup: int, heading: float, p: Values) -> dict:
    moved = session.move_to(heading, 0.0, 0.0)
    session.wait(5.0)
    powered = session.now()
    session.restart_and_align(p.alignment_limit_s)
    readings: list[tuple[float, float]] = []
    while True:
        readings.append(_reading(session, p))
        last = [h for _, h in readings[-3:]]
        if len(last) == 3 and max(abs(wrap_deg(a - b)) for a in last for b in last) <= p.band_deg:
            break
        if readings[-1][0] - powered > p.settling_limit_s + 3 * p.interval_s:
            raise ProcedureError(f"the unit did not settle within {p.settling_limit_s:g} s at {heading:g} deg")
        session.wait(p.interval_s)
    settled_s = readings[-1][0] - powered
    points = []
    for _ in range(p.settle_readings):
        session.wait(p.settle_interval_s)
        points.append(wrap_deg(_reading(session, p)[1] - moved.reference["heading_deg"]))
    error = float(np.mean(points))
    sec = _sec(session)
    session.measure(SETTLING, settled_s, heading=heading, runup=runup)
    session.measure(ERROR, error, heading=heading, runup=runup, uncertainty=moved.reference["u_heading_deg"],
                    low=-p.limit_error_deg * sec, high=p.limit_error_deg * sec)
    return {"runup": runup, "heading_deg": heading, "settling_time_s": settled_s, "settle_point_error_deg": error,
            "readings_deg": points, "reference_deg": moved.reference["heading_deg"]}


def _statistics(session: Session, rows: list[dict], p: Values) -> dict:
    sec = _sec(session)
    errors = np.array([row["settle_point_error_deg"] for row in rows])
    rms = float(np.sqrt(np.mean((errors - errors.mean()) ** 2)))  # about their mean, as the standard has it
    session.measure(RMS, rms, high=p.limit_rms_deg * sec)
    repeat = {}
    for heading in headings(p):
        values = [row["settle_point_error_deg"] for row in rows if row["heading_deg"] == heading]
        repeat[heading] = max(values) - min(values)
        session.measure(REPEAT, repeat[heading], heading=heading, high=p.limit_repeatability_deg * sec)
    return {"settling": {"rows": rows, "rms_deg": rms, "repeatability_deg": [repeat[h] for h in headings(p)],
                         "latitude_deg": math.degrees(session.station.site.latitude),
                         "limit_error_deg": p.limit_error_deg * sec, "limit_rms_deg": p.limit_rms_deg * sec,
                         "limit_repeatability_deg": p.limit_repeatability_deg * sec}}
