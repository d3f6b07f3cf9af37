"""Instrument errors from attitude output alone: the paper's error equations inverted over positions.

A unit that speaks only NMEA gives heading, pitch and roll, nothing raw. Its errors at the
static-characteristic positions are, to first order, linear in a constant body-frame gyro drift
and accelerometer bias (bench.gyrocompass.error_equations, verified against the simulation), so
weighted linear least squares over the positions recovers those six numbers. The design matrix is
built numerically from the same equations, column by column, so the inversion can never drift
from the equations the simulation checked.

What it can see: at each position only the drift's east projection (realign mode; also its north
and vertical ones through the free frame's azimuth drift in tracking mode) and the bias's
horizontal projection. A body component that never points east (gyro) or never lies horizontal
(accelerometer) at any of the positions is not observable; the rank check names it. Errors that
are not constant in the body frame (scale factor and misalignment acting on Earth rate and
gravity, g-sensitivity) are seen as their least-squares constant equivalent over the positions,
and what is left of them shows in the residuals.

Inside: rad, rad/s, m/s^2; the parameter vector is [gyro x, y, z, accel x, y, z] in FRD body axes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats
from scipy.spatial.transform import Rotation

from bench.gyrocompass import error_equations as ee
from bench.gyrocompass.config import AlgorithmConfig
from bench.gyrocompass.loop_gains import operational_gains
from bench.physics.earth import DEG_PER_HOUR, MICRO_G, Site, schuler_frequency
from bench.turntable.reference import body_to_ned

PARAMETERS = ("gyro x", "gyro y", "gyro z", "accel x", "accel y", "accel z")
CHANNELS = ("heading", "pitch", "roll")
RANK_TOLERANCE = 1e-8
"""Singular values below this fraction of the largest (columns equilibrated) count as zero."""
SIGMA_FLOOR = 1e-12
"""rad: the smallest channel σ a residual-variance estimate may reach (noise-free data)."""
_EAST = np.array([0.0, 1.0, 0.0])
_SIMULATED_UNIT = AlgorithmConfig()


@dataclass(frozen=True)
class ErrorModel:
    """Which equation maps instrument errors to attitude errors, and where."""

    mode: str
    """"realign" (initial_alignment) or "tracking" (operational_steady_state)."""
    site: Site
    k1_over_k3: float = 9.0
    """Operational loop: k1/k3 of the triple pole (s + p)^3 with 3 p^2 = w_s^2 is exactly 9."""
    moving_average: float = _SIMULATED_UNIT.moving_average_s

    @classmethod
    def for_unit(cls, mode: str, site: Site, algorithm: AlgorithmConfig = _SIMULATED_UNIT) -> ErrorModel:
        """The model of a unit running the paper's algorithm with ``algorithm`` (defaults: the simulated unit)."""
        if mode not in ("realign", "tracking"):
            raise ValueError(f"mode must be 'realign' or 'tracking', not {mode!r}")
        gains = operational_gains(schuler_frequency(site.gravity))
        return cls(mode, site, gains.k1 / gains.k3, algorithm.moving_average_s)

    def errors_ned(self, attitude: Rotation, drift_ned: np.ndarray, bias_ned: np.ndarray) -> np.ndarray:
        """[heading, pitch, roll] errors (rad) for NED-projected drift (rad/s) and bias (m/s^2)."""
        heading, pitch, _ = attitude.as_euler("ZYX")
        lat, g = self.site.latitude, self.site.gravity
        if self.mode == "realign":
            e = ee.initial_alignment(heading, pitch, drift_ned, bias_ned, lat, g)
        else:
            e = ee.operational_steady_state(heading, pitch, drift_ned, bias_ned, lat, g, self.k1_over_k3,
                                            self.moving_average)
        return np.array([e.heading, e.pitch, e.roll])

    def errors(self, attitude: Rotation, x: np.ndarray) -> np.ndarray:
        """[heading, pitch, roll] errors (rad) for the body-frame parameter vector ``x``."""
        return self.errors_ned(attitude, attitude.apply(x[:3]), attitude.apply(x[3:]))

    def design_matrix(self, attitudes: list[Rotation]) -> np.ndarray:
        """(3n, 6): rows heading, pitch, roll per position; one column per unit parameter.

        The equations are linear (no function of an error but the error itself), so unit vectors
        give the columns exactly.
        """
        rows = []
        for attitude in attitudes:
            offset = self.errors(attitude, np.zeros(6))
            rows.append(np.column_stack([self.errors(attitude, e) - offset for e in np.eye(6)]))
        return np.vstack(rows)


@dataclass(frozen=True)
class Inversion:
    """The weighted least-squares solution; NaN marks what the positions cannot determine."""

    estimate: np.ndarray
    """(6,) SI: gyro drift rad/s, accelerometer bias m/s^2 (body axes)."""
    covariance: np.ndarray
    """(6, 6) SI."""
    sigma_source: str
    """"a priori" or "residual variance" (one variance per channel, estimated from the residuals)."""
    channel_sigma: np.ndarray
    """(3,) rad: σ of heading, pitch, roll errors used as weights (given or estimated)."""
    predicted: np.ndarray
    """(n, 3) rad."""
    residuals: np.ndarray
    """(n, 3) rad: measured minus predicted."""
    chi_square: float
    dof: int
    rank: int
    unobservable: list[str]
    """Parameter combinations the positions cannot see, one text per null direction (interface units)."""
    east_drift: np.ndarray
    """(n,) rad/s: the estimated drift's east projection at each position (NaN if not estimable)."""
    east_drift_sigma: np.ndarray
    east_drift_measured: np.ndarray
    """(n,) rad/s: the east drift each position's heading error alone says (U cos phi dpsi form)."""

    @property
    def p_value(self) -> float | None:
        """P(chi^2 >= observed) under the model; only meaningful with a-priori σ."""
        if self.sigma_source != "a priori" or self.dof <= 0:
            return None
        return float(stats.chi2.sf(self.chi_square, self.dof))

    def sigma(self) -> np.ndarray:
        return np.sqrt(np.diag(self.covariance))


class _Solver:
    """One weighted, column-equilibrated SVD solve; estimability of linear functions of x."""

    def __init__(self, a: np.ndarray, y: np.ndarray, row_sigma: np.ndarray) -> None:
        aw = a / row_sigma[:, None]
        norms = np.linalg.norm(aw, axis=0)
        self.scale = np.where(norms > 0.0, norms, 1.0)
        u, s, vt = np.linalg.svd(aw / self.scale)  # full: vt holds the null space when m < 6
        self.rank = int(np.sum(s > RANK_TOLERANCE * s.max())) if s.max() > 0.0 else 0
        u_r, s_r, v_r = u[:, :self.rank], s[:self.rank], vt[:self.rank].T
        self.null = vt[self.rank:].T
        self.cov_z = (v_r / s_r**2) @ v_r.T
        self.x = (v_r @ ((u_r.T @ (y / row_sigma)) / s_r)) / self.scale
        self.leverage = np.sum(u_r**2, axis=1)

    def linear(self, l: np.ndarray) -> tuple[float, float]:
        """l . x and its σ, or NaN, NaN when l has a component in the null space."""
        lz = l / self.scale
        if np.linalg.norm(self.null.T @ lz) > 1e-8 * np.linalg.norm(lz):
            return math.nan, math.nan
        return float(l @ self.x), float(math.sqrt(max(lz @ self.cov_z @ lz, 0.0)))

    def covariance(self) -> np.ndarray:
        """Covariance of x; rows and columns of parameters in the null space are NaN."""
        cov = self.cov_z / np.outer(self.scale, self.scale)
        bad = np.any(np.abs(self.null) > 1e-8, axis=1)
        cov[bad, :] = math.nan
        cov[:, bad] = math.nan
        return cov


def invert(model: ErrorModel, attitudes: list[Rotation], measured: np.ndarray,
           sigma: np.ndarray | None = None, iterations: int = 50) -> Inversion:
    """Constant body-frame gyro drift and accelerometer bias from heading/pitch/roll errors (rad).

    ``measured`` is (n, 3); ``sigma`` the a-priori σ (rad) of the errors, (3,) per channel or
    (n, 3) per value. Without it, one variance per channel is estimated from the residuals
    (Förstner's variance components: each channel's residual sum of squares over its share of the
    redundancy), because heading and level errors differ in noise by orders of magnitude and one
    common scale would let the heading residuals set the σ of the level-only biases.
    """
    measured = np.asarray(measured, dtype=float)
    n = len(attitudes)
    a, y = model.design_matrix(attitudes), measured.reshape(-1)
    if sigma is not None:
        row_sigma = np.broadcast_to(np.asarray(sigma, dtype=float), (n, 3)).reshape(-1)
        solver, source = _Solver(a, y, row_sigma), "a priori"
        channel_sigma = np.sqrt(np.mean(row_sigma.reshape(n, 3)**2, axis=0))
    else:
        source, channel_sigma = "residual variance", np.radians([0.01, 0.001, 0.001])
        for _ in range(iterations):
            solver = _Solver(a, y, np.tile(channel_sigma, n))
            residual = (y - a @ solver.x).reshape(n, 3)
            redundancy = (1.0 - solver.leverage).reshape(n, 3).sum(axis=0)
            rss = np.sum(residual**2, axis=0)
            updated = np.where(redundancy > 1e-6, np.sqrt(rss / np.maximum(redundancy, 1e-6)), channel_sigma)
            updated = np.maximum(updated, SIGMA_FLOOR)
            converged = np.all(np.abs(updated / channel_sigma - 1.0) < 1e-6)
            channel_sigma = updated
            if converged:
                break
        row_sigma = np.tile(channel_sigma, n)
        solver = _Solver(a, y, row_sigma)
    predicted = (a @ solver.x).reshape(n, 3)
    residuals = measured - predicted
    east = [_east_drift(model, solver, attitude, residuals[k, 0]) for k, attitude in enumerate(attitudes)]
    estimate = np.array([solver.linear(e)[0] for e in np.eye(6)])
    return Inversion(
        estimate=estimate, covariance=solver.covariance(), sigma_source=source, channel_sigma=channel_sigma,
        predicted=predicted, residuals=residuals,
        chi_square=float(np.sum((residuals.reshape(-1) / row_sigma)**2)), dof=3 * n - solver.rank,
        rank=solver.rank, unobservable=_describe(solver.null, solver.scale),
        east_drift=np.array([e[0] for e in east]), east_drift_sigma=np.array([e[1] for e in east]),
        east_drift_measured=np.array([e[2] for e in east]))


def _east_drift(model: ErrorModel, solver: _Solver, attitude: Rotation, heading_residual: float
                ) -> tuple[float, float, float]:
    """(estimated east drift, its σ, the east drift the measured heading says) at one position.

    The heading error's sensitivity to east drift is -1/(U cos phi) in both modes; the measured
    value is the estimate plus the heading residual read through that sensitivity.
    """
    c_nb = attitude.as_matrix()
    value, sigma = solver.linear(np.concatenate([c_nb[1], np.zeros(3)]))
    slope = model.errors_ned(attitude, _EAST, np.zeros(3))[0] - model.errors_ned(attitude, np.zeros(3), np.zeros(3))[0]
    return value, sigma, value + heading_residual / slope


def _describe(null: np.ndarray, scale: np.ndarray) -> list[str]:
    """Each null direction as a combination in °/h and µg, in reduced row-echelon form (pure where it can be)."""
    if null.shape[1] == 0:
        return []
    interface = (null / scale[:, None]) / np.array([DEG_PER_HOUR] * 3 + [MICRO_G] * 3)[:, None]
    basis = _rref(interface.T)
    return [" ".join(_term(c, name, first=not i)
                     for i, (c, name) in enumerate((c, n) for c, n in zip(row, PARAMETERS) if abs(c) > 1e-6))
            for row in basis]


def _term(coefficient: float, name: str, first: bool) -> str:
    sign = "−" if coefficient < 0 else "" if first else "+"
    size = "" if abs(abs(coefficient) - 1.0) < 1e-6 else f"{abs(coefficient):.3g} "
    return f"{sign}{size}{name}"


def _rref(m: np.ndarray) -> np.ndarray:
    """Reduced row-echelon form with partial pivoting (the null basis, made readable)."""
    m = m.copy()
    row = 0
    for col in range(m.shape[1]):
        if row == m.shape[0]:
            break
        pivot = row + int(np.argmax(np.abs(m[row:, col])))
        if abs(m[pivot, col]) < 1e-9 * np.abs(m).max():
            continue
        m[[row, pivot]] = m[[pivot, row]]
        m[row] /= m[row, col]
        others = [r for r in range(m.shape[0]) if r != row]
        m[others] -= np.outer(m[others, col], m[row])
        row += 1
    return m[:row]


def table_attitudes(angles_deg: list[tuple[float, float, float]], installation: np.ndarray = np.zeros(3),
                    mount: Rotation = Rotation.identity()) -> list[Rotation]:
    """Unit attitudes at the (outer, middle, inner) angles on a table installed and a unit mounted as stated
    (``installation``: azimuth offset, level pitch, level roll, rad; default a level, north-aligned table
    with an aligned mount). Installation errors of arcminutes change the design matrix only at second order.
    """
    return [body_to_ned(installation, np.radians(angles), mount) for angles in angles_deg]


FIT_P_MIN = 0.001
"""Below this probability of a χ² at least as large, the model is taken not to explain the data."""


@dataclass(frozen=True)
class FitJudgement:
    """The fit judged against a-priori σ of the measured errors (never against its own residuals)."""

    chi_square: float | None
    dof: int
    p_value: float | None
    withheld: str | None
    """Why the estimates are not valid for this campaign (None: they are, or the fit could not be judged)."""
    statement: str


def judge(model: ErrorModel, inversion: Inversion, sigma: np.ndarray | None) -> FitJudgement:
    """χ² of the residuals against the a-priori σ (rad, (n, 3): the repeatability of each position's mean
    and the reference's uncertainty); the estimates are withheld when P(χ² ≥ observed) < FIT_P_MIN."""
    dof = inversion.dof
    if sigma is None or dof <= 0:
        why = "no a-priori σ of the errors (one pass)" if sigma is None else "no redundancy"
        statement = (f"The fit is not judged: {why}; χ² from the residuals' own variance is its degrees of freedom "
                     "by construction and says nothing of the fit.")
        if model.mode != "tracking":
            return FitJudgement(None, dof, None, None, statement)
        # the same rule as a judged fit: tracking estimates stand only on a fit shown to settle to the model
        reason = (f"not valid for this campaign: the fit cannot be judged ({why}), and in tracking mode the "
                  "steady-state model holds only where the level and azimuth loops have settled within the dwell, "
                  "which only a judged fit shows")
        return FitJudgement(None, dof, None, reason, f"{statement} The estimates are withheld: {reason}.")
    chi_square = float(np.sum((inversion.residuals / np.asarray(sigma, dtype=float)) ** 2))
    p = float(stats.chi2.sf(chi_square, dof))
    if p >= FIT_P_MIN:
        return FitJudgement(chi_square, dof, p, None, f"The model explains the data: χ² = {chi_square:.3g} on "
                            f"{dof} degrees of freedom against the a-priori σ (p = {p:.2g}).")
    cause = ("in tracking mode the level and azimuth loops have not settled within the dwell, which the "
             "steady-state model assumes" if model.mode == "tracking" else
             "errors the constant-bias model does not hold (scale factor, misalignment, table errors) exceed "
             "the a-priori σ")
    reason = (f"not valid for this campaign: χ² = {chi_square:.3g} on {dof} degrees of freedom against the "
              f"a-priori σ (p = {p:.1e} < {FIT_P_MIN:g}); the model does not explain the data ({cause})")
    return FitJudgement(chi_square, dof, p, reason, f"The estimates are withheld: {reason}.")
