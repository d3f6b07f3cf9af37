"""Sensor triads: the deterministic error model exactly, and the noise model through the Allan deviation."""

import math

import allantools
import numpy as np
import pytest
from scipy.optimize import least_squares

from bench.physics.earth import DEG_PER_HOUR
from bench.sensors.error_model import TriadErrors
from bench.sensors.noise import FLICKER_FLOOR
from bench.sensors.triad import SensorTriad

DT = 0.01


def test_deterministic_errors_follow_the_ieee_model():
    rng = np.random.default_rng(1)
    errors = TriadErrors(bias=np.array([1e-6, -2e-6, 3e-6]), scale_factor=np.array([1e-4, -2e-4, 3e-4]),
                         misalignment=np.array([[0, 1e-4, -2e-4], [3e-4, 0, 1e-4], [-1e-4, 2e-4, 0]]),
                         g_sensitivity=np.full((3, 3), 1e-7))
    true = rng.normal(0.0, 1e-3, (50, 3))
    force = rng.normal(0.0, 0.1, (50, 3))
    out = SensorTriad(errors, DT, np.random.default_rng(2)).measure(true, force)
    expected = true @ errors.gain.T + errors.bias * DT + force @ errors.g_sensitivity.T
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-18)


def test_turn_on_bias_is_new_at_each_power_on_and_reproducible():
    errors = TriadErrors(bias_repeatability=np.full(3, 1e-6))
    draws = [SensorTriad(errors, DT, np.random.default_rng(seed)).turn_on_bias for seed in range(400)]
    assert np.std(draws, axis=0) == pytest.approx(np.full(3, 1e-6), rel=0.15)
    again = SensorTriad(errors, DT, np.random.default_rng(7)).turn_on_bias
    np.testing.assert_array_equal(again, draws[7])


def test_quantization_adds_noise_but_no_drift():
    step = 1e-6
    triad = SensorTriad(TriadErrors(quantization=step), DT, np.random.default_rng(0))
    true = np.full((10_000, 3), 3.3e-7)
    out = np.concatenate([triad.measure(true[i:i + 1000]) for i in range(0, 10_000, 1000)])
    np.testing.assert_allclose(np.round(out / step), out / step, atol=1e-9)
    assert np.all(np.abs(out.sum(axis=0) - true.sum(axis=0)) <= step * (1 + 1e-9))  # less than one quantum behind


def fit_allan(taus, adev):
    """Least-squares fit of sigma^2 = N^2/tau + (0.664 B)^2 + K^2 tau / 3 on a log scale."""
    def residual(p):
        n, b, k = np.exp(p)
        model = n**2 / taus + (FLICKER_FLOOR * b) ** 2 + k**2 * taus / 3.0
        return 0.5 * np.log(model) - np.log(adev)
    guess = np.log([adev[0] * math.sqrt(taus[0]), adev.min() / FLICKER_FLOOR, adev.min() * 1e-3])
    n, b, k = np.exp(least_squares(residual, guess).x)
    return n, b


def test_allan_deviation_recovers_arw_and_bias_instability():
    arw_deg_rth, instability_dph = 0.002, 0.02
    errors = TriadErrors(white_noise=np.full(3, arw_deg_rth * math.radians(1) / 60),
                         bias_instability=np.full(3, instability_dph * DEG_PER_HOUR))
    triad = SensorTriad(errors, DT, np.random.default_rng(11))
    hours = 12
    rates = np.concatenate([triad.measure(np.zeros((360_000, 3))) for _ in range(hours)]) / DT
    taus = np.logspace(-1, 3.3, 30)
    for axis in range(3):
        tau, adev, _, _ = allantools.oadev(rates[:, axis] / DEG_PER_HOUR, rate=1 / DT, data_type="freq", taus=taus)
        n, b = fit_allan(tau, adev)
        assert n / 60.0 == pytest.approx(arw_deg_rth, rel=0.10)   # N[deg/sqrt(h)] = sigma(1 s)[deg/h] / 60
        assert b == pytest.approx(instability_dph, rel=0.10)


def test_noise_stream_does_not_depend_on_chunking():
    errors = TriadErrors(white_noise=np.full(3, 1e-6), bias_instability=np.full(3, 1e-7),
                         rate_random_walk=np.full(3, 1e-8), quantization=1e-7)
    whole = SensorTriad(errors, DT, np.random.default_rng(4)).measure(np.zeros((600, 3)))
    triad = SensorTriad(errors, DT, np.random.default_rng(4))
    pieces = np.concatenate([triad.measure(np.zeros((n, 3))) for n in (10, 90, 1, 299, 200)])
    np.testing.assert_allclose(pieces, whole, rtol=0, atol=1e-18)
