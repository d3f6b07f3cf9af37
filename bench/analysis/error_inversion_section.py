"""The ``error_inversion`` section of results.json: an inversion in interface units (deg, °/h, µg).

No verdict: the estimates characterise the unit, they are not judged against a limit (the
runner's overall verdict counts every section that carries one). What the positions cannot
determine is ``null``, never a number.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from bench.analysis.error_inversion import CHANNELS, ErrorModel, FitJudgement, Inversion
from bench.physics.earth import DEG_PER_HOUR, MICRO_G, schuler_frequency

_UNITS = np.array([DEG_PER_HOUR] * 3 + [MICRO_G] * 3)


def section(model: ErrorModel, inversion: Inversion, labels: list[dict[str, Any]],
            dwell_s: float | None = None, judgement: FitJudgement | None = None) -> dict[str, Any]:
    """The section; ``labels`` (one dict per position, e.g. its table angles) lead each position row;
    ``judgement``: the fit against a-priori σ (``withheld``: why the estimates are not valid; then the section holds
    only the measured errors, and the estimates are under ``diagnosis``)."""
    withheld = None if judgement is None else judgement.withheld
    estimates = _estimates(inversion, labels)
    fit = None if judgement is None else {"chi_square": judgement.chi_square, "dof": judgement.dof,
                                          "p_value": judgement.p_value, "statement": judgement.statement}
    common = {"mode": model.mode, "model": _model_text(model, dwell_s), "rank": inversion.rank,
              "unobservable": inversion.unobservable, "fit": fit, "withheld": withheld}
    if withheld is None:
        return {**estimates, **common, "observability": observability_note(inversion, len(labels))}
    # withheld: nothing the report reads is computed from the estimates (no prediction, residual, drift or
    # residual-variance χ²); they stay under ``diagnosis`` for who investigates the fit
    measured = [{**label, **{f"{channel}_error_deg": math.degrees(inversion.predicted[k, c] + inversion.residuals[k, c])
                             for c, channel in enumerate(CHANNELS)}} for k, label in enumerate(labels)]
    return {**common, "observability": observability_note(inversion, len(labels), chi_square=False),
            "positions": measured, "diagnosis": estimates}


def _estimates(inversion: Inversion, labels: list[dict[str, Any]]) -> dict[str, Any]:
    """What the fit's estimates give: the errors, their covariance, the predictions and residuals per position."""
    x = inversion.estimate / _UNITS
    u = inversion.sigma() / _UNITS
    rows = []
    for k, label in enumerate(labels):
        row = {**label, "east_drift_dph": _number(inversion.east_drift[k] / DEG_PER_HOUR),
               "east_drift_u_dph": _number(inversion.east_drift_sigma[k] / DEG_PER_HOUR),
               "east_drift_measured_dph": _number(inversion.east_drift_measured[k] / DEG_PER_HOUR)}
        for c, channel in enumerate(CHANNELS):
            row[f"{channel}_error_deg"] = math.degrees(inversion.predicted[k, c] + inversion.residuals[k, c])
            row[f"predicted_{channel}_error_deg"] = math.degrees(inversion.predicted[k, c])
            row[f"{channel}_residual_deg"] = math.degrees(inversion.residuals[k, c])
        rows.append(row)
    return {
        "gyro_drift_dph": _numbers(x[:3]), "gyro_drift_u_dph": _numbers(u[:3]),
        "accel_bias_ug": _numbers(x[3:]), "accel_bias_u_ug": _numbers(u[3:]),
        "covariance_dph_ug": [_numbers(r) for r in inversion.covariance / np.outer(_UNITS, _UNITS)],
        "sigma_source": inversion.sigma_source,
        "channel_sigma_deg": {c: math.degrees(s) for c, s in zip(CHANNELS, inversion.channel_sigma)},
        "rms_residual_deg": {c: math.degrees(float(np.sqrt(np.mean(inversion.residuals[:, i]**2))))
                             for i, c in enumerate(CHANNELS)},
        "chi_square": inversion.chi_square, "dof": inversion.dof, "p_value": inversion.p_value,
        "positions": rows,
    }


def observability_note(inversion: Inversion, n_positions: int, chi_square: bool = True) -> str:
    """One sentence: what the positions determine, and how the σ were obtained (``chi_square``: with the fit's
    χ², which is the estimates' own; left out for withheld estimates)."""
    if inversion.unobservable:
        seen = f"not observable from these {n_positions} positions: {'; '.join(inversion.unobservable)} " \
               "(coefficients in °/h and µg)"
    else:
        seen = f"all six errors observable from these {n_positions} positions"
    how = ("σ from the a-priori σ of the errors" if inversion.sigma_source == "a priori"
           else "σ scaled by the residual variance of each channel (no a-priori σ given)")
    if not chi_square:
        return f"{seen}."
    return f"{seen}; {how}; χ² = {inversion.chi_square:.3g} on {inversion.dof} degrees of freedom."


def _model_text(model: ErrorModel, dwell_s: float | None) -> str:
    if model.mode == "realign":
        return "initial_alignment (trigonometric alignment at each position)"
    dwell = f", dwell {dwell_s:g} s" if dwell_s is not None else ""
    time_constant = math.sqrt(3.0) / schuler_frequency(model.site.gravity)
    return (f"operational_steady_state (k1/k3 = {model.k1_over_k3:g}, moving average {model.moving_average:g} s"
            f"{dwell}; assumes the level loop settled: time constant {time_constant:.0f} s)")


def _number(value: float) -> float | None:
    return None if not math.isfinite(value) else float(value)


def _numbers(values: np.ndarray) -> list[float | None]:
    return [_number(v) for v in values]
