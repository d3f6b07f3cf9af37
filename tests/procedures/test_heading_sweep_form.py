"""The new procedure in the GUI: listed, its form built from its PARAMETERS, its values typed and checked."""

import os

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")  # before pytest-qt makes the QApplication

from bench.engine.procedure import load_procedure  # noqa: E402
from bench.gui.form import ParameterForm  # noqa: E402
from bench.gui.procedure_panel import procedure_names  # noqa: E402


def test_heading_sweep_is_offered_and_its_form_gives_typed_values(qtbot):
    assert "heading_sweep" in procedure_names()
    form = ParameterForm(load_procedure("heading_sweep").PARAMETERS)
    qtbot.addWidget(form)
    assert list(form.fields) == ["headings", "settle_s", "dwell_s", "average_s", "alignment_limit_s", "limit_deg"]
    form.set_value("headings", "12")
    form.set_value("limit_deg", "0.2")
    values = form.validate()
    assert values.headings == 12 and values.limit_deg == 0.2 and isinstance(values.dwell_s, float)
    assert form.assignments() == ["headings=12", "limit_deg=0.2"]
    form.set_value("average_s", "inf")
    assert form.validate() is None and "average_s" in form.error.text()
