"""Control charts of a check-standard unit on a station (ISO/IEC 17025 intermediate checks).

Limits come from the chart's own history: the first ``baseline`` campaigns (phase I) give the centre line and
the short-term sigma from the mean moving range (sigma = MR/d2, d2 = 1.128 for ranges of two), frozen after.
Shewhart individuals: a value outside centre +- 3 sigma, or a moving range above D4 MR (D4 = 3.267), is out of
control. EWMA (Roberts 1959; Montgomery, Statistical Quality Control, 9.2): z = lambda x + (1 - lambda) z_prev
from z_0 = centre, out of control outside centre +- L sigma sqrt(lambda / (2 - lambda) (1 - (1 - lambda)^2i)),
which sees a small drift sooner than the individuals chart.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from pathlib import Path
from typing import Any

from bench.history.entry import Entry, entry_from_record
from bench.history.errors import HistoryError
from bench.history.store import History
from bench.outcome import Outcome
from bench.station.model import CHART_METHODS as METHODS, EWMA, SHEWHART, ControlChartConfig

D2, D4 = 1.128, 3.267


@dataclass(frozen=True)
class Point:
    started: str
    record_path: str
    value: float
    statistic: float
    """The charted number: the value itself (Shewhart) or the EWMA."""
    lower: float
    upper: float
    out: bool
    """Out of control at this campaign (NaN limits while the baseline is being collected: never out)."""
    reason: str = ""


@dataclass(frozen=True)
class Chart:
    station: str
    unit: str
    figure: str
    method: str
    baseline: int
    center: float
    sigma: float
    points: list[Point]

    @property
    def established(self) -> bool:
        return len(self.points) >= self.baseline

    @property
    def alarms(self) -> list[Point]:
        return [p for p in self.points if p.out]

    @property
    def first_alarm(self) -> Point | None:
        return next(iter(self.alarms), None)

    def summary(self) -> str:
        """One line for the CLI, the GUI's history and the next campaign's report."""
        what = f"{self.unit} on {self.station or 'any station'}, {self.figure} ({self.method})"
        if not self.established:
            return f"{what}: limits not yet established ({len(self.points)} of {self.baseline} baseline campaigns)"
        latest = self.points[-1]
        if latest.out:
            return f"OUT OF CONTROL: {what}: campaign {latest.started} {latest.reason}"
        if self.alarms:
            return (f"in control at the latest campaign; {len(self.alarms)} earlier out of control, first at "
                    f"{self.first_alarm.started}: {what}")
        return f"in control: {what}: {len(self.points)} campaigns within limits"


def chart(series: Sequence[tuple[str, str, float]], *, method: str = SHEWHART, baseline: int = 10,
          lam: float = 0.2, width: float = 3.0, station: str = "", unit: str = "", figure: str = "") -> Chart:
    """The chart of (started, record_path, value) in time order."""
    if method not in METHODS:
        raise ValueError(f"method {method!r}: expected one of {METHODS}")
    if baseline < 2:
        raise ValueError("a baseline needs at least two campaigns (one moving range)")
    values = [v for _, _, v in series]
    if len(values) < baseline:
        nan = math.nan
        points = [Point(s, r, v, v, nan, nan, False) for s, r, v in series]
        return Chart(station, unit, figure, method, baseline, nan, nan, points)
    phase_one = values[:baseline]
    center = sum(phase_one) / baseline
    mean_range = sum(abs(b - a) for a, b in zip(phase_one, phase_one[1:])) / (baseline - 1)
    sigma = mean_range / D2
    points = (_individuals if method == SHEWHART else _ewma)(series, center, sigma, mean_range, lam, width)
    return Chart(station, unit, figure, method, baseline, center, sigma, points)


def station_chart(history: History, *, station: str, unit: str, figure: str, procedure: str | None = None,
                  **options) -> Chart:
    """The chart of a check-standard ``unit``'s ``figure`` over its finished campaigns on ``station``."""
    entries = history.entries(unit=unit, station=station, procedure=procedure)
    return chart(series(entries, figure), station=station, unit=unit, figure=figure, **options)


def check_standard_charts(history: History, *, station: str,
                          config: ControlChartConfig) -> list[tuple[str, list[Chart]]]:
    """Each of the station's check standards (``config``) with the charts of its key figures there, drawn as the
    station says (empty: fewer than two finished campaigns)."""
    return [(serial, unit_charts(history, station=station, unit=serial, method=config.method,
                                 baseline=config.baseline)) for serial in config.check_standards]


def station_alarms(history: History, *, station: str, config: ControlChartConfig) -> list[Chart]:
    """Every chart of the station's check standards out of control at its latest campaign: what ``bench run``
    warns of before a campaign on that station and the GUI's history names first."""
    return [drawn for _, charts in check_standard_charts(history, station=station, config=config)
            for drawn in charts if drawn.points[-1].out]


def unit_charts(history: History, *, station: str, unit: str, method: str = EWMA, baseline: int = 10) -> list[Chart]:
    """The chart of every key figure ``unit`` has in at least two finished campaigns on ``station``."""
    entries = history.entries(unit=unit, station=station)
    charts = [chart(series(entries, figure), method=method, baseline=baseline, station=station, unit=unit,
                    figure=figure) for figure in sorted({k for e in entries for k in e.key_figures})]
    return [c for c in charts if len(c.points) >= 2]


def record_charts(history: str | Path, record_dir: Path, results: dict[str, Any],
                  config: ControlChartConfig = ControlChartConfig()) -> dict[str, Any] | None:
    """The ``control_chart`` section of a finished campaign's results, from the history once the campaign's own
    row is in (the report's section draws them): the charts of its unit on its station, and the state of each of
    the station's check standards (``config``), so that the report of any campaign on a station whose check
    standard is out of control says so. None when there is nothing to chart or report yet, or the history cannot
    be read (the campaign's row may be queued): a report is never held up by its database."""
    entry = entry_from_record(record_dir, results)
    try:
        store = History(history)
        charts = unit_charts(store, station=entry.station, unit=entry.unit_serial, method=config.method,
                             baseline=config.baseline)
        standards = check_standard_charts(store, station=entry.station, config=config)
    except HistoryError:
        return None
    standards = [(serial, cs) for serial, cs in standards if serial != entry.unit_serial]  # its own: in ``charts``
    if not charts and not standards:
        return None
    return {"station": entry.station, "unit": entry.unit_serial, "method": config.method,
            "baseline": config.baseline, "check_standard": entry.unit_serial in config.check_standards,
            "alarm": any(c.points[-1].out for c in charts) or any(c.points[-1].out for _, cs in standards for c in cs),
            "charts": [to_json(c) for c in charts],
            "check_standards": [{"unit": serial, "charts": [to_json(c) for c in cs]} for serial, cs in standards]}


def to_json(drawn: Chart) -> dict[str, Any]:
    """A chart as results.json keeps it (no limits yet: null, not NaN)."""
    def number(x: float) -> float | None:
        return None if math.isnan(x) else x
    return {"figure": drawn.figure, "method": drawn.method, "baseline": drawn.baseline,
            "center": number(drawn.center), "sigma": number(drawn.sigma), "summary": drawn.summary(),
            "points": [{"started": p.started, "record": p.record_path, "value": p.value, "statistic": p.statistic,
                        "lower": number(p.lower), "upper": number(p.upper), "out": p.out, "reason": p.reason}
                       for p in drawn.points]}


def from_json(data: dict[str, Any], *, station: str, unit: str) -> Chart:
    """A chart back from :func:`to_json` (the report's section and its plot)."""
    def number(x: float | None) -> float:
        return math.nan if x is None else float(x)
    points = [Point(p["started"], p["record"], float(p["value"]), float(p["statistic"]), number(p["lower"]),
                    number(p["upper"]), bool(p["out"]), p["reason"]) for p in data["points"]]
    return Chart(station, unit, data["figure"], data["method"], int(data["baseline"]), number(data["center"]),
                 number(data["sigma"]), points)


def series(entries: Sequence[Entry], figure: str) -> list[tuple[str, str, float]]:
    """(started, record, value) of the finished campaigns that have ``figure``, oldest first."""
    rows = [(e.started, e.record_path, float(e.key_figures[figure])) for e in entries
            if e.verdict != Outcome.UNFINISHED and isinstance(e.key_figures.get(figure), (int, float))]
    return sorted(rows)


def _individuals(series, center, sigma, mean_range, lam, width) -> list[Point]:  # noqa: ANN001
    lower, upper = center - width * sigma, center + width * sigma
    points, previous = [], None
    for started, record, value in series:
        moving_range = None if previous is None else abs(value - previous)
        reason = ""
        if not lower <= value <= upper:
            reason = f"{value:.6g} outside [{lower:.6g}, {upper:.6g}]"
        elif moving_range is not None and moving_range > D4 * mean_range:
            reason = f"moving range {moving_range:.6g} above {D4 * mean_range:.6g}"
        points.append(Point(started, record, value, value, lower, upper, bool(reason), reason))
        previous = value
    return points


def _ewma(series, center, sigma, mean_range, lam, width) -> list[Point]:  # noqa: ANN001
    points, z = [], center
    for i, (started, record, value) in enumerate(series, 1):
        z = lam * value + (1 - lam) * z
        half = width * sigma * math.sqrt(lam / (2 - lam) * (1 - (1 - lam) ** (2 * i)))
        lower, upper = center - half, center + half
        reason = "" if lower <= z <= upper else f"EWMA {z:.6g} outside [{lower:.6g}, {upper:.6g}]"
        points.append(Point(started, record, value, z, lower, upper, bool(reason), reason))
    return points
