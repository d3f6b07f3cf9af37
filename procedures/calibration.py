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

import math

import numpy as np

from bench.analysis.calibration import coefficients, fit, model, plan, results
from bench.analysis.calibration.windows import Window
from bench.campaign.session import Session
from bench.config import ConfigError
from bench.engine.parameters import Parameter, Parameters
from bench.sgunit import calfile
from bench.station.measured import with_installation

REQUIRES = {"raw_data", "calibration"}  # capabilities of the unit (bench/units); refused before the table moves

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
    Parameter("limit_gyro_bias_dph", float, 0.05, unit="deg/h", minimum=0.0),
    Parameter("limit_accel_bias_ug", float, 100.0, unit="ug", minimum=0.0),
    Parameter("limit_scale_factor_ppm", float, 100.0, unit="ppm", minimum=0.0),
    Parameter("limit_misalignment_mrad", float, 0.2, unit="mrad", minimum=0.0),
)

STATION_MEASURED = "station-measured.toml"
"""The station file with the measured installation, written into the record for the lab to review."""

VERIFY_GROUPS = ("gyro.bias", "accel.bias", "accel.gain")
"""What the short static check re-estimates: static positions fix these; gyro gains need rate tests."""


def run(session: Session, p: dict) -> dict:
    ctx, table, record = session.ctx, session.table, session.record
    rate_s = _rate_window_s(session, p)
    statics, rates = plan.static_positions(p["headings"]), plan.rate_tests(p["rate_deg_s"])
    verifications = plan.static_positions(2) if p["write"] else []
    ctx.plan(len(statics) + len(rates) + 1 + (1 + len(verifications) if p["write"] else 0))
    for name, outer, middle, inner in statics:
        if name not in record.finished:
            with ctx.step(name):
                _static_window(session, name, (outer, middle, inner), p["static_s"], p)
    for name, axis, rate, middle, inner in rates:
        if name not in record.finished:
            with ctx.step(name):
                table.move_to(outer=0.0, middle=math.radians(middle), inner=math.radians(inner))
                held = table.read().angles
                commanded = _commanded_rate(session, axis, rate)
                table.run_rate(axis, commanded)
                session.wait(p["settle_s"])
                raw = session.capture_raw(rate_s, p["raw_rate_hz"])
                table.stop(axis)
                record.add(name, {"window": Window.from_raw(raw, held, commanded, axis).to_dict()})
    geometry = _geometry(session)
    with ctx.step("estimate"):
        windows = [Window.from_dict(record.finished[name]["window"]) for name, *_ in statics + rates]
        estimate = fit.estimate(windows, geometry)
        stored = session.unit.read_calibration()
        new = coefficients.corrected(stored, estimate)
        ctx.log(f"estimate: chi2/dof {estimate.chi2 / estimate.dof:.2f}, Birge ratios {estimate.birge_ratios}")
    section = {**results.triad_errors(estimate, "gyro"), **results.triad_errors(estimate, "accel"),
               **results.g_sensitivity(estimate), "chi2": estimate.chi2, "dof": estimate.dof,
               "birge_ratios": estimate.birge_ratios, "coefficients_before": calfile.to_dict(stored),
               "coefficients_computed": calfile.to_dict(new), "written": False, "limits": _limits(p),
               "windows": len(windows)}
    checked = section
    if p["write"]:
        section["coefficients_after"] = _write(session, new)
        section["written"] = True
        held = {g: estimate.value(g) for g in model.GROUPS if g not in VERIFY_GROUPS and g != "gyro.gain"}
        for name, outer, middle, inner in verifications:
            key = f"verify: {name}"
            if key not in record.finished:
                with ctx.step(key):
                    _static_window(session, key, (outer, middle, inner), p["verify_s"], p)
        residual = fit.estimate([Window.from_dict(record.finished[f"verify: {name}"]["window"])
                                 for name, *_ in verifications], geometry, VERIFY_GROUPS, held)
        checked = {key: value for key, value in {**results.triad_errors(residual, "gyro"),
                                                 **results.triad_errors(residual, "accel")}.items()
                   if not key.startswith(("gyro_scale", "gyro_misalignment"))}
        section["verification"] = {**checked, "windows": len(verifications), "estimated": list(VERIFY_GROUPS)}
    failures = _check(session, checked, p, verified=p["write"])
    section["verdict"] = "FAIL" if failures else "PASS"
    section["failures"] = failures
    table_section = results.table_section(estimate, geometry)
    record.write_text(STATION_MEASURED, with_installation(
        session.station.source.read_text(), table_section["azimuth_offset_deg"],
        table_section["level_error_deg"][0] * 60.0, table_section["level_error_deg"][1] * 60.0,
        f"measured by the calibration in {record.directory.name}: azimuth offset "
        f"{table_section['azimuth_offset_deg']:.4f} ± {table_section['azimuth_offset_u_deg']:.4f} deg (1 sigma)"))
    return {"calibration": section, "table": table_section}


def _static_window(session: Session, key: str, angles_deg: tuple[float, float, float], seconds: float,
                   p: dict) -> None:
    outer, middle, inner = (math.radians(a) for a in angles_deg)
    moved = session.table.move_to(outer=outer, middle=middle, inner=inner)
    session.wait(p["settle_s"])
    raw = session.capture_raw(seconds, p["raw_rate_hz"])
    session.record.add(key, {"window": Window.from_raw(raw, moved.angles).to_dict()})


def _rate_window_s(session: Session, p: dict) -> float:
    """Whole revolutions in whole raw periods: the Earth rate and gravity average out exactly."""
    seconds = p["revolutions"] * 360.0 / p["rate_deg_s"]
    periods = seconds * p["raw_rate_hz"]
    if abs(periods - round(periods)) > 1e-6:
        raise ConfigError("parameters", "rate_deg_s",
                          f"a rate whose {p['revolutions']} revolutions last a whole number of "
                          f"1/{p['raw_rate_hz']}-s raw periods ({seconds:g} s do not)", p["rate_deg_s"])
    return seconds


def _commanded_rate(session: Session, axis: str, rate_deg_s: float) -> float:
    """The rate the drive runs: a whole number of encoder counts per second (rad/s)."""
    per_count = session.station.turntable.axes[axis].rad_per_count
    return round(math.radians(rate_deg_s) / per_count) * per_count


def _geometry(session: Session) -> model.Geometry:
    station = session.station
    return model.Geometry(station.site, station.installation.euler, station.mount.body_to_platform())


def _write(session: Session, new) -> dict:  # noqa: ANN001 - a protocol Calibration
    """Write and store the coefficients, then read them back: what the unit holds is what was written."""
    if "write" in session.record.finished:
        return session.record.finished["write"]["coefficients"]
    with session.ctx.step("write and store the coefficients"):
        session.unit.write_calibration(new)
        session.unit.store_calibration()
        back = session.unit.read_calibration()
        written, read = calfile.to_dict(new), calfile.to_dict(back)
        read.pop("version"), written.pop("version")
        if not np.allclose(_flatten(read), _flatten(written), rtol=1e-6, atol=1e-9):
            raise RuntimeError(f"the unit holds other coefficients than were written: {read} != {written}")
        session.record.add("write", {"coefficients": calfile.to_dict(back)})
        session.ctx.log(f"coefficients written and stored (version {back.version})")
    return calfile.to_dict(back)


def _flatten(data) -> list[float]:  # noqa: ANN001 - nested dicts and lists of numbers
    if isinstance(data, dict):
        return [v for key in sorted(data) for v in _flatten(data[key])]
    if isinstance(data, (list, tuple)):
        return [v for item in data for v in _flatten(item)]
    return [float(data)]


def _limits(p: dict) -> dict[str, float]:
    return {"gyro_bias_dph": p["limit_gyro_bias_dph"], "accel_bias_ug": p["limit_accel_bias_ug"],
            "scale_factor_ppm": p["limit_scale_factor_ppm"], "misalignment_mrad": p["limit_misalignment_mrad"]}


def _check(session: Session, errors: dict, p: dict, verified: bool) -> list[str]:
    """Each error against its limit; after a write, a residual must also be zero within 3 u + 10 % of the limit."""
    failures = []
    rows = [("gyro bias", "gyro_bias_dph", "gyro_bias_u_dph", p["limit_gyro_bias_dph"], "deg/h"),
            ("accel bias", "accel_bias_ug", "accel_bias_u_ug", p["limit_accel_bias_ug"], "ug"),
            ("gyro scale factor", "gyro_scale_factor_ppm", "gyro_scale_factor_u_ppm", p["limit_scale_factor_ppm"], "ppm"),
            ("accel scale factor", "accel_scale_factor_ppm", "accel_scale_factor_u_ppm", p["limit_scale_factor_ppm"],
             "ppm"),
            ("gyro misalignment", "gyro_misalignment_mrad", "gyro_misalignment_u_mrad", p["limit_misalignment_mrad"],
             "mrad"),
            ("accel misalignment", "accel_misalignment_mrad", "accel_misalignment_u_mrad",
             p["limit_misalignment_mrad"], "mrad")]
    for label, key, u_key, limit, unit in rows:
        if key not in errors:
            continue  # not re-estimated by the verification (gyro gains need rate tests)
        values, uncertainties = np.abs(np.ravel(errors[key])), np.ravel(errors[u_key])
        bound = np.minimum(limit, 3.0 * uncertainties + 0.1 * limit) if verified else np.full_like(values, limit)
        worst = int(np.argmax(values - bound))
        prefix = "residual " if verified else ""
        session.ctx.measure(f"{prefix}max |{label}|", float(values.max()), unit, high=float(bound[worst]))
        if values[worst] > bound[worst]:
            failures.append(f"{prefix}{label} {values[worst]:.4g} {unit} exceeds {bound[worst]:.4g} {unit}")
    return failures

