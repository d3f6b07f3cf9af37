"""Instrument errors from the attitude errors alone, end to end through the simulated station.

Units without noise or turn-on repeatability, realign mode on the coarse plan: what the inversion
recovers is compared with the unit file. What still varies from run to run is the simulated table's
position noise (0.3 arcsec), at the µg level.
"""

import numpy as np
from scipy.spatial.transform import Rotation

from bench.analysis import error_inversion as ei
from bench.gyrocompass import error_equations as ee
from bench.physics.earth import DEG_PER_HOUR, MICRO_G
from bench.sim.unit.definition import load_unit
from tests.campaign.test_acceptance import COARSE, STATION, campaign

UNITS = np.array([DEG_PER_HOUR] * 3 + [MICRO_G] * 3)
BIAS_ONLY = ('[unit]\nserial = "CONST-BIAS"\n[gyro]\nbias_dph = [0.03, -0.04, 0.02]\n'
             '[accel]\nbias_ug = [80.0, -60.0, 50.0]\n')
DEGRADED = """[unit]
serial = "CONST-DEGRADED"
[gyro]
bias_dph = [0.25, -0.30, 0.20]
scale_factor_ppm = [400.0, -300.0, 350.0]
misalignment_mrad = [[0.0, 0.8, -0.5], [-0.6, 0.0, 0.7], [0.5, -0.9, 0.0]]
g_sensitivity_dph_per_g = [[0.01, 0.0, 0.0], [0.0, -0.01, 0.0], [0.0, 0.0, 0.02]]
[accel]
bias_ug = [600.0, -500.0, 400.0]
scale_factor_ppm = [500.0, -400.0, 300.0]
misalignment_mrad = [[0.0, 0.6, 0.4], [-0.5, 0.0, 0.5], [0.3, -0.6, 0.0]]
"""
"""sim-degraded.toml's fixed errors (plus a g-sensitivity) without its noise and repeatability."""


def realign(tmp_path, text: str) -> tuple[dict, object]:
    unit_file = tmp_path / "unit.toml"
    unit_file.write_text(text)
    _, results = campaign(tmp_path, "static_characteristic", "--sim-unit", str(unit_file), *COARSE,
                          "--param", "mode=realign", "--param", "dwell_s=0")
    return results["error_inversion"], load_unit(unit_file)


def recovered(section: dict) -> tuple[np.ndarray, np.ndarray]:
    """(estimate, σ) in °/h and µg."""
    return (np.array(section["gyro_drift_dph"] + section["accel_bias_ug"]),
            np.array(section["gyro_drift_u_dph"] + section["accel_bias_u_ug"]))


def test_a_bias_only_unit_gives_its_biases_back(tmp_path):
    section, definition = realign(tmp_path, BIAS_ONLY)
    estimate, sigma = recovered(section)
    truth = np.concatenate([definition.gyro.bias, definition.accel.bias]) / UNITS
    assert section["rank"] == 6 and section["unobservable"] == [] and "verdict" not in section
    error = np.abs(estimate - truth)
    assert np.all(error[:3] < 3.0 * sigma[:3]) and np.all(error[:3] < 0.001), (estimate, truth, sigma)  # °/h
    # µg: the table's reference noise (0.3 arcsec = 1.5 µg, and settling creep) differs from position to
    # position and from run to run; seven positions' residuals understate it (up to 3.4σ seen, 1.5 µg)
    assert np.all(error[3:] < np.maximum(3.0 * sigma[3:], 3.0)), (estimate, truth, sigma)


def test_scale_factor_and_misalignment_show_as_their_constant_share(tmp_path):
    section, definition = realign(tmp_path, DEGRADED)
    estimate, sigma = recovered(section)
    file_bias = np.concatenate([definition.gyro.bias, definition.accel.bias]) / UNITS
    assert np.all(np.abs(estimate - file_bias) < 3.0 * sigma), (estimate, file_bias, sigma)
    # what the inversion can see: the constant fit of the equations fed the full effective errors at rest
    latitude, gravity = STATION.site.latitude, STATION.site.gravity
    rows = section["positions"]
    attitudes = [Rotation.from_euler("ZYX", np.radians([r["outer_deg"], r["middle_deg"], r["inner_deg"]]))
                 for r in rows]
    model = ei.ErrorModel.for_unit("realign", STATION.site)
    predicted = []
    for attitude in attitudes:
        heading, pitch, _ = attitude.as_euler("ZYX")
        drift, bias = ee.effective_errors(definition.gyro, definition.accel, attitude, latitude, gravity)
        e = ee.initial_alignment(heading, pitch, drift, bias, latitude, gravity)
        predicted.append([e.heading, e.pitch, e.roll])
    visible = ei.invert(model, attitudes, np.array(predicted)).estimate / UNITS
    assert np.all(np.abs(estimate - visible) < sigma), (estimate, visible, sigma)
    # the accelerometer's misalignment and scale factor do not look constant: the level residuals say so
    assert section["rms_residual_deg"]["pitch"] > 0.005 and section["rms_residual_deg"]["roll"] > 0.005
    html = (tmp_path / "record" / "report.html").read_text()
    own = html[html.index("Instrument errors from the attitude errors"):html.index("Conformity statement")]
    assert "<svg" in own and f"{estimate[0]:.4f} ± {sigma[0]:.4f}" in own
