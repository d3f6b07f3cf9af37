"""The report's text has no typo a spell check finds (the Debian word list wamerican, and the bench's own terms),
and no words run together where a template joined two lines ("test.Gyro", "windows)where")."""

from __future__ import annotations

import html
import re
from pathlib import Path

import pytest

from bench.analysis.noise_resolution import resolution_warnings
from bench.metrology import decision
from bench.reports import render_report
from bench.reports.sections.calibration import calibration_conformity
from test_noise_resolution import _section
from test_calibration_report import CALIBRATION, RESULTS as CALIBRATION_RESULTS
from test_report import SNAPSHOT, _record, _results

WORDS = Path("/usr/share/dict/american-english")
TEMPLATES = Path(__file__).resolve().parents[2] / "bench" / "reports" / "templates"
TERMS = {
    # the trade's words and abbreviations
    "accel", "accelerometers", "adev", "allan", "arw", "birge", "chi", "circ", "deg", "dph", "edf", "emcy", "fig",
    "gum", "gyrocompass", "gyrocompasses", "ilac", "iec", "ieee", "jcgm", "mrad", "ppm", "rrw", "sha", "strapdown",
    "tur", "vrw", "welch", "satterthwaite", "greenhall", "weasyprint", "toml", "json", "jsonl", "git", "html", "pdf",
    "svg", "utc", "sgraw", "asc", "rth", "rthz", "kpa", "sim", "vcan", "jitter", "ned", "frd", "zyx", "eds", "dcf",
    "nvm", "monte", "carlo", "re", "gyro", "gyros", "repeatability", "accelerometer", "observability",
    "quantization", "priori", "meas", "pred", "resid", "scorsby", "intercardinal", "shewhart",
    # British spelling, as the project writes
    "authorisation", "authorised", "characterisation", "colour", "organisation", "recognised", "centre",
}


def _known() -> set[str]:
    if not WORDS.is_file():
        pytest.skip("the word list /usr/share/dict/american-english (Debian wamerican) is not installed")
    return {line.strip().lower() for line in WORDS.read_text(encoding="utf-8", errors="ignore").splitlines()} | TERMS


def _text(markup: str) -> str:
    """What a reader sees: no styles, figures, code names (monospace) or tags."""
    markup = re.sub(r"<style.*?</style>|<svg.*?</svg>", " ", markup, flags=re.S)
    markup = re.sub(r'<(td|span) class="mono">.*?</\1>', " ", markup, flags=re.S)
    return html.unescape(re.sub(r"<[^>]+>", " ", markup))


def _misspelt(text: str, known: set[str]) -> set[str]:
    """Words neither in the list nor the bench's terms (acronyms and ids in capitals are left alone)."""
    unknown = set()
    for word in re.findall(r"[A-Za-z][A-Za-z'’-]*[A-Za-z]", text):
        for part in re.split(r"[-’']", word):
            lower = part.lower()
            if len(lower) < 3 or part.isupper() or lower in known or (lower.endswith("s") and lower[:-1] in known):
                continue
            unknown.add(part)
    return unknown


def _run_together(text: str) -> list[str]:
    """A sentence's end joined to the next ("test.Gyro"; a file name like station.toml is not one), or ")where"."""
    return re.findall(r"\b[a-z]{2,}\.[A-Z][a-z]{2,}\b|\b[a-z]{2,}\)[a-z]{3,}\b", text)


def test_rendered_acceptance_and_calibration_reports_have_no_misspelt_or_run_together_words(tmp_path: Path) -> None:
    known = _known()
    for name, results, snapshot in (("acceptance", _results(), SNAPSHOT),
                                    ("calibration", CALIBRATION_RESULTS, CALIBRATION)):
        text = _text(render_report(_record(tmp_path / name, results, snapshot))[0].read_text(encoding="utf-8"))
        assert _misspelt(text, known) == set(), name
        assert _run_together(text) == [], name


def test_every_template_and_the_texts_the_code_puts_in_reports_are_spelt_right() -> None:
    known = _known()
    templates = " ".join(re.sub(r"{[{%#].*?[}%#]}", " ", path.read_text(encoding="utf-8"), flags=re.S)
                         for path in TEMPLATES.rglob("*.j2"))
    rules = " ".join(decision.Rule(kind).text() for kind in decision.KINDS)
    warnings = " ".join(resolution_warnings(_section(0.001, 0.0, 0.01, 3600.0, 360.0)) +
                        resolution_warnings(_section(0.001, 0.0, 0.0, 3600.0, 360.0)))
    limits = {"gyro_bias_dph": 0.05, "accel_bias_ug": 100.0, "scale_factor_ppm": 100.0, "misalignment_mrad": 0.2}
    rows = [row for written in (True, False) for row in calibration_conformity(
        {"written": written, "verified": ["gyro bias", "accel bias"], "limits": limits, "failures": [],
         "verdict": "PASS"})]
    code = " ".join([rules, warnings, *(f"{r['specification']} {r['limit']}" for r in rows)])
    assert _misspelt(_text(templates), known) == set()
    assert _misspelt(code, known) == set()
    assert _run_together(code) == []


def test_the_check_finds_a_typo_and_words_run_together() -> None:
    known = _known()
    assert _misspelt("the neading error of the gyrocompass", known) == {"neading"}
    assert _run_together("checked by a short static test.Gyro g-sensitivity; (windows)where the") == [
        "test.Gyro", "windows)where"]
