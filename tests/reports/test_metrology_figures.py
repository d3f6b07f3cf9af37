"""The report's figures of headings across 0/360° and of every pass (their text is kept as SVG comments)."""

import re

from bench.reports.figures import run_to_run_figure, static_figure


def _texts(svg: str) -> list[str]:
    return re.findall(r"<!-- (.*?) -->", svg)


def test_run_to_run_figure_of_headings_straddling_north_has_the_circular_mean_and_sigma():
    texts = _texts(run_to_run_figure({"headings_deg": [359.9, 0.1] * 3, "sigma_heading_deg": 0.1095}))
    assert "circular mean 0.0000°" in texts and "±σ (σ = 0.1095°)" in texts
    ticks = [float(t.replace("−", "-")) for t in texts if re.fullmatch(r"−?\d+\.\d+", t)]
    assert ticks and max(abs(t) for t in ticks) < 1.0      # the axis spans the deviations, not 0..360


def test_static_figure_shows_every_pass_and_their_spread():
    positions = [{"heading_error_deg": 0.1, "heading_passes_deg": [0.08, 0.1, 0.12]} for _ in range(4)]
    texts = _texts(static_figure({"limit_deg": 0.34, "positions": positions}))
    assert {"each pass", "spread over the passes", "mean over the passes", "±0.34° limit"} <= set(texts)
