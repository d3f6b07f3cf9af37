"""The acceptance report: rendered from a record directory alone, offline, with what a lab signs."""

from __future__ import annotations

import hashlib
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bench.checked_toml import ConfigError
from bench.reports import render_report
from bench.reports.offline import offline_fetcher

SERIAL = "SIM-PAPER-0001"
EVENTS = [{"type": "StepStarted", "name": "position 1"}, {"type": "StepFinished", "name": "position 1"},
          {"type": "StepStarted", "name": "position 2"}, {"type": "StepStarted", "name": "position 2"},
          {"type": "StepFinished", "name": "position 2"}, {"type": "StepStarted", "name": "position 3"},
          {"type": "StateChanged", "state": "finished", "wall_time": 1797192237.0}]
RAW = {"unit.sgraw": b"\xaa\x55raw serial bytes\x00\x01", "can.asc": b"(0.000) vcan0 181#0011223344556677\n",
       "results.jsonl": b'{"key": "position 1"}\n',
       "events.jsonl": "".join(json.dumps(e) + "\n" for e in EVENTS).encode() + b'{"torn'}


def _positions() -> list[dict[str, float]]:
    rows, i = [], 0
    for outer in (0.0, 90.0, 180.0, 270.0):
        for middle in (0.0, 45.0):
            rows.append({"outer_deg": outer, "middle_deg": middle, "inner_deg": 0.0,
                         "heading_error_deg": 0.3 * math.sin(0.7 * i + 0.3), "pitch_error_deg": 0.002 * i,
                         "roll_error_deg": -0.001 * i})
            i += 1
    return rows


def _run_to_run() -> dict:
    headings = list(np.random.default_rng(7).normal(0.05, 0.05, 26))
    sigma = float(np.std(headings, ddof=1))
    return {"n_runs": 26, "sigma_heading_deg": sigma, "spread_heading_deg": max(headings) - min(headings),
            "sigma_ci95_deg": [0.78 * sigma, 1.38 * sigma], "limit_sigma_deg": 0.054, "limit_spread_deg": 0.3,
            "verdict": "PASS", "headings_deg": headings}


def _results(static: bool = True) -> dict:
    results = {"procedure": "acceptance" if static else "run_to_run", "unit_serial": SERIAL, "latitude_deg": 51.53,
               "verdict": "PASS", "run_to_run": _run_to_run(), "started": "2026-12-13T08:00:00Z",
               "finished": "2026-12-13T11:30:00Z"}
    if static:
        positions = _positions()
        results["static_characteristic"] = {
            "max_abs_heading_error_deg": max(abs(p["heading_error_deg"]) for p in positions), "limit_deg": 0.34,
            "verdict": "PASS", "positions": positions}
        results["deviations"] = ["position 3 repeated after a table following-error fault"]
    results["measurements"] = _measurements(results)
    return results


def _measurements(results: dict) -> list[dict]:
    """The judged measurements as the engine records them (simple acceptance, no uncertainty of their own)."""
    from bench.engine.measurements import Spec

    specs = [(Spec("run-to-run sigma of heading", "deg", high=0.054, section="run_to_run", figure="sigma_heading_deg"),
              results["run_to_run"]["sigma_heading_deg"]),
             (Spec("run-to-run spread of heading", "deg", high=0.3, section="run_to_run", figure="spread_heading_deg"),
              results["run_to_run"]["spread_heading_deg"])]
    if "static_characteristic" in results:
        specs.append((Spec("static max |heading error|", "deg", high=0.34, section="static_characteristic",
                           figure="max_abs_heading_error_deg"),
                      results["static_characteristic"]["max_abs_heading_error_deg"]))
    return [spec.take(value, None).to_dict() for spec, value in specs]


LAB_STATION = Path(__file__).resolve().parents[2] / "fixtures" / "stations" / "socketcan-lab.toml"
PAPER_STATION = LAB_STATION.read_text().replace(
    'azimuth_uncertainty_deg = 0.01', 'azimuth_uncertainty_deg = 0.1').replace(
    'uncertainty_statement = "expanded"\ncoverage_factor = 2.0', 'uncertainty_statement = "bound"')
"""The lab's station, its north alignment certified to 0.1° as a bound (u = 0.0577°, U = 0.115°)."""
SNAPSHOT = {
    "procedure": "acceptance", "procedure_doc": "Static characteristic and run-to-run in one campaign.\n\nMore.",
    "parameters": {"passes": 3, "dwell_s": 60.0, "runs": 26},
    "unit": {"serial_number": SERIAL, "model": "SG-SIM", "firmware": "sim-1.0", "calibration_version": 7,
             "sample_rate_hz": 100.0, "protocol_version": 1},
    "station_file": "fixtures/stations/paper-table.toml", "station_text": PAPER_STATION,
    "software": {"version": "0.1.0", "commit": "b5ea7e2c0ffee"}, "started": "20261213T080000Z",
}


def _record(tmp_path: Path, results: dict, snapshot: dict = SNAPSHOT) -> Path:
    record = tmp_path / SERIAL / "20261213T080000Z"
    (record / "raw").mkdir(parents=True)
    (record / "results.json").write_text(json.dumps(results))
    (record / "snapshot.json").write_text(json.dumps(snapshot))
    for name, data in RAW.items():
        (record / ("raw" if name.endswith(".sgraw") else "") / name).write_bytes(data)
    return record


@pytest.fixture(scope="module")
def full_report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str, Path]:
    record = _record(tmp_path_factory.mktemp("full"), _results())
    html, pdf = render_report(record)
    return record, html.read_text(encoding="utf-8"), pdf


def test_html_states_verdicts_limits_identity_and_uncertainty(full_report: tuple[Path, str, Path]) -> None:
    _, html, _ = full_report
    for text in (SERIAL, "SG-SIM", "sim-1.0", "Static characteristic and run-to-run", "TT-2026-017", "2027-06-30", "b5ea7e2c0ffee",
                 "0.34°", "0.054°", "0.30°", "PASS", "ILAC-G8", "w = 0", "0.12°", "2.9:1", "0.225°",
                 "position 3 repeated", "Authorised by", "End of report ACC-SIM-PAPER-0001-20261213T080000Z",
                 "bench room 2", "dwell_s", "<svg", "2026-12-13 08:00:00 UTC"):
        assert text in html, text
    assert html.count("<svg") == 2


def test_deviations_come_from_results_and_the_event_log(full_report: tuple[Path, str, Path]) -> None:
    _, html, _ = full_report
    assert "position 3 repeated after a table following-error fault" in html
    assert "step &#34;position 2&#34; started 2 times" in html and "step &#34;position 3&#34; was aborted" in html
    assert "position 1&#34;" not in html


def test_html_lists_sha256_of_every_raw_record(full_report: tuple[Path, str, Path]) -> None:
    record, html, _ = full_report
    for name, data in RAW.items():
        assert hashlib.sha256(data).hexdigest() in html, name
    assert "raw/unit.sgraw" in html
    assert hashlib.sha256((record / "results.json").read_bytes()).hexdigest() in html


def test_pdf_has_pages_that_render(full_report: tuple[Path, str, Path], tmp_path: Path) -> None:
    _, _, pdf = full_report
    assert pdf.read_bytes().startswith(b"%PDF")
    if shutil.which("pdftoppm") is None:
        pytest.skip("pdftoppm (poppler-utils) is not installed")
    info = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True, check=True, timeout=30).stdout
    pages = int(next(line.split()[1] for line in info.splitlines() if line.startswith("Pages:")))
    assert pages >= 1
    text = subprocess.run(["pdftotext", "-f", "1", "-l", "1", str(pdf), "-"], capture_output=True, text=True,
                          check=True, timeout=30).stdout
    assert f"page 1 of {pages}" in text and "ACC-SIM-PAPER-0001-20261213T080000Z" in text
    subprocess.run(["pdftoppm", "-png", "-r", "50", "-f", "1", "-l", "1", "-singlefile", str(pdf),
                    str(tmp_path / "page1")], check=True, timeout=30)
    assert (tmp_path / "page1.png").stat().st_size > 1000


def test_run_to_run_only_renders_only_that_section(tmp_path: Path) -> None:
    snapshot = {**SNAPSHOT, "station_text": LAB_STATION.read_text(), "procedure": "run_to_run",
                "parameters": {"runs": 26, "average_s": 100.0}}
    results = _results(static=False)
    del results["finished"]
    html, pdf = render_report(_record(tmp_path, results, snapshot))
    text = html.read_text(encoding="utf-8")
    assert "Work finished</th><td>2026-12-13 20:03:57 UTC" in text  # the log's final state change
    assert "Run-to-run repeatability" in text and "Static characteristic<" not in text
    assert "100.0" in text and "0.010°" in text  # the lab table's 0.01° at k = 2, restated at k = 2
    assert text.count("<svg") == 1 and "0.054°" in text and "0.34°" not in text
    assert pdf.read_bytes().startswith(b"%PDF")


def test_fetcher_refuses_network_urls(tmp_path: Path) -> None:
    fetcher = offline_fetcher()
    with pytest.raises(ValueError, match="disallowed protocol"):
        fetcher.fetch("http://example.com/logo.png")
    local = tmp_path / "x.txt"
    local.write_text("ok")
    assert fetcher.fetch(local.as_uri()).read() == b"ok"


def test_missing_key_names_file_and_key(tmp_path: Path) -> None:
    results = _results()
    del results["static_characteristic"]["limit_deg"]
    with pytest.raises(ConfigError, match=r"results\.json: static_characteristic\.limit_deg"):
        render_report(_record(tmp_path, results))


def test_missing_results_is_a_config_error(tmp_path: Path) -> None:
    record = _record(tmp_path, _results())
    (record / "results.json").unlink()
    with pytest.raises(ConfigError, match=r"results\.json"):
        render_report(record)


def _bench(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bench.cli.main", *args], capture_output=True, text=True, check=False,
                          timeout=120)


def test_bench_report_cli(tmp_path: Path) -> None:
    good = _record(tmp_path / "good", _results(static=False))
    done = _bench("report", str(good))
    assert done.returncode == 0, done.stderr
    assert (good / "report.pdf").exists() and (good / "report.html").exists()
    broken = _record(tmp_path / "broken", _results())
    (broken / "results.json").write_text('{"procedure": "acceptance",')
    done = _bench("report", str(broken))
    assert done.returncode == 2
    assert "results.json" in done.stderr


MEASUREMENTS = [
    {"name": "run-to-run sigma of heading", "value": 0.0481, "unit": "deg", "low": None, "high": 0.054,
     "verdict": "PASS", "step": None, "uncertainty": None, "rule": "simple acceptance"},
    {"name": "heading error at outer 90 deg", "value": -0.41, "unit": "deg", "low": -0.34, "high": 0.34,
     "verdict": "FAIL", "step": "heading at outer 90 deg", "uncertainty": 0.0012, "rule": "simple acceptance"},
    {"name": "gyro x bias instability", "value": 0.0021, "unit": "deg/h", "low": None, "high": None,
     "verdict": "INFO", "step": None, "uncertainty": None, "rule": ""},
]


def test_every_measurement_is_in_the_table_with_its_limits_and_verdict(tmp_path: Path) -> None:
    results = {**_results(static=False), "measurements": MEASUREMENTS, "verdict": "FAIL"}
    html, _ = render_report(_record(tmp_path, results))
    text = html.read_text(encoding="utf-8")
    table = text[text.index("<h2>Measurements</h2>"):text.index("<h2>Conformity statement</h2>")]
    for fragment in ("run-to-run sigma of heading", "0.0481 deg", "≤ 0.054", "heading at outer 90 deg", "-0.41 deg",
                     "≥ -0.34, ≤ 0.34", "0.0012 deg", "gyro x bias instability", "no limit", "—"):
        assert fragment in table, fragment
    assert table.count('class="verdict fail"') == 1 and table.count('class="verdict pass"') == 1


def test_a_procedure_no_section_knows_still_gets_its_report(tmp_path: Path) -> None:
    results = {"procedure": "a_new_one", "unit_serial": SERIAL, "latitude_deg": 51.53, "verdict": "FAIL",
               "measurements": MEASUREMENTS}
    html, pdf = render_report(_record(tmp_path, results, {**SNAPSHOT, "procedure": "a_new_one"}))
    assert "heading error at outer 90 deg" in html.read_text(encoding="utf-8") and pdf.read_bytes().startswith(b"%PDF")


def test_a_measurement_with_a_bad_verdict_names_the_file_and_key(tmp_path: Path) -> None:
    results = {**_results(static=False), "measurements": [{**MEASUREMENTS[0], "verdict": "MAYBE"}]}
    with pytest.raises(ConfigError, match=r"results\.json: measurements\[0\]\.verdict"):
        render_report(_record(tmp_path, results))


def test_a_relative_record_path_renders(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    record = _record(tmp_path, _results(static=False))
    monkeypatch.chdir(tmp_path)
    html, pdf = render_report(record.relative_to(tmp_path))
    assert pdf.is_absolute() and pdf.read_bytes().startswith(b"%PDF")


def test_the_lock_file_is_not_digested(tmp_path: Path) -> None:
    record = _record(tmp_path, _results(static=False))
    (record / ".lock").write_text("12345")
    html, _ = render_report(record)
    assert ".lock" not in html.read_text(encoding="utf-8")


def test_a_station_text_the_station_loader_refuses_names_the_snapshot_and_key(tmp_path: Path) -> None:
    snapshot = {**SNAPSHOT, "station_text": PAPER_STATION.replace("latitude_deg = 51.53", "latitude_deg = 123.0")}
    with pytest.raises(ConfigError, match=r"snapshot\.json: station_text: .*site\.latitude_deg"):
        render_report(_record(tmp_path, _results(), snapshot))
