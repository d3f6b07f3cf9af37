"""A procedure's parameter form, built from its declared PARAMETERS: units, limits, validation.

The form holds text as the operator typed it; the engine's own :meth:`Parameters.resolve` judges
it, so the GUI and ``bench run --param`` refuse exactly the same values with the same message.
"""

from __future__ import annotations

from typing import Any

from PyQt6.QtWidgets import QCheckBox, QComboBox, QFormLayout, QHBoxLayout, QLabel, QLineEdit, QWidget

from bench.config import ConfigError
from bench.engine.parameters import Parameter, Parameters

_INVALID = "QLineEdit { background: #ffd6d6; }"


class ParameterForm(QWidget):
    def __init__(self, parameters: Parameters, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.parameters = parameters
        self.fields: dict[str, QWidget] = {}
        layout = QFormLayout(self)
        for p in parameters:
            editor = self._editor(p)
            self.fields[p.name] = editor
            row = QHBoxLayout()
            row.addWidget(editor, 1)
            unit = QLabel(p.unit)
            unit.setMinimumWidth(30)
            row.addWidget(unit)
            label = QLabel(p.name)
            hint = p.describe() + (f" — {p.doc}" if p.doc else "")
            label.setToolTip(hint)
            editor.setToolTip(hint)
            layout.addRow(label, row)
        self.error = QLabel("")
        self.error.setObjectName("form-error")
        self.error.setWordWrap(True)
        self.error.setStyleSheet("color: #b00000;")
        layout.addRow(self.error)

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
