"""Static characteristic of heading, pitch and roll (the seed paper's Fig. 1: max heading error 0.34 deg).

From the starting position (level, north) the table turns serially by each of its three angles
(outer, then middle, then inner) through the configured positions, ``passes`` times. At each
position the procedure waits for the table to settle and then ``dwell_s`` of unit time for the
unit's output to settle, averages the unit's heading, pitch and roll over ``average_s``, and
compares them with the reference attitude from the table's actual angles. In ``tracking`` mode
the unit runs on while the table turns (as in the paper); in ``realign`` mode it is restarted and
aligned anew at each position (as a borehole tool at a survey station).
"""

from __future__ import annotations

import numpy as np

from bench.analysis import error_inversion
from bench.analysis.error_inversion_section import section as inversion_section
from bench.campaign.session import Session, wrap_deg
from bench.engine.measurements import Spec
from bench.parameters import Parameter, Parameters, Values
from bench.analysis import reference_geometry
from bench.metrology import budget, decision, paper, settling
from bench.station import Station

REQUIRES = {"power_cycle"}  # each alignment starts from a power cycle (bench/unit_interface, bench/unit_drivers); refused before the table moves

PARAMETERS = Parameters(
    Parameter("passes", int, 3, minimum=1, maximum=20, doc="passes over all positions (the paper: 3)"),
    Parameter("mode", str, "tracking", choices=("tracking", "realign"),
              doc="tracking: the unit runs on while the table turns (the paper); realign: restarted at each position"),
    Parameter("outer_step_deg", float, 45.0, unit="deg", minimum=1.0, maximum=360.0,
              doc="step of the outer (heading) angle"),
    Parameter("middle_max_deg", float, 60.0, unit="deg", minimum=0.0, maximum=85.0,
              doc="largest |middle (pitch) angle|"),
    Parameter("middle_step_deg", float, 30.0, unit="deg", minimum=1.0, maximum=90.0,
              doc="step of the middle (pitch) angle"),
    Parameter("inner_step_deg", float, 45.0, unit="deg", minimum=1.0, maximum=360.0,
              doc="step of the inner (roll) angle"),
    Parameter("settle_s", float, 5.0, unit="s", minimum=0.0,
              doc="unit time after the table settled before the unit is restarted or watched: a few arcseconds of "
                  "creep inside an alignment's averaging would read as Earth rate"),
    Parameter("dwell_s", float, 600.0, unit="s", minimum=0.0, doc="unit time for the output to settle"),
    Parameter("average_s", float, 60.0, unit="s", minimum=1.0, doc="averaging window of the output after the dwell"),
    Parameter("alignment_limit_s", float, 1800.0, unit="s", minimum=60.0, doc="longest the unit may take to align"),
    Parameter("limit_deg", float, 0.34, unit="deg", minimum=0.0, doc="limit on the max |heading error|"),
    *decision.RULE_PARAMETERS,
)

MAX_ERROR = Spec("static max |heading error|", "deg", high="limit_deg", rule=decision.from_parameters,
                 section="static_characteristic", figure="max_abs_heading_error_deg")


def positions(p: Values) -> list[tuple[float, float, float]]:
    """The start, then each angle in turn through its positions (outer, middle, inner), degrees."""
    outer = [(a, 0.0, 0.0) for a in np.arange(0.0, 360.0 - 1e-9, p.outer_step_deg)]
    middle = [(0.0, m, 0.0) for m in np.arange(-p.middle_max_deg, p.middle_max_deg + 1e-9, p.middle_step_deg)
              if abs(m) > 1e-9]
    inner = [(0.0, 0.0, r) for r in np.arange(p.inner_step_deg, 360.0 - 1e-9, p.inner_step_deg)]
    return [tuple(float(v) for v in pos) for pos in outer + middle + inner]


def plan(p: Values) -> list[str]:
    return ["align at the start", *(f"pass {n} position {i}" for n in range(1, p.passes + 1)
                                    for i in range(1, len(positions(p)) + 1)), "analysis"]


def run(session: Session, p: Values) -> dict:
    first, *keys, last = plan(p)
    session.step(first, lambda: (session.move_to(0.0, 0.0, 0.0), session.wait(p.settle_s),
                                 session.restart_and_align(p.alignment_limit_s)), repeat=True)
    at = positions(p) * p.passes
    split = split_pass(keys, session.ctx.pending(keys), len(positions(p))) if p.mode == "tracking" else ""
    if split:
        session.ctx.log(split, "warning")
    entries = [session.step(key, lambda: _measure(session, at[k], p)) for k, key in enumerate(keys)]
    return session.step(last, lambda: summarize(session, entries, p), repeat=True)


def split_pass(keys: list[str], pending: list[str], per_pass: int) -> str:
    """What a resume in tracking mode must say when it goes on inside a pass: the unit was aligned again, so
    that pass's positions are measured over two power-ons (two turn-on biases), unlike an uninterrupted one."""
    done = len(keys) - len(pending)
    if not pending or done == 0 or done % per_pass == 0:
        return ""
    n, i = done // per_pass + 1, done % per_pass
    return (f"this resume splits pass {n} over two power-ons: positions 1-{i} were measured before the unit was "
            f"aligned again, {i + 1}-{per_pass} are measured after (tracking mode: the unit's turn-on bias differs "
            "between them)")


def _measure(session: Session, angles: tuple[float, float, float], p: Values) -> dict:
    moved = session.move_to(*angles)
    session.wait(p.settle_s)
    if p.mode == "realign":
        session.restart_and_align(p.alignment_limit_s)
    session.wait(p.dwell_s)
    mean, reference = session.average(p.average_s), moved.reference
    return {"heading_error_deg": wrap_deg(mean.heading_deg - reference["heading_deg"]),
            "pitch_error_deg": mean.pitch_deg - reference["pitch_deg"],
            "roll_error_deg": wrap_deg(mean.roll_deg - reference["roll_deg"]),
            "u_reference_heading_deg": reference["u_heading_deg"], "u_reference_pitch_deg": reference["u_pitch_deg"],
            "u_reference_roll_deg": reference["u_roll_deg"]}


def summarize(session: Session, entries: list[dict], p: Values) -> dict:
    """The static_characteristic section (mean and spread over the passes per position, a tracking campaign's
    passes that had not settled left out), and the error_inversion section: gyro drift and accelerometer bias
    from those means alone."""
    plan, n = positions(p), len(positions(p))
    heading = np.array([[e["heading_error_deg"] for e in entries[i::n]] for i in range(n)])
    left_out = settling.unsettled(heading) if p.mode == "tracking" else np.zeros(heading.shape, dtype=bool)
    kept = [[e for e, out in zip(entries[i::n], left_out[i]) if not out] for i in range(n)]
    rows = []
    for i, (outer, middle, inner) in enumerate(plan):
        at = kept[i]
        rows.append({"outer_deg": outer, "middle_deg": middle, "inner_deg": inner,
                     "heading_error_deg": float(np.mean([e["heading_error_deg"] for e in at])),
                     "heading_spread_deg": float(np.ptp(heading[i])), "heading_passes_deg": list(heading[i]),
                     "unsettled_passes": [int(j) + 1 for j in np.flatnonzero(left_out[i])],
                     "pitch_error_deg": float(np.mean([e["pitch_error_deg"] for e in at])),
                     "roll_error_deg": float(np.mean([e["roll_error_deg"] for e in at]))})
    worst = max(abs(r["heading_error_deg"]) for r in rows)
    u_reference = max(e["u_reference_heading_deg"] for e in entries)
    uncertainty = budget.static_max(np.where(left_out, np.nan, heading),
                                    reference_geometry.heading_components(session.station, plan))
    session.measure(MAX_ERROR, worst, uncertainty=uncertainty.u, expanded_uncertainty=uncertainty.U,
                    distribution=uncertainty.decision_distribution())
    deviations = paper.static_deviations(p, plan, PARAMETERS.resolve({}), len(positions(PARAMETERS.resolve({}))))
    if left_out.any():
        deviations.append(f"static characteristic: {int(left_out.sum())} pass(es) not settled, left out of the "
                          "means and the repeatability (" + ", ".join(
                              f"position {i + 1} pass {j + 1}" for i, j in zip(*np.nonzero(left_out))) + ")")
    return {"static_characteristic": {
        "max_abs_heading_error_deg": worst, "limit_deg": p.limit_deg, "mode": p.mode, "passes": p.passes,
        "u_reference_heading_deg": u_reference, "positions": rows, "budget": uncertainty.to_dict(),
        "method_deviations": deviations},
        "error_inversion": invert(rows, p, session.station, _a_priori_sigma(kept))}


def _a_priori_sigma(kept: list[list[dict]]) -> np.ndarray | None:
    """(positions, 3) rad: the a-priori σ of each position's mean heading, pitch and roll error (the fit's judge),
    from the passes kept at each position."""
    channels = ("heading", "pitch", "roll")
    most = max(len(at) for at in kept)
    passes = np.array([[[e[f"{c}_error_deg"] for c in channels] for e in at] + [[np.nan] * 3] * (most - len(at))
                       for at in kept])
    u_ref = np.array([[max(e.get(f"u_reference_{c}_deg", 0.0) for e in at) for c in channels] for at in kept])
    sigma = budget.position_sigma(passes, u_ref)
    return None if sigma is None else np.radians(sigma)


def invert(rows: list[dict], p: Values, station: Station, sigma: np.ndarray | None = None) -> dict:
    """The paper's error equations inverted over the positions (bench/analysis/error_inversion.py), at the
    attitudes the station file's installation and mount give the table angles, and judged by χ² against the
    a-priori ``sigma`` (rad) of the errors."""
    model = error_inversion.ErrorModel.for_unit(p.mode, station.site)
    angles = [(r["outer_deg"], r["middle_deg"], r["inner_deg"]) for r in rows]
    measured = np.radians([[r["heading_error_deg"], r["pitch_error_deg"], r["roll_error_deg"]] for r in rows])
    attitudes = error_inversion.table_attitudes(angles, station.installation.euler, station.mount.body_to_platform())
    inversion = error_inversion.invert(model, attitudes, measured)
    labels = [{"outer_deg": o, "middle_deg": m, "inner_deg": i} for o, m, i in angles]
    return inversion_section(model, inversion, labels, p.dwell_s if p.mode == "tracking" else None,
                             error_inversion.judge(model, inversion, sigma))
