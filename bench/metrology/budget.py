"""Uncertainty budgets of the bench's results (GUM, JCGM 100:2008; Monte Carlo per JCGM 101:2008).

A :class:`Budget` lists its input quantities (value, standard uncertainty, distribution,
sensitivity, contribution, degrees of freedom), combines them by the law of propagation, takes
k from the Welch-Satterthwaite degrees of freedom (95.45 % coverage), and, where the result is
not a linear function of its inputs (a maximum over positions, a standard deviation over runs),
propagates the distributions by Monte Carlo and validates the analytic result against it
(JCGM 101 clause 8): when they disagree, the Monte Carlo result is the one stated.
"""

from __future__ import annotations

import math
import dataclasses
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from scipy.stats import bartlett
from scipy.stats import t as student_t

from bench.metrology.distribution import COVERAGE, Distribution, Normal, Samples, ScaledChi2
from bench.metrology.components import Component

TRIALS = 200_000
"""Monte Carlo trials (JCGM 101 7.2: enough for two significant digits of u)."""


@dataclass(frozen=True)
class Input:
    name: str
    value: float | None
    """The input's estimate, in its own unit (None: a correction of zero, only its uncertainty counts)."""
    u: float
    """Standard uncertainty, in the result's unit once multiplied by ``sensitivity``."""
    distribution: str
    sensitivity: float = 1.0
    dof: float = math.inf
    note: str = ""

    @property
    def contribution(self) -> float:
        return abs(self.sensitivity) * self.u


@dataclass(frozen=True)
class MonteCarlo:
    u: float
    low: float
    high: float
    """The probabilistically symmetric 95.45 % coverage interval."""
    trials: int
    adequate: bool
    """The analytic (GUM) interval agrees with this one to the numerical tolerance of u (JCGM 101 clause 8)."""


@dataclass(frozen=True)
class Budget:
    quantity: str
    value: float
    unit: str
    inputs: tuple[Input, ...]
    distribution: Distribution | None = None
    """The true value's distribution (scaled χ², Monte Carlo draws): its interval, limits and risks."""
    monte_carlo: MonteCarlo | None = None
    notes: tuple[str, ...] = field(default=())
    extra: dict[str, Any] = field(default_factory=dict)
    """What an auditor needs to recompute the distribution (results.json, beside the budget)."""

    @property
    def u_analytic(self) -> float:
        return math.sqrt(sum(i.contribution ** 2 for i in self.inputs))

    @property
    def dof(self) -> float:
        """Welch-Satterthwaite effective degrees of freedom."""
        u = self.u_analytic
        finite = sum(i.contribution ** 4 / i.dof for i in self.inputs if math.isfinite(i.dof) and i.contribution)
        return math.inf if finite == 0.0 or u == 0.0 else u ** 4 / finite

    @property
    def k_analytic(self) -> float:
        return float(student_t.ppf(0.5 + COVERAGE / 2, self.dof)) if math.isfinite(self.dof) else 2.0

    @property
    def adequate(self) -> bool:
        """The GUM's symmetric interval (U = k·u) holds: no distribution beside it, or one that agrees."""
        return self.monte_carlo is None or self.monte_carlo.adequate

    @property
    def k(self) -> float | None:
        """The coverage factor, only where U = k·u holds (None: the interval is the distribution's own)."""
        return self.k_analytic if self.adequate else None

    @property
    def method(self) -> str:
        if not self.adequate:
            return ("Monte Carlo (JCGM 101): the analytic propagation is not adequate for this result; the coverage "
                    "interval is the distribution's own, asymmetric about the result, and no k is stated")
        return "law of propagation (GUM)" + (", validated by Monte Carlo (JCGM 101)" if self.monte_carlo else "")

    @property
    def u(self) -> float:
        """The standard uncertainty stated for the result."""
        return self.u_analytic if self.adequate else self.monte_carlo.u

    @property
    def interval(self) -> tuple[float, float]:
        """The 95.45 % coverage interval of the result."""
        if not self.adequate:
            return self.monte_carlo.low, self.monte_carlo.high
        return self.value - self.k_analytic * self.u_analytic, self.value + self.k_analytic * self.u_analytic

    @property
    def U(self) -> float:  # noqa: N802 - the GUM's symbol
        """Expanded uncertainty: half the width of the coverage interval (k·u for the analytic one)."""
        low, high = self.interval
        return 0.5 * (high - low)

    def decision_distribution(self) -> Distribution:
        """What the decision rules are solved on: the true value's own distribution, else the GUM's normal one."""
        return self.distribution if self.distribution is not None else Normal(self.value, self.u, self.k_analytic)

    def to_dict(self) -> dict[str, Any]:
        """For results.json (plain data; infinite degrees of freedom as null)."""
        return {"quantity": self.quantity, "value": self.value, "unit": self.unit, "method": self.method,
                "inputs": [{**asdict(i), "dof": _finite(i.dof), "contribution": i.contribution} for i in self.inputs],
                "u_analytic": self.u_analytic, "dof": _finite(self.dof), "k": self.k, "u": self.u, "U": self.U,
                "interval": list(self.interval), "symmetric": self.adequate, "notes": list(self.notes),
                "distribution": self.distribution.to_dict() if self.distribution is not None else None,
                "monte_carlo": asdict(self.monte_carlo) if self.monte_carlo else None, **self.extra}


def tur(budget: Budget, limit: float) -> float | None:
    """Test uncertainty ratio: the tolerance (a limit on a magnitude or a spread, from zero) over U."""
    return limit / budget.U if budget.U > 0 else None


BARTLETT_P_MIN = 0.01
"""Below this p the positions' pass-to-pass variances differ beyond chance (Bartlett): not pooled."""


def static_max(passes: np.ndarray, reference: list[Component], seed: int = 0) -> Budget:
    """The budget of max over positions of |mean over passes of the heading error| (degrees).

    ``passes``: (positions, passes) heading errors, NaN for a pass left out (not settled); ``reference``: the
    reference heading's error components with their sensitivity at each position
    (bench/analysis/reference_geometry.py: the installation and the mount common to every position, each table
    angle's own error independent). The maximum's distribution is drawn by Monte Carlo from those correlated
    inputs and each position's repeatability.
    """
    passes = np.atleast_2d(np.asarray(passes, dtype=float))
    positions = passes.shape[0]
    means = np.nanmean(passes, axis=1)
    worst = int(np.argmax(np.abs(means)))
    value, sign = float(abs(means[worst])), float(np.sign(means[worst]) or 1.0)
    repeat, u_repeat, dof, notes = _repeatability(passes, worst, sign)
    inputs = (*(Input(f"reference heading: {c.name}", 0.0, c.u, "normal, type B", sign * float(c.sensitivities[worst]),
                      note="common to every position" if c.common else "its own at each position")
                for c in reference), repeat)
    rng = np.random.default_rng(seed)
    draws = np.empty(TRIALS)
    chunk = 20_000
    for start in range(0, TRIALS, chunk):
        size = min(chunk, TRIALS - start)
        # a type A u from ν degrees of freedom: σ itself drawn from its χ² (one σ when pooled), JCGM 101 6.4.9
        scale = np.sqrt(dof / rng.chisquare(dof, (size, dof.size)))
        trial = means[None, :] + rng.normal(0.0, 1.0, (size, positions)) * u_repeat[None, :] * scale
        for c in reference:
            shape = (size, 1) if c.common else (size, positions)
            trial = trial + rng.normal(0.0, c.u, shape) * c.sensitivities[None, :]
        draws[start:start + size] = np.abs(trial).max(axis=1)
    extra = {"position_means": [float(m) for m in means], "position_u_repeatability": [float(x) for x in u_repeat],
             "repeatability_dof": [float(x) for x in dof], "reference_components": [c.to_dict() for c in reference]}
    budget = Budget("static max |heading error|", value, "deg", inputs, notes=tuple(notes), extra=extra)
    return _with_monte_carlo(budget, draws)


def _repeatability(passes: np.ndarray, worst: int, sign: float) -> tuple[Input, np.ndarray, np.ndarray, list[str]]:
    """The worst position's repeatability input, every position's u of its mean over its passes, and the degrees
    of freedom of those u (one value when pooled): pooled over the positions when Bartlett's test finds their
    variances alike, else each position's own."""
    positions = passes.shape[0]
    counts = np.sum(np.isfinite(passes), axis=1)
    if counts.max() < 2:
        note = "One pass only: U lacks the pass-to-pass repeatability (a deviation from the paper's 3 passes)."
        return (Input("pass-to-pass repeatability", None, 0.0, "not evaluable", sign, math.inf,
                      "one pass: the repeatability of each position is not known and not in U"),
                np.zeros(positions), np.array([1e9]), [note])
    several = counts >= 2
    variances = np.where(several, np.nanvar(np.where(several[:, None], passes, 0.0), axis=1, ddof=1), np.nan)
    groups = [row[np.isfinite(row)] for row in passes[several]]
    p = float(bartlett(*groups).pvalue) if len(groups) >= 2 and np.all(variances[several] > 0) else 1.0
    dof_total = float(np.sum(counts[several] - 1))
    pooled = float(np.sqrt(np.nansum((counts - 1) * np.nan_to_num(variances)) / dof_total))
    if p >= BARTLETT_P_MIN:
        return (Input("pass-to-pass repeatability (pooled s over positions, / √passes)", pooled,
                      pooled / math.sqrt(counts[worst]), f"normal, type A ({positions} positions, "
                      f"{int(counts.sum())} passes)", sign, dof_total,
                      f"the positions' variances alike, Bartlett p = {p:.2g}"),
                pooled / np.sqrt(counts), np.array([dof_total]), [])
    own = np.where(several, np.sqrt(np.nan_to_num(variances)), pooled)
    dof = np.where(several, counts - 1, dof_total).astype(float)
    note = (f"The positions' pass-to-pass variances differ beyond chance (Bartlett p = {p:.2g}; s from "
            f"{own.min():.2g}° to {own.max():.2g}°): each position's repeatability is its own.")
    return (Input("pass-to-pass repeatability at that position (its own s / √passes)", float(own[worst]),
                  float(own[worst] / math.sqrt(counts[worst])), f"normal, type A ({counts[worst]} passes)", sign,
                  float(dof[worst])),
            own / np.sqrt(counts), dof, [note])


def run_to_run_sigma(deviations: np.ndarray, u_reference: float, seed: int = 0) -> Budget:
    """The budget of the sample standard deviation of the headings over the runs (degrees).

    The state of knowledge of σ from s with n − 1 degrees of freedom: σ² = (n − 1) s² / χ²(n − 1) (the
    distribution the interval and the risks are computed on), also drawn by Monte Carlo; the analytic
    u = s / √(2 (n − 1)) is its first-order form. The reference heading is common to every run at the one
    position: it cancels.
    """
    deviations = np.asarray(deviations, dtype=float)
    n = deviations.size
    s = float(np.std(deviations, ddof=1))
    inputs = (
        Input(f"sampling of σ from {n} runs (s / √(2 (n − 1)))", s, s / math.sqrt(2 * (n - 1)), "χ², type A",
              1.0, n - 1),
        Input("reference heading (table north alignment)", 0.0, u_reference, "normal, type B", 0.0, math.inf,
              "common to every run: cancels in σ"),
    )
    rng = np.random.default_rng(seed)
    draws = s * np.sqrt((n - 1) / rng.chisquare(n - 1, TRIALS))
    budget = Budget("run-to-run sigma of heading", s, "deg", inputs, ScaledChi2(s, n - 1), extra={"n_runs": n})
    return _with_monte_carlo(budget, draws, exact=True)


def run_to_run_spread(deviations: np.ndarray, seed: int = 0) -> Budget:
    """The budget of the spread (max − min) of the headings over n runs (degrees).

    The spread is a property of n runs of the unit: it scatters as the range of n normal runs does, whose σ is
    known from these runs only to σ² = (n − 1)s²/χ²(n − 1). That scatter, drawn by Monte Carlo and placed with
    its median at the spread measured, is the spread's distribution (never u = 0, so never a risk of 0). The
    reference is common to every run: it cancels.
    """
    deviations = np.asarray(deviations, dtype=float)
    n = deviations.size
    s, spread = float(np.std(deviations, ddof=1)), float(np.ptp(deviations))
    rng = np.random.default_rng(seed)
    draws = np.empty(TRIALS)
    chunk = 20_000
    for start in range(0, TRIALS, chunk):
        size = min(chunk, TRIALS - start)
        sigma = s * np.sqrt((n - 1) / rng.chisquare(n - 1, size))
        draws[start:start + size] = sigma * np.ptp(rng.normal(0.0, 1.0, (size, n)), axis=1)
    u = float(np.std(draws, ddof=1))
    inputs = (Input(f"range of {n} runs of the unit (σ from these runs, χ² with {n - 1} degrees of freedom)", spread,
                    u, "Monte Carlo, type A", 1.0, n - 1),)
    budget = Budget("run-to-run spread of heading", spread, "deg", inputs, extra={"n_runs": n})
    return _with_monte_carlo(budget, draws - float(np.median(draws)) + spread)


def _with_monte_carlo(budget: Budget, draws: np.ndarray, exact: bool = False) -> Budget:
    """``budget`` with its Monte Carlo summary; the draws are the decision's distribution unless the budget
    already has an ``exact`` one (σ's scaled χ²), whose interval is then the one stated."""
    distribution = budget.distribution if exact else Samples.of(budget.value, draws)
    low, high = distribution.interval()
    u_c = budget.u_analytic
    tolerance = 0.5 * 10.0 ** (math.floor(math.log10(u_c)) - 1) if u_c > 0 else 0.0  # two significant digits
    gum_low, gum_high = budget.value - budget.k_analytic * u_c, budget.value + budget.k_analytic * u_c
    adequate = u_c > 0 and abs(gum_low - low) <= tolerance and abs(gum_high - high) <= tolerance
    mc = MonteCarlo(float(np.std(draws, ddof=1)), low, high, draws.size, adequate)
    return dataclasses.replace(budget, distribution=distribution, monte_carlo=mc)


def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None


def position_sigma(passes: np.ndarray, u_reference: np.ndarray) -> np.ndarray | None:
    """A-priori standard uncertainty of each position's mean error, per channel (degrees), or None.

    ``passes``: (positions, passes, channels) errors, NaN for a pass left out; ``u_reference``: (positions,
    channels) standard uncertainty of the reference attitude. The repeatability of a mean over a position's
    passes is the pooled standard deviation over the passes (one per channel) over √(its passes); one pass leaves
    it unknown (None).
    """
    passes = np.asarray(passes, dtype=float)
    counts = np.sum(np.isfinite(passes[:, :, 0]), axis=1)
    if counts.max() < 2:
        return None
    deviations = passes - np.nanmean(passes, axis=1, keepdims=True)
    pooled = np.sqrt(np.nansum(deviations ** 2, axis=(0, 1)) / np.sum(counts - 1))
    return np.sqrt(np.asarray(u_reference, dtype=float) ** 2 + pooled[None, :] ** 2 / counts[:, None])
