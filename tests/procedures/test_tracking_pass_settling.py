"""Repeatability position by position: a tracking campaign's pass that had not settled is flagged and left out,
and the worst position's u is its own (scripted units)."""

import math
from collections import Counter

import numpy as np
import pytest

from fake_session import run_procedure

from bench.metrology.budget import static_max
from bench.metrology.components import Component
from bench.metrology.settling import unsettled

PLAN = {"outer_step_deg": "90", "middle_max_deg": "30", "inner_step_deg": "180", "dwell_s": "0", "settle_s": "0",
        "average_s": "1", "passes": "3"}


def _transient_unit():
    """Heading error 0.1° at outer 90°, else 0; scatter ±0.005° from pass to pass; pass 1 at the first two
    positions 0.25° off (the loops still converging)."""
    visits: Counter = Counter()

    def errors(angles, power_ons):  # noqa: ANN001
        visits[angles] += 1
        n = visits[angles]
        scatter = (-0.005, 0.0, 0.005)[(n - 1 + hash(angles) % 3) % 3]
        first_two = angles in ((0.0, 0.0, 0.0), (90.0, 0.0, 0.0))
        return (0.1 if angles[0] == 90.0 else 0.0) + scatter + (0.25 if n == 1 and first_two else 0.0), 0.0, 0.0
    return errors


def test_a_pass_that_had_not_settled_is_left_out_of_the_mean_and_the_repeatability():
    run = run_procedure("static_characteristic", PLAN, errors=_transient_unit())
    static = run.results["static_characteristic"]
    flagged = [(i + 1, r["unsettled_passes"]) for i, r in enumerate(static["positions"]) if r["unsettled_passes"]]
    assert flagged == [(1, [1]), (2, [1])]
    assert static["max_abs_heading_error_deg"] == pytest.approx(0.1, abs=0.006)      # not (0.35 + 0.1 + 0.1) / 3
    assert any("not settled" in d for d in static["method_deviations"])
    repeat = next(i for i in static["budget"]["inputs"] if "repeatability" in i["name"])
    assert repeat["u"] < 0.005                                                        # the transient is not in it


def test_without_the_settling_test_the_transient_would_be_pooled_and_the_worst_position_keeps_its_own_u():
    passes = np.array([[0.35, 0.0, 0.005], [0.345, 0.1, 0.105]] + [[0.0, 0.005, -0.005]] * 6)
    assert unsettled(passes)[:2, 0].all() and not unsettled(passes)[2:].any()
    assert not unsettled(passes[:, :2]).any()                   # two passes: neither can be told from the other
    b = static_max(passes, [Component("azimuth", 1e-4, np.ones(8), True)])
    repeat = next(i for i in b.inputs if "repeatability" in i.name)
    # Bartlett rejects pooling: the worst position (2) has its own s, not the pooled one
    assert "its own" in repeat.name and repeat.u == pytest.approx(np.std(passes[1], ddof=1) / math.sqrt(3))
