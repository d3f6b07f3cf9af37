"""The distribution of a result's true value, on which its coverage interval, its acceptance limits and its
specific risks are computed (JCGM 101:2008, JCGM 106:2012).

A normal distribution about the result is right only for a result linear in normal inputs. A standard
deviation over n runs has the scaled-χ² distribution σ² = (n − 1)s²/χ²(n − 1); a maximum over positions and
a spread over runs have the distribution their Monte Carlo propagation draws. Each distribution also says
what it would be for another result y (:meth:`at`), which is what a decision rule's acceptance limit is solved
on: a location family moves with y, a scale family scales with it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from scipy.special import gammaln
from scipy.stats import chi2, norm

COVERAGE = 0.9545
"""Coverage probability of the stated interval (k = 2 for a normal distribution)."""


class Distribution(Protocol):
    value: float
    """The result itself (not necessarily the distribution's centre)."""

    def sf(self, x: float) -> float:
        """P(true value > x)."""

    def cdf(self, x: float) -> float:
        """P(true value ≤ x)."""

    def interval(self, coverage: float = COVERAGE) -> tuple[float, float]:
        """The probabilistically symmetric coverage interval."""

    def at(self, y: float) -> Distribution:
        """The same distribution for the result ``y``."""

    @property
    def u(self) -> float:
        """Its standard deviation: the standard uncertainty."""

    def to_dict(self) -> dict[str, Any]:
        """For results.json: its kind, its parameters, its interval."""


@dataclass(frozen=True)
class Normal:
    value: float
    sigma: float
    k: float = 2.0
    """Coverage factor of the stated interval (Welch–Satterthwaite): U = k·u."""

    def sf(self, x: float) -> float:
        if self.sigma == 0.0:
            return float(self.value > x)
        return float(norm.sf((x - self.value) / self.sigma))

    def cdf(self, x: float) -> float:
        return 1.0 - self.sf(x)

    def interval(self, coverage: float = COVERAGE) -> tuple[float, float]:
        return self.value - self.k * self.sigma, self.value + self.k * self.sigma

    def at(self, y: float) -> Normal:
        return Normal(y, self.sigma, self.k)

    @property
    def u(self) -> float:
        return self.sigma

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "normal", "u": self.sigma, "k": self.k, "interval": list(self.interval())}


@dataclass(frozen=True)
class ScaledChi2:
    """σ from a sample standard deviation ``value`` with ``dof`` degrees of freedom: σ² = dof·s²/χ²(dof)."""

    value: float
    dof: int
    positive = True
    """A scale family: the results it is moved to stay positive."""

    def sf(self, x: float) -> float:
        if x <= 0.0:
            return 1.0
        return float(chi2.cdf(self.dof * self.value ** 2 / x ** 2, self.dof))

    def cdf(self, x: float) -> float:
        return 1.0 - self.sf(x)

    def quantile(self, p: float) -> float:
        """The σ below which the true σ lies with probability p."""
        return self.value * math.sqrt(self.dof / float(chi2.isf(p, self.dof)))

    def interval(self, coverage: float = COVERAGE) -> tuple[float, float]:
        tail = (1.0 - coverage) / 2.0
        return self.quantile(tail), self.quantile(1.0 - tail)

    def at(self, y: float) -> ScaledChi2:
        return ScaledChi2(y, self.dof)

    @property
    def u(self) -> float:
        """E[σ] = s·√(ν/2)·Γ((ν−1)/2)/Γ(ν/2), E[σ²] = ν s²/(ν − 2); infinite for ν ≤ 2."""
        if self.dof <= 2:
            return math.inf
        nu = self.dof
        mean = self.value * math.sqrt(nu / 2.0) * math.exp(gammaln((nu - 1) / 2.0) - gammaln(nu / 2.0))
        return math.sqrt(max(nu * self.value ** 2 / (nu - 2) - mean ** 2, 0.0))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "scaled chi-square", "dof": self.dof, "u": _finite(self.u), "interval": list(self.interval())}


@dataclass(frozen=True)
class Samples:
    """A Monte Carlo distribution of the true value (JCGM 101), moving with the result (a location family)."""

    value: float
    draws: np.ndarray = field(repr=False)
    """Sorted draws for the result ``value``."""
    offset: float = 0.0

    @classmethod
    def of(cls, value: float, draws: np.ndarray) -> Samples:
        return cls(float(value), np.sort(np.asarray(draws, dtype=float)))

    def sf(self, x: float) -> float:
        return float(1.0 - np.searchsorted(self.draws, x - self.offset, side="right") / self.draws.size)

    def cdf(self, x: float) -> float:
        return 1.0 - self.sf(x)

    def interval(self, coverage: float = COVERAGE) -> tuple[float, float]:
        tail = (1.0 - coverage) / 2.0
        low, high = np.quantile(self.draws, [tail, 1.0 - tail])
        return float(low + self.offset), float(high + self.offset)

    def at(self, y: float) -> Samples:
        return Samples(y, self.draws, self.offset + (y - self.value))

    @property
    def u(self) -> float:
        return float(np.std(self.draws, ddof=1))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "Monte Carlo", "trials": int(self.draws.size), "u": self.u, "interval": list(self.interval())}


def is_symmetric(d: Distribution, tolerance: float) -> bool:
    """Whether U = k·u about the result holds for ``d`` to ``tolerance`` (then k is worth printing)."""
    if isinstance(d, Normal):
        return True
    low, high = d.interval()
    return abs((d.value - low) - (high - d.value)) <= 2.0 * tolerance and abs(0.5 * (low + high) - d.value) <= tolerance


def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None
