"""The IEEE 952 noise model fitted to a whole Allan curve, and the read-offs it gives.

σ²(τ) = 3Q²/τ² + N²/τ + (2 ln 2/π) B² + K² τ/3, with σ in a rate unit and τ in seconds:
quantization Q, angle (velocity) random walk N, bias instability B, rate random walk K.
Fitting every τ at once by weighted least squares is more robust than reading single points
off slope lines: each term is taken from where it dominates, weighted by how well that part of
the curve is known. The weights are the Allan variance's own scatter, σ²·√(2/edf), with the
model's σ² (not the measured one, which would bias the fit low) and Greenhall's edf for the
noise type the model says dominates at each τ; a few rounds make weights and fit agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import nnls

from bench.analysis.allan import AllanCurve, edf

FLICKER_FLOOR = math.sqrt(2.0 * math.log(2.0) / math.pi)
"""σ of flicker noise per unit bias instability B (0.664, IEEE 952)."""

TERMS = ("quantization", "random_walk", "bias_instability", "rate_random_walk")
_ALPHAS = np.array([2, 0, -1, -2])
"""Rate-PSD exponent of each term, which picks Greenhall's edf where it dominates."""
ROUNDS = 4
CORRELATION_INFLATION = 2.0
"""Factor on the fit's standard uncertainties. Overlapping estimates at neighbouring τ share
data, which the least-squares covariance ignores: on synthetic records of known noise it
understates the seed-to-seed scatter of N by up to 1.1×, of B by 1.1–1.7× and of K by 0.7–2.2×
(docs/noise.md). 2 keeps the stated uncertainty from being optimistic."""


def basis(tau_s: np.ndarray) -> np.ndarray:
    """(n, 4) columns τ⁻², τ⁻¹, 1, τ: the Allan variance is linear in 3Q², N², F², K²/3."""
    tau = np.asarray(tau_s, dtype=float)
    return np.column_stack([tau**-2, tau**-1, np.ones_like(tau), tau])


@dataclass(frozen=True)
class NoiseFit:
    """Fitted coefficients of the Allan variance model with their standard uncertainties.

    ``q``, ``n``, ``b``, ``k`` are Q (rate·s), N (rate·√s), B (rate), K (rate/√s) in the
    curve's rate unit, each with its standard uncertainty from the fit's covariance (times
    CORRELATION_INFLATION).
    """

    coefficients: np.ndarray
    covariance: np.ndarray
    edf: np.ndarray
    """Degrees of freedom of each point of the curve, for the noise type dominant there."""

    def _term(self, i: int, scale: float) -> tuple[float, float]:
        """sqrt(c·scale) and its propagated uncertainty (at a zero coefficient: the 1σ upper bound)."""
        c, u = float(self.coefficients[i]), math.sqrt(max(float(self.covariance[i, i]), 0.0))
        value = math.sqrt(c * scale)
        return value, (u * scale / (2.0 * value) if value > 0.0 else math.sqrt(u * scale))

    @property
    def q(self) -> tuple[float, float]:
        return self._term(0, 1.0 / 3.0)

    @property
    def n(self) -> tuple[float, float]:
        return self._term(1, 1.0)

    @property
    def b(self) -> tuple[float, float]:
        value, u = self._term(2, 1.0)
        return value / FLICKER_FLOOR, u / FLICKER_FLOOR

    @property
    def k(self) -> tuple[float, float]:
        return self._term(3, 3.0)

    def avar(self, tau_s: np.ndarray) -> np.ndarray:
        return basis(tau_s) @ self.coefficients


def fit(curve: AllanCurve) -> NoiseFit:
    """Weighted non-negative least squares of the model to the Allan variance of ``curve``."""
    if len(curve.tau_s) < len(TERMS):
        raise ValueError(f"{len(curve.tau_s)} Allan points cannot fix the {len(TERMS)} noise terms")
    design = basis(curve.tau_s)
    measured = curve.avar
    scale = np.maximum(measured, np.finfo(float).tiny)  # first round: the measured curve stands in for the model
    alpha = np.zeros(len(measured), dtype=int)
    for _ in range(ROUNDS):
        dof = edf(curve, alpha)
        sigma = scale * np.sqrt(2.0 / dof)
        coefficients, _ = nnls(design / sigma[:, None], measured / sigma)
        model = design @ coefficients
        scale = np.maximum(model, 1e-12 * measured.max())
        alpha = _ALPHAS[np.argmax(design * coefficients, axis=1)]
    weighted = design / sigma[:, None]
    covariance = np.linalg.pinv(weighted.T @ weighted) * CORRELATION_INFLATION**2
    return NoiseFit(coefficients, covariance, dof)
