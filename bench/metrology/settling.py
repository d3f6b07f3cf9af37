"""Passes that had not settled: a tracking campaign's first pass at a position can still carry the level and
azimuth loops' transient (the unit runs on from its alignment while the table turns), which neither averages
out nor repeats.

A pass is flagged when it lies farther from the other passes at its position than the passes' own scatter
allows: its deviation from the median of the others, against a robust σ of those deviations over every
position (1.4826 × their median absolute value, so the transient itself does not inflate it). At most one
pass per position, and only with three passes or more (with two, neither can be told from the other).
"""

from __future__ import annotations

import numpy as np

THRESHOLD = 5.0
"""Robust σ beyond which a pass is taken as not settled (a normal deviation goes beyond 5 σ once in 1.7 million)."""


def unsettled(passes: np.ndarray, threshold: float = THRESHOLD) -> np.ndarray:
    """(positions, passes) → a mask of the passes that had not settled."""
    passes = np.atleast_2d(np.asarray(passes, dtype=float))
    positions, n = passes.shape
    flagged = np.zeros(passes.shape, dtype=bool)
    if n < 3:
        return flagged
    others = np.array([[np.median(np.delete(passes[i], j)) for j in range(n)] for i in range(positions)])
    deviation = np.abs(passes - others)
    sigma = 1.4826 * float(np.median(deviation))
    if sigma == 0.0:
        return flagged
    worst = np.argmax(deviation, axis=1)
    rows = np.arange(positions)
    flagged[rows, worst] = deviation[rows, worst] > threshold * sigma
    return flagged
