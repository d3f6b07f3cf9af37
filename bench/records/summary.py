"""``results.json`` and the history's key figures: views of the measurements and the procedure's sections.

The verdict of the campaign, and of each results section, is :func:`bench.engine.events.verdict`
of its measurements, applied here and nowhere else.
"""

from __future__ import annotations

from typing import Any

from bench.engine.events import FAIL, Measurement, verdict


def results_view(procedure: str, unit_serial: str, latitude_deg: float, sections: dict[str, Any],
                 measurements: list[Measurement]) -> dict[str, Any]:
    """results.json: the procedure's sections (each with the verdict and failures of its measurements),
    every measurement with its limits and verdict, and the campaign's verdict."""
    view: dict[str, Any] = {"procedure": procedure, "unit_serial": unit_serial, "latitude_deg": latitude_deg}
    for key, section in sections.items():
        own = [m for m in measurements if m.section == key]
        if own and isinstance(section, dict):
            section = {**section, "verdict": verdict(own), "failures": failures(own)}
        view[key] = section
    view["measurements"] = [m.to_dict() for m in measurements]
    view["verdict"] = verdict(measurements)
    return view


def failures(measurements: list[Measurement]) -> list[str]:
    """One line per failed measurement: what it was and the limit it broke."""
    lines = []
    for m in measurements:
        if m.verdict != FAIL:
            continue
        low = m.low if m.acceptance_low is None else m.acceptance_low
        high = m.high if m.acceptance_high is None else m.acceptance_high
        if high is not None and m.value > high:
            guarded = f" (acceptance limit of the limit {m.high:.4g} {m.unit})" if high != m.high else ""
            lines.append(f"{m.name} {m.value:.4g} {m.unit} exceeds {high:.4g} {m.unit}{guarded}")
        elif low is not None and m.value < low:
            guarded = f" (acceptance limit of the limit {m.low:.4g} {m.unit})" if low != m.low else ""
            lines.append(f"{m.name} {m.value:.4g} {m.unit} is below {low:.4g} {m.unit}{guarded}")
        else:
            lines.append(f"{m.name} {m.value:.4g} {m.unit} fails: {m.rule}")
    return lines


def key_figures(results: dict[str, Any] | None) -> dict[str, Any]:
    """The numbers a history row shows: the measurements declared as key figures (several measurements
    under one figure: the one of largest magnitude, e.g. the worst axis)."""
    figures: dict[str, Any] = {}
    for m in (results or {}).get("measurements", ()):
        name = m.get("figure")
        if name and (name not in figures or abs(m["value"]) > abs(figures[name])):
            figures[name] = m["value"]
    return figures
