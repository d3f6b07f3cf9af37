"""The seed paper's first-order error equations, in the project's conventions.

Conventions: NED, heading clockwise; every error is output minus truth; the errors of the
modelled frame are the small rotation delta with C_nb(computed) = (I + [delta x]) C_nb(true).
The paper's frames (zeta1 north, zeta2 up, zeta3 east; its Psi counter-clockwise) map as
Psi_paper = -heading, Delta W_zeta1 = b_N, Delta W_zeta3 = b_E, Delta omega_zeta3 = eps_E,
alpha_zeta = -delta_N, chi_zeta = -delta_E (docs/conventions.md). Where the printed formulas
differ from these, docs/gyrocompass.md shows with numbers which one the simulation obeys.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from bench.physics.earth import EARTH_RADIUS, EARTH_RATE, earth_rate_ned, specific_force_ned
from bench.sensors.error_model import TriadErrors


@dataclass(frozen=True)
class AttitudeErrors:
    """Heading, pitch and roll errors, rad."""

    heading: float
    pitch: float
    roll: float


def effective_errors(gyro: TriadErrors, accel: TriadErrors, attitude: Rotation, latitude: float,
                     gravity: float, gyro_turn_on: np.ndarray | None = None,
                     accel_turn_on: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Constant instrument errors at rest projected on NED: gyro drift (rad/s), accelerometer bias (m/s^2).

    Bias, scale factor, misalignment and g-sensitivity all act as a constant error when the
    true rate and specific force are the Earth rate and gravity at a fixed attitude.
    """
    c_bn = attitude.inv()
    rate_b = c_bn.apply(earth_rate_ned(latitude))
    force_b = c_bn.apply(specific_force_ned(gravity))
    drift_b = (gyro.gain - np.eye(3)) @ rate_b + gyro.bias + gyro.g_sensitivity @ force_b
    bias_b = (accel.gain - np.eye(3)) @ force_b + accel.bias
    if gyro_turn_on is not None:
        drift_b = drift_b + gyro_turn_on
    if accel_turn_on is not None:
        bias_b = bias_b + accel_turn_on
    return attitude.apply(drift_b), attitude.apply(bias_b)


def level_errors(accel_bias_ned: np.ndarray, gravity: float) -> tuple[float, float]:
    """(delta_N, delta_E) of a frame levelled by nulling the horizontal specific force."""
    return -accel_bias_ned[1] / gravity, accel_bias_ned[0] / gravity


def initial_alignment(heading: float, pitch: float, drift_ned: np.ndarray, accel_bias_ned: np.ndarray,
                      latitude: float, gravity: float) -> AttitudeErrors:
    """Errors of the trigonometric alignment (the paper's Delta Psi, Delta theta, Delta gamma).

    heading error = -eps_E / (U cos phi) + b_E tan(phi) / g + tan(theta) (b_N sin psi - b_E cos psi) / g
    The printed paper carries an extra tan(phi) on its Delta W_zeta1 term; the simulation
    refutes it (docs/gyrocompass.md).
    """
    b_n, b_e = accel_bias_ned[0], accel_bias_ned[1]
    delta_n, delta_e = level_errors(accel_bias_ned, gravity)
    azimuth = -(drift_ned[1] + delta_n * EARTH_RATE * math.sin(latitude)) / (EARTH_RATE * math.cos(latitude))
    return AttitudeErrors(
        heading=azimuth + math.tan(pitch) * (math.cos(heading) * delta_n + math.sin(heading) * delta_e),
        pitch=(b_n * math.cos(heading) + b_e * math.sin(heading)) / gravity,
        roll=-(b_e * math.cos(heading) - b_n * math.sin(heading)) / (gravity * math.cos(pitch)),
    )


def latitude_error(drift_ned: np.ndarray, accel_bias_ned: np.ndarray, latitude: float, gravity: float) -> float:
    """Error of the latitude from the angle between the sensed Earth rate and the vertical."""
    return (-(drift_ned[2] * math.cos(latitude) + drift_ned[0] * math.sin(latitude)) / EARTH_RATE
            + accel_bias_ned[0] / gravity)


def operational_heading(heading: float, pitch: float, latitude: float, drift_ned: np.ndarray,
                        level: tuple[float, float], level_rate: tuple[float, float] = (0.0, 0.0),
                        velocity: tuple[float, float] = (0.0, 0.0)) -> float:
    """Heading error of the operational mode (the paper's Delta Psi_K equation, read as the total).

    The correction rates equal the geographic frame's horizontal rate Omega plus the drift,
    the tilt coupling of its vertical part and the tilt rate; the direction error of that
    vector is the frame's azimuth error, and a tilted frame adds tan(theta) terms at pitch.
    ``level`` is (delta_N, delta_E) of the modelled frame, ``velocity`` (v_N, v_E) in m/s.
    """
    v_n, v_e = velocity
    delta_n, delta_e = level
    rate_n, rate_e = level_rate
    omega_n = EARTH_RATE * math.cos(latitude) + v_e / EARTH_RADIUS
    omega_e = -v_n / EARTH_RADIUS
    omega_d = -EARTH_RATE * math.sin(latitude) - v_e * math.tan(latitude) / EARTH_RADIUS
    error_n = drift_ned[0] + delta_e * omega_d - rate_n
    error_e = drift_ned[1] - delta_n * omega_d - rate_e
    azimuth = -(omega_n * error_e - omega_e * error_n) / (omega_n**2 + omega_e**2)
    return azimuth + math.tan(pitch) * (math.cos(heading) * delta_n + math.sin(heading) * delta_e)


def frame_azimuth_rate(drift_ned: np.ndarray, accel_bias_ned: np.ndarray, latitude: float, gravity: float) -> float:
    """Drift (rad/s) of the free horizon frame's azimuth from north on a base at rest.

    The vertical correction U sin(phi_hat) uses the estimated latitude, and the gyros' vertical
    drift turns the modelled frame: r = -eps_D - U cos(phi) d_phi.
    """
    d_phi = latitude_error(drift_ned, accel_bias_ned, latitude, gravity)
    return -drift_ned[2] - EARTH_RATE * math.cos(latitude) * d_phi


def operational_steady_state(heading: float, pitch: float, drift_ned: np.ndarray, accel_bias_ned: np.ndarray,
                             latitude: float, gravity: float, k1_over_k3: float,
                             moving_average: float) -> AttitudeErrors:
    """Heading, pitch, roll errors of the operational mode at rest, the frame's azimuth drift included.

    A frame turning at r makes the horizontal Earth rate rotate in it; the level loop's integral
    then lags by a constant tilt delta = -(k1/k3) U cos(phi) r / w_s^2 (about the frame's y axis),
    and the moving average of the correction rates lags by half its length: -r T/2 of heading.
    Both are first order in the instrument errors and absent from the paper's static formula.
    """
    rate = frame_azimuth_rate(drift_ned, accel_bias_ned, latitude, gravity)
    delta_n, delta_e = level_errors(accel_bias_ned, gravity)
    schuler_sq = gravity / EARTH_RADIUS
    delta_e += -k1_over_k3 * EARTH_RATE * math.cos(latitude) * rate / schuler_sq
    azimuth = operational_heading(heading, pitch, latitude, drift_ned, (delta_n, delta_e))
    # the tilt rotates with the frame, whose azimuth is near zero: delta_E rad about east
    pitch_error = -math.sin(heading) * delta_n + math.cos(heading) * delta_e
    roll_error = (math.cos(heading) * delta_n + math.sin(heading) * delta_e) / math.cos(pitch)
    return AttitudeErrors(heading=azimuth - rate * moving_average / 2.0, pitch=pitch_error, roll=roll_error)
