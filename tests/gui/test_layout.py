"""Issue 28's layout: the procedure form shows every field at 1600x1000 and stays usable at 1024x700 (the window
really is 1024 wide, nothing overlaps, the form scrolls), the log a dock the operator can shrink, no fractional
seconds on an empty time axis."""

from PyQt6.QtCore import QRect
from PyQt6.QtWidgets import QApplication, QDockWidget

from bench.gui.live_panel import UnitTimeAxis


def _field_rects(panel) -> dict[str, QRect]:
    """Each form row's label and editor in the form area's viewport coordinates."""
    viewport = panel.form_area.viewport()
    out = {}
    for name, editor in panel.form.fields.items():
        for kind, widget in (("label", panel.form.labels[name]), ("editor", editor)):
            top_left = widget.mapTo(viewport, widget.rect().topLeft())
            out[f"{name}-{kind}"] = QRect(top_left, widget.size())
    return out


def test_the_form_shows_every_field_at_1600x1000_and_none_overlaps_at_1024x700(make_window):
    window = make_window(connect=False)
    panel = window.procedure
    assert len(panel.form.fields) == len(list(panel.module.PARAMETERS)) >= 12       # run_to_run's form
    window.resize(1600, 1000)
    QApplication.processEvents()
    viewport = panel.form_area.viewport().rect()
    rects = _field_rects(panel)
    hidden = [name for name, rect in rects.items() if not viewport.contains(rect)]
    assert hidden == [], hidden                                        # every field at once, no scrolling
    assert panel.form.columns == 2 and set(panel.form.boxes) == {"campaign", "timing", "table position",
                                                                 "acceptance"}
    for name, field in panel.form.fields.items():                      # units and descriptions as tooltips
        assert field.toolTip() and field.toolTip() == panel.form.labels[name].toolTip(), name
    window.resize(1024, 700)
    QApplication.processEvents()
    assert (window.width(), window.height()) == (1024, 700)            # nothing forces the window wider
    assert panel.form.columns == 1
    rects = list(_field_rects(panel).items())
    overlaps = [(a, b) for i, (a, ra) in enumerate(rects) for b, rb in rects[i + 1:] if ra.intersects(rb)]
    assert overlaps == []
    for label in panel.form.labels.values():                           # no clipped names
        assert label.width() >= label.fontMetrics().horizontalAdvance(label.text()), label.text()
    bar = panel.form_area.verticalScrollBar()
    assert bar.maximum() > 0                                           # the rest of the form a scroll away
    for button in (panel.start_button, panel.abort_button, panel.stop_button):
        assert button.width() >= button.fontMetrics().horizontalAdvance(button.text()), button.text()


def test_the_log_is_a_dock_the_operator_can_shrink(make_window):
    window = make_window(connect=False)
    window.resize(1600, 1000)
    QApplication.processEvents()
    dock = window.findChild(QDockWidget, "log-dock")
    assert dock is window.log_dock and dock.features() & QDockWidget.DockWidgetFeature.DockWidgetFloatable
    assert dock.height() <= 160                                        # it took 180 px from the form
    assert window.log.minimumHeight() < 3 * window.log.fontMetrics().lineSpacing() + 10


def test_an_empty_time_axis_shows_whole_seconds():
    axis = UnitTimeAxis()
    assert axis.tickSpacing(0.0, 1.0, 800.0)[0][0] >= 1.0             # not "0:00.2" with --no-connect
