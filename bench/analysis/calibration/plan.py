"""Which table positions and rate tests make every calibration parameter observable.

Six faces (each body axis up and down) at several headings: the faces separate biases from
scale factors and g-sensitivity, the headings put the Earth rate's horizontal part on every
axis and turn the table's level error against the unit's. Turning the unit over about its roll
axis (inner 0 / 180) reverses the unit's heading errors but not the table's azimuth offset;
0 / 180 about the vertical reverses the Earth rate in the body but not the biases. Rate tests turn
the outer (vertical) axis both ways with each body axis on it, and the inner axis both ways with the
unit level on it (the middle axis has limited travel: no whole revolutions): the difference of a
pair holds the gain column of that body axis alone, bias and Earth rate cancelling, and the x axis
seen through both continuous axes checks one against the other.
"""

from __future__ import annotations

FACES: tuple[tuple[str, float, float], ...] = (
    ("z down", 0.0, 0.0), ("z up", 0.0, 180.0), ("x up", 90.0, 0.0),
    ("x down", -90.0, 0.0), ("y down", 0.0, 90.0), ("y up", 0.0, -90.0),
)
"""(name, middle, inner) in degrees: the body axis that points along the vertical."""

RATE_TESTS: tuple[tuple[str, str, float, float], ...] = (
    ("z", "outer", 0.0, 0.0), ("y", "outer", 0.0, 90.0), ("x", "outer", 90.0, 0.0), ("x", "inner", 0.0, 0.0),
)
"""(body axis, table axis, middle, inner) that puts that body axis on that (continuous) table axis."""


def static_positions(headings: int) -> list[tuple[str, float, float, float]]:
    """(name, outer, middle, inner) in degrees: every face at ``headings`` outer angles, 0 and 180 among them."""
    if headings < 2 or headings % 2:
        raise ValueError(f"headings must be an even number >= 2 so that each face is reversed (got {headings})")
    outers = [k * 360.0 / headings for k in range(headings)]
    return [(f"{face}, outer {outer:g}", outer, middle, inner) for face, middle, inner in FACES for outer in outers]


def rate_tests(rate_deg_s: float) -> list[tuple[str, str, float, float, float]]:
    """(name, table axis, rate, middle, inner): each test turning one way, then the other."""
    return [(f"{body} axis on the {table} axis, {sign * rate_deg_s:+g} deg/s", table, sign * rate_deg_s, middle, inner)
            for body, table, middle, inner in RATE_TESTS for sign in (1.0, -1.0)]
