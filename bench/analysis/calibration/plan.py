"""Which table positions and rate tests make every calibration parameter observable.

Six faces (each body axis up and down) at several headings: the faces separate biases from
scale factors and g-sensitivity, the headings put the Earth rate's horizontal part on every
axis and turn the table's level error against the unit's. Turning the unit over about its roll
axis (inner 0 / 180) reverses the unit's heading errors but not the table's azimuth offset;
0 / 180 about the vertical reverses the Earth rate in the body but not the biases. Rate tests turn
the outer (vertical) axis both ways with each body axis on it: their difference holds the gain
column of that axis alone, bias and Earth rate cancelling.
"""

from __future__ import annotations

FACES: tuple[tuple[str, float, float], ...] = (
    ("z down", 0.0, 0.0), ("z up", 0.0, 180.0), ("x up", 90.0, 0.0),
    ("x down", -90.0, 0.0), ("y down", 0.0, 90.0), ("y up", 0.0, -90.0),
)
"""(name, middle, inner) in degrees: the body axis that points along the vertical."""

RATE_AXES: tuple[tuple[str, float, float], ...] = (("z", 0.0, 0.0), ("y", 0.0, 90.0), ("x", 90.0, 0.0))
"""(body axis, middle, inner) that puts that axis on the outer axis."""


def static_positions(headings: int) -> list[tuple[str, float, float, float]]:
    """(name, outer, middle, inner) in degrees: every face at ``headings`` outer angles, 0 and 180 among them."""
    if headings < 2 or headings % 2:
        raise ValueError(f"headings must be an even number >= 2 so that each face is reversed (got {headings})")
    outers = [k * 360.0 / headings for k in range(headings)]
    return [(f"{face}, outer {outer:g}", outer, middle, inner) for face, middle, inner in FACES for outer in outers]


def rate_tests(rate_deg_s: float) -> list[tuple[str, float, float, float]]:
    """(name, rate, middle, inner): each body axis on the outer axis, turning clockwise then anticlockwise."""
    return [(f"{axis} axis, {sign * rate_deg_s:+g} deg/s", sign * rate_deg_s, middle, inner)
            for axis, middle, inner in RATE_AXES for sign in (1.0, -1.0)]
