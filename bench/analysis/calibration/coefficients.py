"""From the errors of a unit's output to the coefficients it should store.

The unit outputs ``out = (I + K0)^-1 (raw - b0)`` with its stored gain I + K0 and bias b0. If the
calibration finds ``out = (I + K) true + b``, then ``raw = (I + K0)(I + K) true + b0 + (I + K0) b``:
the new coefficients compose the old with the estimate, so a unit can be calibrated again and
again, each time from what it outputs. Gyro g-sensitivity has no place in the protocol's
coefficients: it is reported, not written.
"""

from __future__ import annotations

import numpy as np

from bench.analysis.calibration.fit import Estimate
from bench.sgunit.messages import Calibration, TriadCalibration
from bench.sgunit.si import triad_from_si, triad_to_si


def corrected(stored: Calibration, estimate: Estimate) -> Calibration:
    """The coefficients that cancel the estimated errors of a unit that uses ``stored``."""
    return Calibration(_compose(stored.gyro, estimate, "gyro"), _compose(stored.accel, estimate, "accel"),
                       stored.version)


def _compose(triad: TriadCalibration, estimate: Estimate, sensor: str) -> TriadCalibration:
    bias0, scale0, misalignment0 = triad_to_si(triad, sensor)
    gain0 = np.eye(3) + np.diag(scale0) + misalignment0
    gain = gain0 @ (np.eye(3) + estimate.value(f"{sensor}.gain"))
    bias = bias0 + gain0 @ estimate.value(f"{sensor}.bias")
    return triad_from_si(bias, np.diag(gain) - 1.0, gain - np.diag(np.diag(gain)), sensor)
