"""The held flicker bank: its Allan deviation, computed exactly, is the every-sample bank's.

A process of correlation time T updated every M samples (A = a^M, a = exp(-dt/T)) and held in
between has, averaged over the phase of its updates, the autocovariance
R(qM + r) = sigma^2 [(M - r)/M A^q + r/M A^(q+1)]; updated every sample it is sigma^2 a^k. The
Allan variance of m-sample averages of a stationary sequence is Var(mean) - Cov(two adjacent means),
both sums over R, so the two banks are compared without a realization's scatter.
"""

import numpy as np
import pytest

from bench.sensors.noise import HOLD_FRACTION, flicker_bank, flicker_holds
from bench.sensors.reference import FlickerNoise

DT = 0.01


def held_autocovariance(lags: np.ndarray, time: float, hold: int) -> np.ndarray:
    """R(k) of a unit-variance Gauss-Markov process updated every ``hold`` samples and held in between."""
    q, r = np.divmod(lags, hold)
    big_a = np.exp(-hold * DT / time)
    return (hold - r) / hold * big_a**q + r / hold * big_a ** (q + 1)


def allan_variance(autocovariance: np.ndarray, samples: np.ndarray) -> np.ndarray:
    """AVAR of ``samples``-sample averages from R(0..2 max - 1), by cumulative sums of R and k R."""
    k = np.arange(len(autocovariance))
    s0, s1 = np.cumsum(autocovariance), np.cumsum(k * autocovariance)
    m = samples
    var = (m * autocovariance[0] + 2.0 * (m * (s0[m - 1] - s0[0]) - (s1[m - 1] - s1[0]))) / m**2
    cov = (s1[m] - s1[0] + 2.0 * m * (s0[2 * m - 1] - s0[m]) - (s1[2 * m - 1] - s1[m])) / m**2
    return var - cov


def bank_adev(band: tuple[float, float], samples: np.ndarray, held: bool) -> np.ndarray:
    times, variances = flicker_bank(band)
    holds = flicker_holds(times, DT) if held else np.ones(len(times), dtype=np.int64)
    lags = np.arange(2 * samples.max())
    avar = sum(v * allan_variance(held_autocovariance(lags, t, h), samples)
               for t, v, h in zip(times, variances, holds))
    return np.sqrt(avar)


@pytest.mark.parametrize("band", [(1.0, 1e4), (1.0, 1e5)])
def test_the_hold_leaves_the_allan_deviation_within_2e_4_of_itself(band):
    samples = np.unique(np.round(np.logspace(1, 5.5, 40)).astype(np.int64))  # tau 0.1 s to 3160 s
    held, every = bank_adev(band, samples, True), bank_adev(band, samples, False)
    assert np.max(np.abs(held / every - 1.0)) < 2e-4
    assert np.all(np.abs(every[samples * DT >= band[0]] - 1.0) < 0.01)  # the flat floor the bank is fitted to


def test_a_longer_hold_would_show_in_the_allan_deviation():
    """The comparison above can fail: holding each process for a tenth of its correlation time does."""
    times, variances = flicker_bank((1.0, 1e4))
    samples = np.unique(np.round(np.logspace(1, 5.5, 40)).astype(np.int64))
    lags = np.arange(2 * samples.max())
    long_holds = np.maximum(1, np.floor(0.1 * times / DT)).astype(np.int64)
    held = np.sqrt(sum(v * allan_variance(held_autocovariance(lags, t, h), samples)
                       for t, v, h in zip(times, variances, long_holds)))
    assert np.max(np.abs(held / bank_adev((1.0, 1e4), samples, False) - 1.0)) > 5e-4


def test_fast_processes_update_every_sample_and_slow_ones_hold():
    times, _ = flicker_bank((1.0, 1e4))
    holds = flicker_holds(times, DT)
    assert holds[0] == 1 and np.all(np.diff(holds) >= 0)
    assert np.all(holds * DT <= HOLD_FRACTION * times + DT)


def test_the_reference_bank_changes_only_at_each_process_s_updates():
    noise = FlickerNoise(np.full(3, 1e-6), (1.0, 1e4), DT, np.random.default_rng(3))
    changes = np.any(np.diff(noise.sample(50_000), axis=0) != 0.0, axis=1)
    assert changes.all()  # the fastest process moves at every sample
    slowest, hold = noise.state.copy(), noise.hold
    noise.sample(int(hold[-1]) - noise.samples)  # up to the slowest process's next update, not past it
    np.testing.assert_array_equal(noise.state[-1], slowest[-1])
    noise.sample(1)
    assert np.all(noise.state[-1] != slowest[-1])
