"""Noise figures of a unit's six sensors from static raw-data windows: Allan curves, IEEE 952 terms, σ.

Everything returned is in the bench's interface units: gyros in °/h (ARW °/√h, RRW °/h/√h,
quantization arcsec), accelerometers in µg (VRW µg/√Hz, random walk µg/√h).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from bench.analysis import allan, noise_model
from bench.sgunit.raw_window import RawWindow
from bench.physics.earth import DEG_PER_HOUR, MICRO_G

MAX_BRIDGE_S = 2.0
"""Gaps up to this long (periods lost between two raw windows) are bridged; longer ones split the record.
Bridging shifts later samples by less than one of the shortest τ worth reading (it never drops a
bias jump into the curve: a restart takes far longer)."""

PERIOD_TOLERANCE = 1e-6

READ_OFFS = (
    ("gyro_arw_deg_rth", "gyro_arw_u_deg_rth", "gyro", "n", 1.0 / 60.0),  # σ(1 s) in °/h / 60 = °/√h
    ("gyro_bias_instability_dph", "gyro_bias_instability_u_dph", "gyro", "b", 1.0),
    ("gyro_rrw_dph_rth", "gyro_rrw_u_dph_rth", "gyro", "k", 60.0),  # °/h/√s × 60 = °/h/√h
    ("gyro_quantization_arcsec", "gyro_quantization_u_arcsec", "gyro", "q", 1.0),  # (°/h)·s is 1″
    ("accel_vrw_ug_rthz", "accel_vrw_u_ug_rthz", "accel", "n", 1.0),  # µg·√s is µg/√Hz
    ("accel_bias_instability_ug", "accel_bias_instability_u_ug", "accel", "b", 1.0),
    ("accel_random_walk_ug_rth", "accel_random_walk_u_ug_rth", "accel", "k", 60.0),
)
"""(results key, its standard uncertainty's key, sensor, fitted term, factor to the interface unit)."""


@dataclass(frozen=True)
class Segment:
    """Contiguous rates of the six sensors: (n, 3) gyro in °/h, (n, 3) accelerometer in µg."""

    gyro_dph: np.ndarray
    accel_ug: np.ndarray


def segments(windows: list[RawWindow]) -> tuple[list[Segment], float]:
    """The windows joined into contiguous segments, and their common sample period (s)."""
    if not windows:
        raise ValueError("no raw-data windows")
    periods = np.concatenate([w.period_s for w in windows])
    period = float(np.median(periods))
    if np.any(np.abs(periods - period) > PERIOD_TOLERANCE * max(period, 1.0)):
        raise ValueError(f"raw periods differ ({periods.min():g} to {periods.max():g} s): one rate per record")
    time_s = np.concatenate([w.time_s for w in windows])
    gyro = np.concatenate([w.rates() for w in windows]) / DEG_PER_HOUR
    accel = np.concatenate([w.specific_forces() for w in windows]) / MICRO_G
    steps = np.diff(time_s)
    cuts = np.flatnonzero((steps <= 0.0) | (steps > period + MAX_BRIDGE_S)) + 1
    return [Segment(g, a) for g, a in zip(np.split(gyro, cuts), np.split(accel, cuts))], period


def block_sigma(parts: list[np.ndarray], samples: int) -> np.ndarray:
    """σ (per axis) of the means over consecutive blocks of ``samples``, pooled over segments."""
    means = [p[: len(p) // samples * samples].reshape(-1, samples, 3).mean(axis=1) for p in parts]
    return _pooled_sigma([m for m in means if len(m) > 1])


def moving_average_sigma(parts: list[np.ndarray], samples: int) -> np.ndarray:
    """σ (per axis) of the signal after a moving average of ``samples`` (the unit's filter), pooled."""
    filtered = []
    for p in parts:
        if len(p) > samples:
            c = np.cumsum(np.vstack([np.zeros((1, 3)), p]), axis=0)
            filtered.append((c[samples:] - c[:-samples]) / samples)
    return _pooled_sigma(filtered)


def _pooled_sigma(parts: list[np.ndarray]) -> np.ndarray:
    """σ about each part's own mean (a restart's new turn-on bias is not noise)."""
    if not parts:
        raise ValueError("the record is too short for this averaging time")
    squares = sum(((p - p.mean(axis=0)) ** 2).sum(axis=0) for p in parts)
    dof = sum(len(p) - 1 for p in parts)
    return np.sqrt(squares / dof)


def triad_allan(parts: list[np.ndarray], period: float) -> tuple[dict[str, Any], list[noise_model.NoiseFit]]:
    """Allan curves of three axes with 1σ intervals, and the noise model fitted to each."""
    m = allan.octave_factors(max(len(p) for p in parts))
    curves, fits, low, high = [], [], [], []
    for axis in range(3):
        curve = allan.oadev([p[:, axis] for p in parts], period, m)
        fit = noise_model.fit(curve)
        lo, hi = allan.confidence_interval(curve.adev, fit.edf)
        curves.append(curve)
        fits.append(fit)
        low.append(lo)
        high.append(hi)
    tau = curves[0].tau_s
    if any(len(c.tau_s) != len(tau) for c in curves):
        raise ValueError("the axes' Allan curves differ in length")
    return {"tau_s": tau.tolist(), "adev": [c.adev.tolist() for c in curves],
            "ci_low": [x.tolist() for x in low], "ci_high": [x.tolist() for x in high],
            "edf": [f.edf.tolist() for f in fits]}, fits


def analyze(windows: list[RawWindow], moving_average_s: float) -> dict[str, Any]:
    """The noise figures of a static record (no limits, no verdict: the procedure judges)."""
    parts, period = segments(windows)
    per_second = round(1.0 / period)
    if abs(per_second * period - 1.0) > 1e-6:
        raise ValueError(f"the raw period {period:g} s does not divide 1 s")
    gyro_parts, accel_parts = [s.gyro_dph for s in parts], [s.accel_ug for s in parts]
    gyro_curves, gyro_fits = triad_allan(gyro_parts, period)
    accel_curves, accel_fits = triad_allan(accel_parts, period)
    minimum = np.argmin(np.array(gyro_curves["adev"]), axis=1)
    adev_min = np.array([gyro_curves["adev"][i][j] for i, j in enumerate(minimum)])

    def column(fits: list[noise_model.NoiseFit], term: str, scale: float = 1.0) -> tuple[list[float], list[float]]:
        pairs = [getattr(f, term) for f in fits]
        return [v * scale for v, _ in pairs], [u * scale for _, u in pairs]

    out: dict[str, Any] = {
        "duration_s": float(sum(len(p) for p in gyro_parts) * period), "sample_period_s": period,
        "segments": len(parts), "samples": int(sum(len(p) for p in gyro_parts)),
    }
    for key, u_key, sensor, term, scale in READ_OFFS:
        out[key], out[u_key] = column(gyro_fits if sensor == "gyro" else accel_fits, term, scale)
    out.update({
        "gyro_allan_min_dph": adev_min.tolist(),
        "gyro_allan_min_tau_s": [gyro_curves["tau_s"][j] for j in minimum],
        "gyro_bias_instability_readoff_dph": (adev_min / noise_model.FLICKER_FLOOR).tolist(),
        "gyro_sigma_raw_1s_dph": block_sigma(gyro_parts, per_second).tolist(),
        "gyro_sigma_filtered_dph": moving_average_sigma(gyro_parts, round(moving_average_s / period)).tolist(),
        "moving_average_s": moving_average_s,
        "allan": {"tau_s": gyro_curves["tau_s"],
                  **{f"gyro_{k}_dph": v for k, v in gyro_curves.items() if k not in ("tau_s", "edf")},
                  **{f"accel_{k}_ug": v for k, v in accel_curves.items() if k not in ("tau_s", "edf")},
                  "gyro_edf": gyro_curves["edf"], "accel_edf": accel_curves["edf"]},
    })
    return out
