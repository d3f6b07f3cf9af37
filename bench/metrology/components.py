"""An input's error as a component with its signed sensitivity at each position (a campaign's positions), so that
the errors of two positions are correlated as their sensitivities say: one value for every position (common) or
an independent one at each. The reference heading's components are built from the station's geometry in
:mod:`bench.analysis.reference_geometry`; the static maximum's budget (:mod:`bench.metrology.budget`) combines them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Component:
    name: str
    u: float
    """Standard uncertainty of the input, degrees."""
    sensitivities: np.ndarray
    """∂(reference heading)/∂(input) at each position, signed."""
    common: bool
    """One value for every position (the installation, the mount), else independent at each position."""

    def to_dict(self) -> dict:
        return {"name": self.name, "u": self.u, "common": self.common,
                "sensitivities": [float(c) for c in self.sensitivities]}

