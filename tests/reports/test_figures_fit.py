"""Every report figure, drawn at the report's size: no text (tick label, axis label, legend) outside the figure."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure
from matplotlib.text import Text

from bench.analysis.sensor_noise import READ_OFFS
from bench.reports import figures
from bench.reports.sections import calibration_figures, error_inversion, noise


@pytest.fixture
def outside(monkeypatch: pytest.MonkeyPatch) -> list[list[str]]:
    """Each figure drawn from here on: the texts that lie (partly) outside it, one list per figure."""
    found: list[list[str]] = []
    real = figures.svg

    def checked(fig: Figure) -> str:
        text = real(fig)  # lays the figure out as the report gets it
        renderer = fig.canvas.get_renderer()
        width, height = fig.bbox.width, fig.bbox.height
        drawn = [artist for ax in fig.axes for artist in (*ax.get_xticklabels(), *ax.get_yticklabels())
                 if _in_view(ax, artist)]
        drawn += [t for ax in fig.axes for t in (ax.xaxis.label, ax.yaxis.label, ax.title)]
        drawn += [t for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]
        found.append([t.get_text() for t in drawn if t.get_visible() and t.get_text().strip()
                      and not _inside(t.get_window_extent(renderer), width, height)])
        return text

    for module in (figures, noise, calibration_figures, error_inversion):
        monkeypatch.setattr(module, "svg", checked)
    return found


def _in_view(ax, label: Text) -> bool:
    """A tick label the axes draws (matplotlib lays out labels of ticks beyond the view limits too, undrawn)."""
    x, y = label.get_position()
    (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
    on_x = label in ax.get_xticklabels()
    return (x0 - 1e-9 <= x <= x1 + 1e-9) if on_x else (y0 - 1e-9 <= y <= y1 + 1e-9)


def _inside(box, width: float, height: float, tolerance: float = 0.5) -> bool:
    return (box.x0 >= -tolerance and box.y0 >= -tolerance
            and box.x1 <= width + tolerance and box.y1 <= height + tolerance)


def test_static_and_run_to_run_figures_keep_their_labels_inside(outside):
    rng = np.random.default_rng(1)
    for scale in (0.01, 0.3, 3.5):  # a good unit, the paper's, a degraded one (wide tick labels)
        positions = [{"heading_error_deg": e, "heading_passes_deg": list(e + rng.normal(0, scale / 5, 3))}
                     for e in rng.normal(0, scale, 19)]
        figures.static_figure({"limit_deg": 0.34, "positions": positions})
        figures.run_to_run_figure({"headings_deg": list(359.95 + rng.normal(0, scale / 5, 26) % 360)})
    assert len(outside) == 6 and outside == [[]] * 6


def test_calibration_figures_keep_their_labels_inside(outside):
    rng = np.random.default_rng(2)
    residuals = {"windows": [f"w{i}" for i in range(32)], "normalized": rng.normal(0, 1.2, (32, 6))}
    verification = {"windows": [f"v{i}" for i in range(12)], "normalized": rng.normal(0, 1, (12, 6))}
    rows = [{"name": n, "before": b, "after": a, "limit": 1.0} for n, b, a in (
        ("gyro bias", 5.8, 0.07), ("accel bias", 6.2, 0.007), ("accel scale factor", 5.0, 0.03),
        ("accel misalignment", 3.0, 0.02))]
    calibration_figures.figures({"residuals": residuals, "verification_residuals": verification, "before_after": rows})
    assert outside == [[], []]


def test_noise_and_inversion_figures_keep_their_labels_inside(outside):
    tau = np.logspace(-1, 3.5, 25)
    section = {key: [0.001, 0.002, 0.0015] for key, *_ in READ_OFFS}
    adev = {"gyro": 0.06 / np.sqrt(tau) + 0.003, "accel": 30.0 / np.sqrt(tau) + 5.0}
    allan = {"tau_s": tau.tolist()}
    for sensor, unit in (("gyro", "dph"), ("accel", "ug")):
        allan[f"{sensor}_adev_{unit}"] = [adev[sensor].tolist()] * 3
        allan[f"{sensor}_ci_low_{unit}"] = [(0.9 * adev[sensor]).tolist()] * 3
        allan[f"{sensor}_ci_high_{unit}"] = [(1.1 * adev[sensor]).tolist()] * 3
    noise.figures({**section, "allan": allan})
    positions = [{"heading_error_deg": e, "predicted_heading_error_deg": 0.9 * e, "heading_residual_deg": 0.1 * e}
                 for e in np.linspace(-0.3, 0.3, 19)]
    error_inversion.figures({"positions": positions})
    assert outside == [[], []]


def test_the_check_sees_a_label_that_does_not_fit(outside):
    fig, ax = figures._axes()
    ax.plot([0, 1], [0, 1])
    ax.set_ylabel("a label far longer than the figure is high " * 4)
    figures.svg(fig)
    assert outside == [["a label far longer than the figure is high " * 4]]
