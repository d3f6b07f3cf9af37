"""Calibration of the unit's gyros and accelerometers, and of the table's installation.

A multi-position static test (every face of the unit up and down at several headings) and rate
tests (the outer axis turning clockwise and anticlockwise with each body axis on it, the inner axis
with the unit level on it) record the
unit's raw data. One weighted least-squares fit estimates, with the covariance of every
estimate: per triad the biases, scale factors and misalignments, the gyros' g-sensitivity, and
the table's azimuth offset and level errors, with the Earth rate at the known table attitude and
latitude in the model. The estimates are the errors of the unit's output as it stands (its stored
coefficients applied). With ``write=true`` the corrected coefficients are written into the unit
and stored, read back, and a short static check verifies that the residual errors are gone.
Durations are unit time.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from bench.analysis.calibration import coefficients, fit, model, results
from bench.analysis.calibration import plan as plan_
from bench.analysis.calibration.windows import Window
from bench.campaign.session import Session
from bench.checked_toml import ConfigError
from bench.engine.measurements import Spec
from bench.parameters import Parameter, Parameters, Values
from bench.errors import ProcedureError
from bench.sgunit import calfile
from bench.station.measured import with_installation

REPORT_KIND = ("CAL", "Calibration")
REQUIRES = {"raw_data", "calibration"}  # capabilities of the unit (bench/unit_interface, bench/unit_drivers); refused before the table moves

PARAMETERS = Parameters(
    Parameter("headings", int, 4, minimum=2, maximum=12, doc="outer angles per face (even: each face reversed)"),
    Parameter("static_s", float, 120.0, unit="s", minimum=1.0, maximum=7200.0, doc="raw data per static position"),
    Parameter("rate_deg_s", float, 30.0, unit="deg/s", minimum=1.0, maximum=60.0, doc="rate-test rate"),
    Parameter("revolutions", int, 2, minimum=1, maximum=100, doc="whole revolutions recorded per rate test"),
    Parameter("raw_rate_hz", int, 10, minimum=10, maximum=100,
              doc="raw-data output rate (increments are summed); at least 10 Hz so that the noise of a rate window "
                  "can be told from the Earth rate turning in it"),
    Parameter("settle_s", float, 5.0, unit="s", minimum=0.0, doc="unit time after the table settled"),
    Parameter("write", bool, False, doc="write the corrected coefficients into the unit, store and verify them"),
    Parameter("verify_s", float, 60.0, unit="s", minimum=1.0, maximum=7200.0, doc="raw data per verification position"),
    Parameter("gyro_turn_on_dph", float, 0.0, unit="deg/h", minimum=0.0,
              doc="the unit type's turn-on bias repeatability of each gyro (1 sigma, its datasheet): in the bias u, "
                  "since a new power-on draws a new turn-on bias that no calibration removes (0: not stated)"),
    Parameter("accel_turn_on_ug", float, 0.0, unit="ug", minimum=0.0,
              doc="the unit type's turn-on bias repeatability of each accelerometer (1 sigma, its datasheet), as "
                  "for the gyros"),
    Parameter("limit_gyro_bias_dph", float, 0.05, unit="deg/h", minimum=0.0, doc="limit on each gyro bias"),
    Parameter("limit_accel_bias_ug", float, 100.0, unit="ug", minimum=0.0, doc="limit on each accelerometer bias"),
    Parameter("limit_scale_factor_ppm", float, 100.0, unit="ppm", minimum=0.0,
              doc="limit on each scale-factor error (gyros and accelerometers)"),
    Parameter("limit_misalignment_mrad", float, 0.2, unit="mrad", minimum=0.0,
              doc="limit on each misalignment (gyros and accelerometers)"),
    check=lambda p: _rate_window_s(p),
)

STATION_MEASURED = "station-measured.toml"
"""The station file with the measured installation, written into the record for the lab to review."""

VERIFY_GROUPS = ("gyro.bias", "accel.bias", "accel.gain")
"""What the short static check re-estimates: static positions fix these; gyro gains need rate tests."""

ERRORS = [(Spec(f"max |{label}|", unit, high=limit, section="calibration", figure=figure), key,
           f"{key[:-len(suffix)]}u_{suffix}") for label, key, suffix, unit, limit, figure in (
              ("gyro bias", "gyro_bias_dph", "dph", "deg/h", "limit_gyro_bias_dph", "max_abs_gyro_bias_dph"),
              ("accel bias", "accel_bias_ug", "ug", "ug", "limit_accel_bias_ug", "max_abs_accel_bias_ug"),
              ("gyro scale factor", "gyro_scale_factor_ppm", "ppm", "ppm", "limit_scale_factor_ppm", None),
              ("accel scale factor", "accel_scale_factor_ppm", "ppm", "ppm", "limit_scale_factor_ppm", None),
              ("gyro misalignment", "gyro_misalignment_mrad", "mrad", "mrad", "limit_misalignment_mrad", None),
              ("accel misalignment", "accel_misalignment_mrad", "mrad", "mrad", "limit_misalignment_mrad", None))]
AZIMUTH = Spec("table azimuth offset", "deg", figure="table_azimuth_offset_deg")
WRITE = "write"  # the step that writes the coefficients: on a resume the runner expects the version it wrote


def plan(p: Values) -> list[str]:
    statics = [name for name, *_ in plan_.static_positions(p.headings)]
    rates = [name for name, *_ in plan_.rate_tests(p.rate_deg_s)]
    verify = [f"verify: {name}" for name, *_ in plan_.static_positions(2)] + ["verification"] if p.write else []
    return [*statics, *rates, "estimate", *([WRITE] if p.write else []), *verify]


def run(session: Session, p: Values) -> dict:
    rate_s = _rate_window_s(p)
    for name, outer, middle, inner in plan_.static_positions(p.headings):
        session.step(name, lambda: _static_window(session, (outer, middle, inner), p.static_s, p))
    for name, axis, rate, middle, inner in plan_.rate_tests(p.rate_deg_s):
        session.step(name, lambda: _rate_window(session, axis, rate, middle, inner, rate_s, p))
    station = session.station
    geometry = model.Geometry(station.site, station.installation.euler, station.mount.body_to_platform())
    statics_and_rates = plan(p)[:plan(p).index("estimate")]
    estimate, stored, new = session.step("estimate", lambda: _estimate(session, statics_and_rates, geometry),
                                         repeat=True)
    turn_on = {"gyro": p.gyro_turn_on_dph, "accel": p.accel_turn_on_ug}
    section = {**results.triad_errors(estimate, "gyro", turn_on["gyro"]),
               **results.triad_errors(estimate, "accel", turn_on["accel"]),
               "bias_u_holds": results.bias_u_text(turn_on),
               **results.g_sensitivity(estimate), "chi2": estimate.chi2, "dof": estimate.dof,
               "birge_ratios": estimate.birge_ratios, "coefficients_before": calfile.to_dict(stored),
               "coefficients_computed": calfile.to_dict(new), "written": p.write, "limits": {
                   "gyro_bias_dph": p.limit_gyro_bias_dph, "accel_bias_ug": p.limit_accel_bias_ug,
                   "scale_factor_ppm": p.limit_scale_factor_ppm, "misalignment_mrad": p.limit_misalignment_mrad},
               "windows": len(statics_and_rates),
               "residuals": {"windows": statics_and_rates, "normalized": estimate.residuals.tolist()}}
    _measure(session, section, verified=False, judged=not p.write)
    if p.write:
        section["coefficients_after"] = session.step(WRITE, lambda: _write(session, new))["coefficients"]
        held = {g: estimate.value(g) for g in model.GROUPS if g not in VERIFY_GROUPS and g != "gyro.gain"}
        keys = []
        for name, outer, middle, inner in plan_.static_positions(2):
            keys.append(session.step(f"verify: {name}", lambda: _static_window(session, (outer, middle, inner),
                                                                                 p.verify_s, p))["key"])
        residual = session.step("verification", lambda: fit.estimate(
            [Window.from_dict(session.record.finished[key]["window"]) for key in keys], geometry, VERIFY_GROUPS,
            held), repeat=True)
        checked = {key: value for key, value in {**results.triad_errors(residual, "gyro"),
                                                 **results.triad_errors(residual, "accel")}.items()
                   if not key.startswith(("gyro_scale", "gyro_misalignment"))}
        section["verification"] = {**checked, "windows": len(keys), "estimated": list(VERIFY_GROUPS),
                                   "residuals": {"windows": plan(p)[-len(keys) - 1:-1],
                                                 "normalized": residual.residuals.tolist()}}
        _measure(session, checked, verified=True, judged=True)
    table_section = results.table_section(estimate, geometry)
    session.measure(AZIMUTH, table_section["azimuth_offset_deg"], uncertainty=table_section["azimuth_offset_u_deg"])
    session.record.write_text(STATION_MEASURED, with_installation(
        session.station.source.read_text(), table_section["azimuth_offset_deg"],
        table_section["level_error_deg"][0] * 60.0, table_section["level_error_deg"][1] * 60.0,
        f"measured by the calibration in {session.record.directory.name}: azimuth offset "
        f"{table_section['azimuth_offset_deg']:.4f} ± {table_section['azimuth_offset_u_deg']:.4f} deg (1 sigma)"))
    return {"calibration": section, "table": table_section}


def _static_window(session: Session, angles_deg: tuple[float, float, float], seconds: float, p: Values) -> dict:
    moved = session.move_to(*angles_deg)
    session.wait(p.settle_s)
    raw = session.capture_raw(seconds, p.raw_rate_hz)
    return {"window": Window.from_raw(raw, np.radians(moved.angles_deg)).to_dict()}


def _rate_window(session: Session, axis: str, rate_deg_s: float, middle: float, inner: float, seconds: float,
                 p: Values) -> dict:
    session.move_to(0.0, middle, inner)
    held = np.radians(session.angles_deg())
    commanded = np.radians(session.run_rate(axis, rate_deg_s))
    session.wait(p.settle_s)
    raw = session.capture_raw(seconds, p.raw_rate_hz)
    session.stop(axis)
    return {"window": Window.from_raw(raw, held, commanded, axis).to_dict()}


def _estimate(session: Session, keys: list[str], geometry: model.Geometry) -> tuple:
    estimate = fit.estimate([Window.from_dict(session.record.finished[key]["window"]) for key in keys], geometry)
    stored = session.unit.read_calibration()
    session.ctx.log(f"estimate: chi2/dof {estimate.chi2 / estimate.dof:.2f}, Birge ratios {estimate.birge_ratios}")
    return estimate, stored, coefficients.corrected(stored, estimate)


def _rate_window_s(p: Values) -> float:
    """Whole revolutions in whole raw periods: the Earth rate and gravity average out exactly."""
    seconds = p.revolutions * 360.0 / p.rate_deg_s
    periods = seconds * p.raw_rate_hz
    if abs(periods - round(periods)) > 1e-6:
        raise ConfigError("parameters", "rate_deg_s",
                          f"a rate whose {p.revolutions} revolutions last a whole number of "
                          f"1/{p.raw_rate_hz}-s raw periods ({seconds:g} s do not)", p.rate_deg_s)
    return seconds


def _write(session: Session, new) -> dict:  # noqa: ANN001 - a protocol Calibration
    """Write and store the coefficients, then read them back: what the unit holds is what was written."""
    session.unit.write_calibration(new)
    session.unit.store_calibration()
    back = session.unit.read_calibration()
    written, read = calfile.to_dict(new), calfile.to_dict(back)
    read.pop("version"), written.pop("version")
    if not np.allclose(_flatten(read), _flatten(written), rtol=1e-6, atol=1e-9):
        raise ProcedureError(f"the unit holds other coefficients than were written: {read} != {written}")
    session.ctx.log(f"coefficients written and stored (version {back.version})")
    return {"coefficients": calfile.to_dict(back)}


def _flatten(data) -> list[float]:  # noqa: ANN001 - nested dicts and lists of numbers
    if isinstance(data, (dict, list, tuple)):
        items = [data[key] for key in sorted(data)] if isinstance(data, dict) else data
        return [v for item in items for v in _flatten(item)]
    return [float(data)]


def _measure(session: Session, errors: dict, verified: bool, judged: bool) -> None:
    """Each error (its worst axis) against its limit; after a write, a residual must also be zero within
    3 u + 10 % of the limit. Not ``judged``: the estimate before a write, a figure only."""
    for spec, key, u_key in ERRORS:
        if key not in errors:
            continue  # not re-estimated by the verification (gyro gains need rate tests)
        limit = getattr(session.params, spec.high)
        values, uncertainties = np.abs(np.ravel(errors[key])), np.ravel(errors[u_key])
        if key.endswith("misalignment_mrad"):  # the diagonal is zero by construction (the scale factors): not judged
            off = ~np.eye(3, dtype=bool).ravel()
            values, uncertainties = values[off], uncertainties[off]
        bound = np.minimum(limit, 3.0 * uncertainties + 0.1 * limit) if verified else np.full_like(values, limit)
        worst = int(np.argmax(values - bound))
        if verified:
            spec = dataclasses.replace(spec, name=f"residual {spec.name}", figure=None)
        elif not judged:
            spec = dataclasses.replace(spec, high=None, section=None)
        session.measure(spec, values[worst], uncertainty=uncertainties[worst],
                        **({"high": float(bound[worst])} if judged else {}))
