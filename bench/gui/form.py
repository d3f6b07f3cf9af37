"""A procedure's parameter form, built from its declared PARAMETERS: units, limits, validation.

The form holds text as the operator typed it; the engine's own :meth:`Parameters.resolve` judges
it, so the GUI and ``bench run --param`` refuse exactly the same values with the same message.
"""

from __future__ import annotations

from typing import Any

from PyQt6.QtCore import Qt
from PyQt6.QtWidgets import (
    QCheckBox, QComboBox, QFormLayout, QGridLayout, QGroupBox, QHBoxLayout, QLabel, QLineEdit, QVBoxLayout, QWidget,
)

from bench.checked_toml import ConfigError
from bench.parameters import Parameter, Parameters

_INVALID = "QLineEdit { background: #ffd6d6; }"


GROUPS = ("campaign", "timing", "table position", "acceptance")
"""The form's boxes, in this order (a procedure declares no groups: they follow from names and units)."""
TABLE_AXES = ("outer", "middle", "inner")


def group_of(p: Parameter) -> str:
    """Which box a parameter goes in: acceptance limits and rules, times, table positions, the rest."""
    if p.name.startswith("limit") or "rule" in p.name or "risk" in p.name or "guard" in p.name:
        return "acceptance"
    if p.name.split("_")[0] in TABLE_AXES:
        return "table position"
    if p.unit in ("s", "min", "h"):
        return "timing"
    return "campaign"


class ParameterForm(QWidget):
    def __init__(self, parameters: Parameters, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.parameters = parameters
        self.fields: dict[str, QWidget] = {}
        self.labels: dict[str, QLabel] = {}
        self.boxes: dict[str, QGroupBox] = {}
        boxes = QGridLayout()
        boxes.setContentsMargins(0, 0, 0, 0)
        for p in parameters:
            group = group_of(p)
            if group not in self.boxes:
                self.boxes[group] = QGroupBox(group, self)
                QFormLayout(self.boxes[group])
            self.boxes[group].layout().addRow(*self._row(p))
        self.grid = boxes
        self.columns = 0
        self.set_columns(2)
        self.error = QLabel("")
        self.error.setObjectName("form-error")
        self.error.setWordWrap(True)
        self.error.setStyleSheet("color: #b00000;")
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addLayout(boxes)
        layout.addWidget(self.error)
        layout.addStretch(1)

    def set_columns(self, columns: int) -> None:
        """The group boxes in one column (a narrow panel) or two (room enough for all the fields at once)."""
        if columns == self.columns:
            return
        self.columns = columns
        for index, group in enumerate(g for g in GROUPS if g in self.boxes):
            self.grid.addWidget(self.boxes[group], index // columns, index % columns, Qt.AlignmentFlag.AlignTop)
        for column in range(2):
            self.grid.setColumnStretch(column, 1 if column < columns else 0)

    def set_read_only(self, read_only: bool) -> None:
        """While a campaign runs: every value stays readable, none can change."""
        for editor in self.fields.values():
            if isinstance(editor, QLineEdit):
                editor.setReadOnly(read_only)
            else:
                editor.setEnabled(not read_only)

    def _row(self, p: Parameter) -> tuple[QLabel, QHBoxLayout]:
        """A field's label, editor and unit; its limits, unit and description as the tooltip."""
        editor = self._editor(p)
        self.fields[p.name] = editor
        row = QHBoxLayout()
        row.addWidget(editor, 1)
        unit = QLabel(p.unit)
        unit.setMinimumWidth(unit.fontMetrics().horizontalAdvance("deg") + 4)
        row.addWidget(unit)
        label = QLabel(p.name)
        self.labels[p.name] = label
        hint = p.describe() + (f" — {p.doc}" if p.doc else "")
        for widget in (label, editor, unit):
            widget.setToolTip(hint)
        return label, row

    def _editor(self, p: Parameter) -> QWidget:
        if p.choices is not None:
            box = QComboBox()
            box.addItems(p.choices)
            box.setCurrentText(str(p.default))
            return box
        if p.kind is bool:
            check = QCheckBox()
            check.setChecked(bool(p.default))
            return check
        edit = QLineEdit(f"{p.default:g}" if p.kind is float else str(p.default))
        edit.setMinimumWidth(edit.fontMetrics().horizontalAdvance("0.000000") + 12)
        edit.textChanged.connect(lambda text, p=p, edit=edit: self._check_one(p, edit, text))
        return edit

    def set_value(self, name: str, value: Any) -> None:
        editor = self.fields[name]
        if isinstance(editor, QComboBox):
            editor.setCurrentText(str(value))
        elif isinstance(editor, QCheckBox):
            editor.setChecked(bool(value))
        else:
            editor.setText(str(value))

    def texts(self) -> dict[str, str]:
        """Each field as text, as ``--param NAME=VALUE`` would give it."""
        out = {}
        for name, editor in self.fields.items():
            if isinstance(editor, QComboBox):
                out[name] = editor.currentText()
            elif isinstance(editor, QCheckBox):
                out[name] = "true" if editor.isChecked() else "false"
            else:
                out[name] = editor.text()
        return out

    def validate(self) -> dict[str, Any] | None:
        """The resolved parameters, or None with the error shown under the form."""
        try:
            values = self.parameters.resolve(self.texts())
        except ConfigError as exc:
            self.error.setText(str(exc))
            return None
        self.error.setText("")
        return values

    def assignments(self) -> list[str]:
        """Only the values that differ from the defaults, as NAME=VALUE (what the record shows as given)."""
        values = self.parameters.resolve(self.texts())
        return [f"{name}={text}" for (name, text) in self.texts().items()
                if values[name] != self.parameters.declared[name].default]

    def _check_one(self, p: Parameter, edit: QLineEdit, text: str) -> None:
        try:
            p.parse(text)
        except ConfigError as exc:
            edit.setStyleSheet(_INVALID)
            self.error.setText(str(exc))
            return
        edit.setStyleSheet("")
        if self.error.text().startswith(f"parameter: {p.name}:"):
            self.error.setText("")
