"""Weighted least squares of the calibration model on scipy, with the covariance of every estimate.

Each window's mean is weighted by its own noise-implied uncertainty, so the covariance
(J^T W J)^-1 is what the noise and the test's durations imply; the chi-square of the residuals
says whether the model explains the data to that noise (a table that crept, an unmodelled error).
Groups not estimated are held at given values (zero unless stated): a short verification check
estimates the biases only, with the gains just written held at zero.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import stats
from scipy.optimize import least_squares

from bench.analysis.calibration import model
from bench.analysis.calibration.windows import Window
from bench.errors import ProcedureError

SIGMA_FLOOR_RATE = 1e-10
"""rad/s (2e-5 deg/h): the least uncertainty a window mean is given, so a noise-free simulated unit
still has finite weights."""
SIGMA_FLOOR_FORCE = 1e-7
"""m/s^2 (0.01 micro-g)."""
EXCESS_SCATTER_RISK = 0.01
"""Chance that white noise alone makes a group's sigmas be scaled (see _birge_ratios)."""


class NotObservable(ProcedureError, ValueError):
    """The windows do not determine some parameters; names them."""


@dataclass(frozen=True)
class Estimate:
    theta: np.ndarray
    """Full parameter vector (SI), held groups at their given values."""
    covariance: np.ndarray
    """Full covariance; zero rows and columns for held groups."""
    free: tuple[str, ...]
    chi2: float
    dof: int
    residuals: np.ndarray = field(repr=False)
    """(n, 6) gyro then accelerometer residuals in units of their (scaled) sigma."""
    birge_ratios: dict[str, float] = field(default_factory=dict)
    """Factors on the window sigmas per sensor and kind of window, e.g. "gyro rate" (see _birge_ratios)."""

    @property
    def sigma(self) -> np.ndarray:
        return np.sqrt(np.diag(self.covariance))

    def value(self, group: str) -> np.ndarray:
        return model.split(self.theta)[group]

    def uncertainty(self, group: str) -> np.ndarray:
        return model.split(self.sigma)[group]

    def correlation(self, a: str, b: str) -> float:
        i, j = model.NAMES.index(a), model.NAMES.index(b)
        return float(self.covariance[i, j] / np.sqrt(self.covariance[i, i] * self.covariance[j, j]))


def estimate(windows: list[Window], geometry: model.Geometry, free: tuple[str, ...] = tuple(model.GROUPS),
             held: dict[str, np.ndarray] | None = None) -> Estimate:
    """Fit the ``free`` groups to the windows' means; raise NotObservable if the windows cannot fix them."""
    unknown = [g for g in free if g not in model.GROUPS] + [g for g in (held or {}) if g not in model.GROUPS]
    if unknown:
        raise ValueError(f"unknown parameter groups {unknown} (known: {', '.join(model.GROUPS)})")
    start = np.zeros(model.SIZE)
    for group, value in (held or {}).items():
        start[model.SLICES[group]] = np.asarray(value, float).ravel()
    index_groups = [g for g in model.GROUPS if g in free]
    index = np.concatenate([np.arange(model.SIZE)[model.SLICES[g]] for g in index_groups])
    observed = np.hstack([np.array([w.mean_rate for w in windows]), np.array([w.mean_force for w in windows])])
    sigma = np.hstack([np.maximum([w.sigma_rate for w in windows], SIGMA_FLOOR_RATE),
                       np.maximum([w.sigma_force for w in windows], SIGMA_FLOOR_FORCE)])

    first = _solve(windows, geometry, start, index, observed, sigma)
    scale = _birge_ratios(first[2], index_groups, windows)
    theta, covariance, r = _solve(windows, geometry, start, index, observed, sigma * scale)
    is_rate = np.array([w.is_rate for w in windows])
    ratios = {f"{sensor} {kind}": float(scale[rows, column].max())
              for kind, rows in (("static", ~is_rate), ("rate", is_rate)) if rows.any()
              for sensor, column in (("gyro", 0), ("accel", 3))}
    return Estimate(theta, covariance, tuple(index_groups), float(r @ r), r.size - index.size,
                    r.reshape(len(windows), 6), ratios)


def _solve(windows: list[Window], geometry: model.Geometry, start: np.ndarray, index: np.ndarray,
           observed: np.ndarray, sigma: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(theta, covariance, normalized residuals) of one weighted fit."""

    def theta_of(x: np.ndarray) -> np.ndarray:
        theta = start.copy()
        theta[index] = x
        return theta

    def residuals(x: np.ndarray) -> np.ndarray:
        rates, forces = model.predict(theta_of(x), windows, geometry)
        return ((observed - np.hstack([rates, forces])) / sigma).ravel()

    def jacobian_of(x: np.ndarray) -> np.ndarray:
        return -model.jacobian(theta_of(x), windows, geometry)[:, index] / sigma.ravel()[:, None]

    _check_observable(jacobian_of(start[index]), index, windows)
    solution = least_squares(residuals, start[index], jac=jacobian_of, method="lm", xtol=1e-15, ftol=1e-15,
                             gtol=1e-15, max_nfev=50)
    jacobian = jacobian_of(solution.x)
    covariance = np.zeros((model.SIZE, model.SIZE))
    covariance[np.ix_(index, index)] = np.linalg.inv(jacobian.T @ jacobian)
    return theta_of(solution.x), covariance, residuals(solution.x)


def _birge_ratios(residuals: np.ndarray, groups: list[str], windows: list[Window]) -> np.ndarray:
    """Per sensor and kind of window, sqrt(chi2 / dof) where above 1, as an (n, 6) factor on the sigmas.

    A window's sigma comes from the noise inside it. In-run bias instability moves the bias from
    window to window, and in a rate window the table's angle jitter at the window's ends adds
    jitter / T to the mean rate: both show only in the residuals between windows. Scaling each
    group's sigmas by its Birge ratio makes the covariance match that scatter; static and rate
    windows are scaled apart, so a table's rate jitter does not dilute the static biases. Only a
    chi-square beyond its 99th percentile counts as excess: with a few degrees of freedom a ratio
    drawn from white noise alone would otherwise make the uncertainties noisy.
    """
    r = residuals.reshape(len(windows), 6)
    is_rate = np.array([w.is_rate for w in windows])
    free = {g: model.GROUPS[g] for g in groups}
    parameters = {  # which group's data mostly determine which parameters, for the degrees of freedom
        ("gyro", False): free.get("gyro.bias", 0) + free.get("gyro.g_sensitivity", 0) + free.get("table.azimuth_offset", 0),
        ("gyro", True): free.get("gyro.gain", 0),
        ("accel", False): free.get("accel.bias", 0) + free.get("accel.gain", 0) + free.get("table.level_pitch", 0)
        + free.get("table.level_roll", 0),
        ("accel", True): 0,
    }
    factors = np.ones_like(r)
    for (sensor, rate), count in parameters.items():
        rows, columns = is_rate == rate, slice(0, 3) if sensor == "gyro" else slice(3, 6)
        observations = r[rows, columns]
        dof = observations.size - count
        chi2 = float((observations ** 2).sum())
        if dof > 0 and chi2 > stats.chi2.ppf(1.0 - EXCESS_SCATTER_RISK, dof):
            factors[rows, columns] = np.sqrt(chi2 / dof)
    return factors


def _check_observable(jacobian: np.ndarray, index: np.ndarray, windows: list[Window]) -> None:
    """Name the parameters the windows leave undetermined (a null direction of the weighted Jacobian)."""
    normalized = jacobian / np.maximum(np.linalg.norm(jacobian, axis=0), 1e-300)
    _, singular, vt = np.linalg.svd(normalized, full_matrices=False)
    weak = singular < 1e-8 * singular[0]
    if not weak.any():
        return
    involved = sorted({model.NAMES[index[k]] for row in vt[weak] for k in np.flatnonzero(np.abs(row) > 0.1)})
    hint = "" if any(w.is_rate for w in windows) else " (gyro gains need rate windows)"
    raise NotObservable(f"the windows do not determine {', '.join(involved)}{hint}")
