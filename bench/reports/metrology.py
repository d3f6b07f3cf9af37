"""What the report reads and states of a result's metrology: its budget, its decision, the paper beside it.

Strict like the rest of the results loader (a wrong key names the file and key); a section written
before budgets existed has none, and the report says "not stated".
"""

from __future__ import annotations

from typing import Any

from bench.checked_toml import Table
from bench.metrology import paper


def load_budget(section: Table, key: str = "budget") -> dict[str, Any] | None:
    """A results section's uncertainty budget (bench.metrology.budget.Budget.to_dict), checked; None if absent."""
    if section.data.get(key) is None:
        return None
    table = section.table(key)
    inputs = table.data.get("inputs")
    if not isinstance(inputs, list) or not inputs:
        raise table.error("inputs", "a non-empty list of input quantities", inputs)
    rows = []
    for i, item in enumerate(inputs):
        if not isinstance(item, dict):
            raise table.error(f"inputs[{i}]", "an object", item)
        row = Table(item, table.source, table.key_path(f"inputs[{i}]"))
        rows.append({"name": row.str("name"), "value": row.float("value") if item.get("value") is not None else None,
                     "u": row.float("u", minimum=0.0), "distribution": row.str("distribution"),
                     "sensitivity": row.float("sensitivity"), "contribution": row.float("contribution", minimum=0.0),
                     "dof": row.float("dof", minimum=0.0) if item.get("dof") is not None else None,
                     "note": row.str("note", "")})
    return {"quantity": table.str("quantity"), "value": table.float("value"), "unit": table.str("unit"),
            "method": table.str("method"), "inputs": rows, "u_analytic": table.float("u_analytic", minimum=0.0),
            "dof": table.float("dof", minimum=0.0) if table.data.get("dof") is not None else None,
            "k": table.float("k", minimum=0.0) if table.data.get("k") is not None else None,
            "symmetric": bool(table.data.get("symmetric", True)), "u": table.float("u", minimum=0.0),
            "U": table.float("U", minimum=0.0),
            "interval": [float(x) for x in table.vector("interval", 2)],
            "notes": [str(n) for n in table.data.get("notes", [])],
            "reference_components": _components(table),
            "monte_carlo": table.data.get("monte_carlo")}


def _components(table: Table) -> list[dict[str, Any]]:
    """The reference heading's error components with their sensitivity at each position (absent before them)."""
    given = table.data.get("reference_components") or []
    if not isinstance(given, list):
        raise table.error("reference_components", "a list of components", given)
    rows = []
    for i, item in enumerate(given):
        if not isinstance(item, dict):
            raise table.error(f"reference_components[{i}]", "an object", item)
        row = Table(item, table.source, table.key_path(f"reference_components[{i}]"))
        sensitivities = item.get("sensitivities")
        rows.append({"name": row.str("name"), "u": row.float("u", minimum=0.0), "common": bool(item.get("common")),
                     "sensitivities": [float(x) for x in row.vector(
                         "sensitivities", len(sensitivities) if isinstance(sensitivities, list) else 0)]})
    return rows


def conformity(results: dict[str, Any], u_reference: float | None) -> list[dict[str, Any]]:
    """One row per judged measurement: result, U, limit, acceptance limit applied, TUR, specific risk, rule,
    verdict, and the seed paper's figure where the paper has one. A static result recorded without its own
    uncertainty (a record from before the budgets) gets the reference's U (``u_reference``, k = 2), marked so."""
    budgets = {("static_characteristic", "static max |heading error|"): ("static_characteristic", "budget"),
               ("run_to_run", "run-to-run sigma of heading"): ("run_to_run", "budget"),
               ("run_to_run", "run-to-run spread of heading"): ("run_to_run", "spread_budget")}
    budgets = {key: (results.get(section) or {}).get(name) for key, (section, name) in budgets.items()}
    rows = []
    for m in results["measurements"]:
        if m["verdict"] not in ("PASS", "FAIL"):
            continue
        budget = budgets.get((m.get("section"), m["name"])) if m.get("uncertainty") is not None else None
        U = m.get("expanded_uncertainty")  # noqa: N806 - the GUM's symbol
        reference_only = U is None and m.get("uncertainty") is None and m.get("section") == "static_characteristic"
        if reference_only:
            U = u_reference  # noqa: N806
        limit = m["high"] if m["high"] is not None else m["low"]
        applied = m["acceptance_high"] if m["high"] is not None else m["acceptance_low"]
        interval = m.get("interval")
        rows.append({**m, "U": U, "k": budget["k"] if budget else None, "limit": limit,
                     "reference_only": reference_only,
                     "asymmetric": bool(interval) and budget is not None and not budget["symmetric"],
                     "digits": side_digits(m["value"], limit),
                     "guarded": guarded_limit(m, limit, U),
                     "applied": applied if applied is not None else limit,
                     "tur": abs(limit) / U if U and limit is not None and m["low"] is None else None,
                     "paper": paper.FIGURES.get(m.get("figure") or "")})
    return rows


def side_digits(value: float, limit: float | None, least: int = 3) -> int:
    """Significant digits enough to show on which side of ``limit`` ``value`` lies (0.34004 is not "0.34")."""
    if limit is None or value == limit:
        return least
    for digits in range(least, 12):
        shown = float(f"{value:.{digits}g}")
        if (shown - limit) * (value - limit) > 0:
            return digits
    return 12


def guarded_limit(m: dict[str, Any], limit: float | None, U: float | None) -> float | None:  # noqa: N803
    """The acceptance limit of guarded acceptance (w = U) on an upper limit, solved on the result's
    distribution as the record states it: a σ's scaled χ² scales with the result, a Monte Carlo or normal
    distribution moves with it."""
    interval = m.get("interval")
    if limit is None or m["low"] is not None:
        return None
    if interval and m.get("distribution") == "scaled chi-square" and interval[1] > 0:
        return limit * m["value"] / interval[1]
    if interval:
        return limit - (interval[1] - m["value"])
    return None if U is None else limit - U


def rules(rows: list[dict[str, Any]]) -> list[str]:
    """The decision rules the verdicts were decided under, each once, in order."""
    return list(dict.fromkeys(row["rule"] for row in rows if row["rule"]))
