"""The Allan path against NIST's NBS14 reference values, and the noise-model read-offs on synthetic noise."""

import allantools
import numpy as np
import pytest

from bench.analysis import allan, noise_model

NBS14 = np.array([892, 809, 823, 798, 671, 644, 883, 903, 677], dtype=float)
"""NIST SP 1065's 9-point frequency data set."""


def test_allantools_reproduces_nbs14():
    assert allantools.adev(NBS14, rate=1.0, data_type="freq", taus=[1, 2])[1] == pytest.approx([91.22945, 115.8082], rel=1e-6)
    assert allantools.oadev(NBS14, rate=1.0, data_type="freq", taus=[2])[1] == pytest.approx([85.95287], rel=1e-6)
    assert allantools.mdev(NBS14, rate=1.0, data_type="freq", taus=[2])[1] == pytest.approx([74.78849], rel=1e-6)
    assert allantools.hdev(NBS14, rate=1.0, data_type="freq", taus=[1])[1] == pytest.approx([70.80608], rel=1e-6)


def test_the_wrapper_reproduces_nbs14_and_its_interval_contains_it():
    curve = allan.oadev([NBS14], 1.0, np.array([1, 2]))
    assert curve.tau_s.tolist() == [1.0, 2.0]
    assert curve.adev == pytest.approx([91.22945, 85.95287], rel=1e-6)
    low, high = allan.confidence_interval(curve.adev, allan.edf(curve, [0, 0]))
    assert np.all(low < curve.adev) and np.all(curve.adev < high)


def test_segments_are_pooled_so_a_bias_jump_between_them_does_not_count():
    rng = np.random.default_rng(3)
    first, second = rng.standard_normal(20000), 50.0 + rng.standard_normal(20000)
    pooled = allan.oadev([first, second], 1.0, np.array([1, 16, 256]))
    joined = allan.oadev([np.concatenate([first, second])], 1.0, np.array([1, 16, 256]))
    assert pooled.adev == pytest.approx(1.0 / np.sqrt(pooled.tau_s), rel=0.1)
    assert joined.adev[-1] > 3.0 * pooled.adev[-1]


def test_too_short_a_record_is_refused_clearly():
    with pytest.raises(ValueError, match="too short"):
        allan.oadev([np.ones(5)], 1.0)
    with pytest.raises(ValueError, match="sample period"):
        allan.oadev([np.ones(100)], 0.0)


def synthetic(n: int, dt: float, white: float, instability: float, walk: float, rng: np.random.Generator) -> np.ndarray:
    """Rate samples with ARW ``white`` (rate·√s), bias instability ``instability`` (rate), RRW ``walk`` (rate/√s).

    Flicker is shaped in the frequency domain: one-sided PSD B²/(π f), whose Allan floor is 0.664 B.
    """
    f = np.fft.rfftfreq(n, dt)
    psd = np.zeros_like(f)
    psd[1:] = instability**2 / (np.pi * f[1:])
    spectrum = np.sqrt(n * psd / (2.0 * dt)) * (rng.standard_normal(len(f)) + 1j * rng.standard_normal(len(f)))
    flicker = np.fft.irfft(spectrum / np.sqrt(2.0), n)
    return (white / np.sqrt(dt) * rng.standard_normal(n) + flicker
            + np.cumsum(walk * np.sqrt(dt) * rng.standard_normal(n)))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_fit_recovers_known_arw_bias_instability_and_rate_random_walk(seed):
    white, instability, walk = 1.0, 0.15, 1.2e-3  # ARW meets the floor near 100 s, the floor meets RRW near 2e4 s
    rates = synthetic(2**19, 1.0, white, instability, walk, np.random.default_rng(seed))
    fit = noise_model.fit(allan.oadev([rates], 1.0))
    for (value, u), truth, tolerance in ((fit.n, white, 0.02), (fit.b, instability, 0.08), (fit.k, walk, 0.6)):
        assert abs(value - truth) < tolerance * truth, (value, truth)
        assert abs(value - truth) < 4.0 * u, (value, u, truth)  # the stated uncertainty is not optimistic
    assert fit.q[0] < 0.05  # no quantization was put in


def test_the_fitted_model_follows_the_classic_read_offs():
    rng = np.random.default_rng(7)
    rates = 0.5 * rng.standard_normal(2**16)  # white only: N = σ(1 s) on the -1/2 line
    fit = noise_model.fit(allan.oadev([rates], 1.0))
    assert fit.n[0] == pytest.approx(0.5, rel=0.02)
    assert np.sqrt(fit.avar(np.array([1.0])))[0] == pytest.approx(0.5, rel=0.02)
    assert noise_model.FLICKER_FLOOR == pytest.approx(0.664, abs=5e-4)
