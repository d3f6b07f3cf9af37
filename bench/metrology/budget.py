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
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from scipy.stats import t as student_t

COVERAGE = 0.9545
"""Coverage probability of U (k = 2 for a normal distribution with infinite degrees of freedom)."""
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
    monte_carlo: MonteCarlo | None = None
    notes: tuple[str, ...] = field(default=())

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
    def k(self) -> float:
        return float(student_t.ppf(0.5 + COVERAGE / 2, self.dof)) if math.isfinite(self.dof) else 2.0

    @property
    def method(self) -> str:
        if self.monte_carlo is not None and not self.monte_carlo.adequate:
            return "Monte Carlo (JCGM 101): the analytic propagation is not adequate for this result"
        return "law of propagation (GUM)" + (", validated by Monte Carlo (JCGM 101)" if self.monte_carlo else "")

    @property
    def u(self) -> float:
        """The standard uncertainty stated for the result."""
        mc = self.monte_carlo
        return mc.u if mc is not None and not mc.adequate else self.u_analytic

    @property
    def interval(self) -> tuple[float, float]:
        """The 95.45 % coverage interval of the result."""
        mc = self.monte_carlo
        if mc is not None and not mc.adequate:
            return mc.low, mc.high
        return self.value - self.k * self.u_analytic, self.value + self.k * self.u_analytic

    @property
    def U(self) -> float:  # noqa: N802 - the GUM's symbol
        """Expanded uncertainty: half the width of the coverage interval (k·u for the analytic one)."""
        low, high = self.interval
        return 0.5 * (high - low)

    def to_dict(self) -> dict[str, Any]:
        """For results.json (plain data; infinite degrees of freedom as null)."""
        return {"quantity": self.quantity, "value": self.value, "unit": self.unit, "method": self.method,
                "inputs": [{**asdict(i), "dof": _finite(i.dof), "contribution": i.contribution} for i in self.inputs],
                "u_analytic": self.u_analytic, "dof": _finite(self.dof), "k": self.k, "u": self.u, "U": self.U,
                "interval": list(self.interval), "notes": list(self.notes),
                "monte_carlo": asdict(self.monte_carlo) if self.monte_carlo else None}


def tur(budget: Budget, limit: float) -> float | None:
    """Test uncertainty ratio: the tolerance (a limit on a magnitude or a spread, from zero) over U."""
    return limit / budget.U if budget.U > 0 else None


def static_max(passes: np.ndarray, u_reference: float | np.ndarray, resolution: float, seed: int = 0) -> Budget:
    """The budget of max over positions of |mean over passes of the heading error| (degrees).

    ``passes``: (positions, passes) heading errors; ``u_reference``: standard uncertainty of the reference
    heading, one for all or one per position (the table's north alignment and level, taken as fully
    correlated between positions); ``resolution``: the table's encoder step. Pass-to-pass repeatability is
    pooled over the positions (one method, one unit); it
    holds the averaging noise of the unit's output and its settling within the dwell.
    """
    passes = np.atleast_2d(np.asarray(passes, dtype=float))
    positions, n = passes.shape
    means = passes.mean(axis=1)
    u_ref = np.broadcast_to(np.asarray(u_reference, dtype=float), (positions,))
    worst = int(np.argmax(np.abs(means)))
    value, sign = float(abs(means[worst])), float(np.sign(means[worst]) or 1.0)
    notes = []
    if n >= 2:
        pooled = float(np.sqrt(np.mean(passes.var(axis=1, ddof=1))))
        repeat = Input("pass-to-pass repeatability (pooled s over positions, / √passes)", pooled,
                       pooled / math.sqrt(n),
                       f"normal, type A ({positions} positions × {n} passes)", sign, positions * (n - 1))
    else:
        repeat = Input("pass-to-pass repeatability", None, 0.0, "not evaluable", sign, math.inf,
                       "one pass: the repeatability of each position is not known and not in U")
        notes.append("One pass only: U lacks the pass-to-pass repeatability (a deviation from the paper's 3 passes).")
    inputs = (
        Input("reference heading at that position (table alignment, station certificate)", 0.0, float(u_ref[worst]),
              "normal, type B", sign),
        repeat,
        Input("table angle resolution (outer encoder step / √12)", resolution, resolution / math.sqrt(12.0),
              "rectangular, type B", sign),
    )
    rng = np.random.default_rng(seed)
    draws = np.empty(TRIALS)
    chunk = 20_000
    for start in range(0, TRIALS, chunk):
        size = min(chunk, TRIALS - start)
        trial = (means[None, :] + rng.normal(0.0, 1.0, (size, 1)) * u_ref[None, :]
                 + rng.normal(0.0, repeat.u, (size, positions))
                 + rng.uniform(-resolution / 2, resolution / 2, (size, positions)))
        draws[start:start + size] = np.abs(trial).max(axis=1)
    budget = Budget("static max |heading error|", value, "deg", inputs, notes=tuple(notes))
    return _with_monte_carlo(budget, draws)


def run_to_run_sigma(deviations: np.ndarray, u_reference: float, seed: int = 0) -> Budget:
    """The budget of the sample standard deviation of the headings over the runs (degrees).

    The state of knowledge of σ from s with n − 1 degrees of freedom: σ² = (n − 1) s² / χ²(n − 1),
    drawn by Monte Carlo; the analytic u = s / √(2 (n − 1)) is its first-order form. The reference
    heading and the table's resolution are common to every run at the one position: they cancel.
    """
    deviations = np.asarray(deviations, dtype=float)
    n = deviations.size
    s = float(np.std(deviations, ddof=1))
    inputs = (
        Input(f"sampling of σ from {n} runs (s / √(2 (n − 1)))", s, s / math.sqrt(2 * (n - 1)), "χ², type A",
              1.0,
              n - 1),
        Input("reference heading (table north alignment)", 0.0, u_reference, "normal, type B", 0.0, math.inf,
              "common to every run: cancels in σ"),
    )
    rng = np.random.default_rng(seed)
    draws = s * np.sqrt((n - 1) / rng.chisquare(n - 1, TRIALS))
    return _with_monte_carlo(Budget("run-to-run sigma of heading", s, "deg", inputs), draws)


def _with_monte_carlo(budget: Budget, draws: np.ndarray) -> Budget:
    tail = (1.0 - COVERAGE) / 2
    low, high = (float(x) for x in np.quantile(draws, [tail, 1.0 - tail]))
    u_c = budget.u_analytic
    tolerance = 0.5 * 10.0 ** (math.floor(math.log10(u_c)) - 1) if u_c > 0 else 0.0  # two significant digits
    gum_low, gum_high = budget.value - budget.k * u_c, budget.value + budget.k * u_c
    adequate = u_c > 0 and abs(gum_low - low) <= tolerance and abs(gum_high - high) <= tolerance
    mc = MonteCarlo(float(np.std(draws, ddof=1)), low, high, draws.size, adequate)
    return Budget(budget.quantity, budget.value, budget.unit, budget.inputs, mc, budget.notes)


def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None


def position_sigma(passes: np.ndarray, u_reference: np.ndarray) -> np.ndarray | None:
    """A-priori standard uncertainty of each position's mean error, per channel (degrees), or None.

    ``passes``: (positions, passes, channels) errors; ``u_reference``: (positions, channels) standard
    uncertainty of the reference attitude. The repeatability of a mean over the passes is the pooled
    standard deviation over the passes (one per channel) over √passes; one pass leaves it unknown (None).
    """
    passes = np.asarray(passes, dtype=float)
    if passes.shape[1] < 2:
        return None
    pooled = np.sqrt(np.mean(passes.var(axis=1, ddof=1), axis=0))
    return np.sqrt(np.asarray(u_reference, dtype=float) ** 2 + pooled[None, :] ** 2 / passes.shape[1])
