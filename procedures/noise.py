"""Sensor noise (IEEE 952/1293): a long static record of raw data, its Allan deviation and noise terms.

At one position at rest: record the unit's raw increments in chunks (each kept in the record as
``noise-NNN.npz``, so an interrupted campaign resumes and the analysis can be redone from the
record), then the overlapping Allan deviation of each gyro and accelerometer with 1σ intervals,
the IEEE 952 noise model fitted to each whole curve (angle/velocity random walk, bias
instability, rate random walk, quantization), and the gyros' σ at 1 s and after the unit's
moving-average filter against the seed paper's figures (0.06-0.5 °/h raw, 0.01-0.02 °/h
filtered; the upper ends are the limits). Durations are in unit time.
"""

from __future__ import annotations

import contextlib
import math

import numpy as np

from bench.analysis.noise_resolution import resolution_warnings
from bench.analysis.sensor_noise import analyze
from bench.sgunit.raw_window import RawWindow
from bench.campaign.session import Session
from bench.engine.measurements import Spec
from bench.parameters import Parameter, Parameters, Values
from bench.physics.earth import DEG_PER_HOUR

PAPER_SIGMA_RAW_DPH = (0.06, 0.5)
PAPER_SIGMA_FILTERED_DPH = (0.01, 0.02)

REPORT_KIND = ("NOI", "Noise characterisation")
REQUIRES = {"raw_data"}  # capabilities of the unit (bench/unit_interface, bench/unit_drivers); refused before the table moves

PARAMETERS = Parameters(
    Parameter("duration_s", float, 43200.0, unit="s", minimum=600.0, maximum=14 * 86400.0,
              doc="length of the static record"),
    Parameter("chunk_s", float, 1800.0, unit="s", minimum=60.0, doc="record checkpointed every chunk_s"),
    Parameter("rate_hz", int, 10, unit="Hz", minimum=1, maximum=100,
              doc="raw-data rate (increments are summed over each period: exact for tau >= 1/rate_hz)"),
    Parameter("moving_average_s", float, 100.0, unit="s", minimum=1.0, maximum=3600.0,
              doc="length of the unit's moving-average filter for the filtered sigma"),
    Parameter("settle_s", float, 60.0, unit="s", minimum=0.0, doc="unit time after the table settled"),
    Parameter("outer_deg", float, 0.0, unit="deg", minimum=-360.0, maximum=360.0, doc="table position"),
    Parameter("middle_deg", float, 0.0, unit="deg", minimum=-90.0, maximum=90.0, doc="table position"),
    Parameter("inner_deg", float, 0.0, unit="deg", minimum=-360.0, maximum=360.0, doc="table position"),
    Parameter("limit_sigma_raw_dph", float, PAPER_SIGMA_RAW_DPH[1], unit="deg/h", minimum=0.0,
              doc="limit on each gyro's sigma at 1 s"),
    Parameter("limit_sigma_filtered_dph", float, PAPER_SIGMA_FILTERED_DPH[1], unit="deg/h", minimum=0.0,
              doc="limit on each gyro's sigma after the moving average"),
)

RAW = Spec("gyro {axis} sigma at 1 s", "deg/h", high="limit_sigma_raw_dph", section="noise")
FILTERED = Spec("gyro {axis} sigma after {seconds:g}-s moving average", "deg/h", high="limit_sigma_filtered_dph",
                section="noise")
ARW = Spec("gyro {axis} angle random walk", "deg/sqrt(h)", figure="max_gyro_arw_deg_rth")
INSTABILITY = Spec("gyro {axis} bias instability", "deg/h", figure="max_gyro_bias_instability_dph")


def chunks(p: Values) -> list[float]:
    """Lengths of the record's chunks: chunk_s each, the last one what is left."""
    n = max(1, math.ceil(p.duration_s / p.chunk_s - 1e-9))
    return [min(p.chunk_s, p.duration_s - i * p.chunk_s) for i in range(n)]


def plan(p: Values) -> list[str]:
    return ["position the table", *(f"chunk {n}" for n in range(1, len(chunks(p)) + 1)), "Allan analysis"]


def run(session: Session, p: Values) -> dict:
    first, *keys, last = plan(p)
    session.step(first, lambda: (session.move_to(p.outer_deg, p.middle_deg, p.inner_deg), session.wait(p.settle_s)),
                 repeat=True)
    lengths = dict(zip(keys, chunks(p)))
    remaining = session.ctx.pending(keys)
    # one stream, so consecutive chunks join without a lost period (a resumed record starts a new segment)
    with contextlib.closing(session.stream_raw(sum(lengths[k] for k in remaining), p.chunk_s, p.rate_hz)) as windows:
        files = [session.step(key, lambda: _keep(session, next(windows), key))["file"] for key in keys]
    return session.step(last, lambda: summarize(session, files, p), repeat=True)


def _keep(session: Session, window: RawWindow, key: str) -> dict:
    name = f"noise-{int(key.split()[1]):03d}.npz"
    np.savez(session.record.directory / name, **window.to_arrays())
    session.ctx.log(f"{key}: {window.samples} raw periods, {window.duration_s:.0f} s")
    return {"file": name, "samples": window.samples, "start_s": float(window.time_s[0]),
            "end_s": float(window.time_s[-1]), "mean_rate_dph": (window.mean_rate() / DEG_PER_HOUR).tolist()}


def summarize(session: Session, files: list[str], p: Values) -> dict:
    """The noise section of results.json from the chunks kept in the record, and its measurements."""
    windows = []
    for name in files:
        with np.load(session.record.directory / name) as arrays:
            windows.append(RawWindow.from_arrays(arrays))
    section = analyze(windows, p.moving_average_s)
    for warning in resolution_warnings(section):  # the report states them too
        session.ctx.log(warning, "warning")
    for axis, raw, filtered in zip("xyz", section["gyro_sigma_raw_1s_dph"], section["gyro_sigma_filtered_dph"]):
        session.measure(RAW, raw, axis=axis)
        session.measure(FILTERED, filtered, axis=axis, seconds=p.moving_average_s)
    for axis, arw, instability in zip("xyz", section["gyro_arw_deg_rth"], section["gyro_bias_instability_dph"]):
        session.measure(ARW, arw, axis=axis)
        session.measure(INSTABILITY, instability, axis=axis)
    return {"noise": {
        **section, "rate_hz": p.rate_hz, "files": files,
        "limit_sigma_raw_dph": p.limit_sigma_raw_dph, "limit_sigma_filtered_dph": p.limit_sigma_filtered_dph,
        "paper_sigma_raw_dph": list(PAPER_SIGMA_RAW_DPH), "paper_sigma_filtered_dph": list(PAPER_SIGMA_FILTERED_DPH)}}
