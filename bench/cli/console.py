"""What ``bench run`` prints beside the report: a header naming who measures what where, each verdict with
its decision rule and its specific risk, and a time-left estimate that only falls.

Every field of a measurement in results.json that the console reads is read in :func:`decision_text`
(the rule and the risk) and :func:`summary_lines` (value, limits, verdict), so that a field the
metrology renames or adds is changed here once.
"""

from __future__ import annotations

import time
from typing import Any

from bench.engine.events import Progress
from bench.metrology.paper import FIGURES as PAPER_FIGURES


def header(procedure: str, station: Any, identity: Any, operator: str) -> str:
    """One line before the progress: the procedure, the station (name and file), the unit, the operator."""
    firmware = f", firmware {identity.firmware}" if identity.firmware else ""
    unit = f"{identity.serial_number} ({identity.model}{firmware})"
    return (f"bench run {procedure}: station {station.name} ({station.source}), unit {unit}, "
            f"operator {operator.strip() or 'not recorded (--operator NAME: the report cannot be signed without it)'}")


def decision_text(m: dict[str, Any]) -> str:
    """The rule that decided the verdict and the specific risk of that decision, from a measurement's fields
    (``rule``, ``risk``, ``risk_kind``, ``statement``, ``interval``; each optional)."""
    rule = str(m.get("rule") or "").split(" (")[0]
    parts = [f"rule: {rule}"] if rule else []
    if m.get("statement"):
        parts.append(f"statement: {m['statement']}")
    risk = m.get("risk")
    if isinstance(risk, (int, float)):
        kind = m.get("risk_kind") or ("false accept" if m.get("verdict") == "PASS" else "false reject")
        parts.append(f"specific {kind.replace(' ', '-')} risk {_percent(risk)}")
    else:
        parts.append("specific risk not stated (no uncertainty)")
    interval = m.get("interval")
    limits = [m.get(k) for k in ("low", "high") if m.get(k) is not None]
    if interval and any(interval[0] <= limit <= interval[1] for limit in limits):
        parts.append(f"the limit lies inside the result's 95 % interval [{interval[0]:.4g}, {interval[1]:.4g}]")
    return "; ".join(parts)


def _percent(p: float) -> str:
    return f"{100 * p:.2g} %" if p >= 0.001 else "< 0.1 %"


def summary_lines(results: dict, paper_figures: dict[str, float] = PAPER_FIGURES) -> list[str]:
    """Each measurement beside its limits and verdict (a failed one by how much it missed), the seed paper's
    figure, and on the next line the rule and risk behind the verdict."""
    lines = []
    calibration = results.get("calibration", {})
    if "coefficients_after" in calibration:
        before, after = calibration["coefficients_before"]["version"], calibration["coefficients_after"]["version"]
        lines.append(f"  coefficients written and stored in the unit: version {before} -> {after}")
    for m in results.get("measurements", ()):
        if m.get("verdict") not in ("PASS", "FAIL"):
            continue  # figures without a limit are in the report
        low, high, value = m.get("low"), m.get("high"), m["value"]
        limits = " ".join(part for part in (f">= {low:g}" if low is not None else "",
                                             f"<= {high:g}" if high is not None else "") if part)
        missed = ""
        if m.get("verdict") == "FAIL":
            over = value - high if high is not None and value > high else low - value if low is not None else 0.0
            missed = f"  (missed by {over:.4g} {m.get('unit', '')})"
        paper = paper_figures.get(m.get("figure"))
        lines.append(f"  {m['verdict']:<4}  {m['name']}: {value:.6g} {m.get('unit', '')}"
                     f"{'  limit ' + limits if limits else ''}{f'  (seed paper: {paper:g})' if paper else ''}{missed}")
        lines.append(f"        {decision_text(m)}")
    return lines


class TimeLeft:
    """The engine's estimate of the time left, shown so that it only falls: the figure shown counts down with
    the wall time, and a new estimate replaces it only when lower (a slow step that just ended raises the
    engine's estimate, never the figure shown)."""

    def __init__(self, clock=time.monotonic) -> None:  # noqa: ANN001
        self._clock = clock
        self._wall: tuple[float, float] | None = None  # (shown, when)
        self._unit: float | None = None

    def __call__(self, event: Progress) -> tuple[float, float] | None:
        """(unit seconds, wall seconds) left to show, or None while there is no estimate."""
        if event.wall_seconds_left is None or event.unit_seconds_left is None:
            return None
        now = self._clock()
        wall = event.wall_seconds_left
        if self._wall is not None:
            wall = min(wall, max(0.0, self._wall[0] - (now - self._wall[1])))
        self._wall = (wall, now)
        self._unit = event.unit_seconds_left if self._unit is None else min(self._unit, event.unit_seconds_left)
        return self._unit, wall
