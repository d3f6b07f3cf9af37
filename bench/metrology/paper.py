"""The seed paper as the reference method: its figures, its method, and a campaign's deviations from it.

Source: the seed paper on strapdown gyrocompass errors (/work/shared/seed/strapdown-gyrocompass-errors.txt),
section "Experimental research": the unit on a KPA-5 turntable levelled to 6′ and aligned to north to
0.1°; "three times the platform turns serially by all three angles from a starting position"; the mean
static heading error peaks at 0.34° (Fig. 1); 26 runs under static conditions give a variation of 0.3°
and σ = 0.054° (Fig. 2). The paper states no dwell or averaging window: for those the bench's own
reference method (the procedures' defaults) stands in, and a campaign that differs from it says so.
"""

from __future__ import annotations

from typing import Any

CITATION = "seed paper (strapdown gyrocompass errors), section \"Experimental research\", Fig. 1 and Fig. 2"
STATIC_MAX_DEG = 0.34
RUN_TO_RUN_SIGMA_DEG = 0.054
RUN_TO_RUN_SPREAD_DEG = 0.3
PASSES = 3
RUNS = 26
TABLE = "table levelled to 6′, aligned to north within 0.1°"
STATIC_METHOD = "3 passes, the table turned serially by all three angles from a starting position (Fig. 1: the mean)"
RUN_METHOD = "26 runs under static conditions (Fig. 2)"

FIGURES = {"max_abs_heading_error_deg": STATIC_MAX_DEG, "sigma_heading_deg": RUN_TO_RUN_SIGMA_DEG,
           "spread_heading_deg": RUN_TO_RUN_SPREAD_DEG}
"""The paper's figure beside each key figure of the bench."""


def static_deviations(p: Any, positions: list[tuple[float, float, float]], reference: Any,
                      reference_positions: int) -> list[str]:
    """How a static characteristic's parameters ``p`` depart from the paper's method and from the bench's
    reference method (``reference``: the procedure's default parameters, ``reference_positions`` positions)."""
    lines = []
    if p.passes < PASSES:
        lines.append(f"static characteristic: {p.passes} pass{'es' if p.passes != 1 else ''} instead of the paper's "
                     f"{PASSES}")
    if p.limit_deg != STATIC_MAX_DEG:
        lines.append(f"static characteristic: limit {p.limit_deg:g}° instead of the paper's {STATIC_MAX_DEG:g}°")
    turned = [name for k, name in enumerate(("outer", "middle", "inner")) if any(pos[k] != 0.0 for pos in positions)]
    if len(turned) < 3:
        lines.append(f"static characteristic: the table turned by {', '.join(turned) or 'no'} angle(s) only, "
                     "not serially by all three as in the paper")
    if len(positions) < reference_positions:
        lines.append(f"static characteristic: {len(positions)} positions instead of the reference method's "
                     f"{reference_positions}")
    lines += _windows("static characteristic", p, reference, ("dwell_s", "average_s"))
    return lines


def run_to_run_deviations(p: Any, reference: Any) -> list[str]:
    """How a run-to-run campaign's parameters ``p`` depart from the paper's 26 runs and its limits."""
    lines = []
    if p.runs < RUNS:
        lines.append(f"run-to-run: {p.runs} runs instead of the paper's {RUNS}")
    if p.limit_sigma_deg != RUN_TO_RUN_SIGMA_DEG or p.limit_spread_deg != RUN_TO_RUN_SPREAD_DEG:
        lines.append(f"run-to-run: limits σ {p.limit_sigma_deg:g}°, spread {p.limit_spread_deg:g}° instead of the "
                     f"paper's {RUN_TO_RUN_SIGMA_DEG:g}° and {RUN_TO_RUN_SPREAD_DEG:g}°")
    return lines + _windows("run-to-run", p, reference, ("average_s",))


def _windows(part: str, p: Any, reference: Any, names: tuple[str, ...]) -> list[str]:
    words = {"dwell_s": "dwell", "average_s": "averaging window"}
    return [f"{part}: {words[n]} {getattr(p, n):g} s instead of the reference method's {getattr(reference, n):g} s "
            "(the paper states none)" for n in names if getattr(p, n) != getattr(reference, n)]
