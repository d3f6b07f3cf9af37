"""sim-paper on sim-kpa5, end to end through the real station: the report states the lab, the operator, each
verdict's rule, the acceptance limit applied, the coverage interval with its budget, the TUR and the specific
risk, beside the paper; and an auditor's own code recomputes every risk and interval from the record alone."""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from scipy.stats import bartlett, chi2

ROOT = Path(__file__).resolve().parents[2]
SHORT = ["static.passes=2", "static.outer_step_deg=180", "static.middle_max_deg=60", "static.middle_step_deg=60",
         "static.inner_step_deg=180", "static.dwell_s=60", "static.average_s=10", "run_to_run.runs=5",
         "run_to_run.average_s=10"]
TAIL = (1 - 0.9545) / 2


@pytest.fixture(scope="module")
def record(tmp_path_factory: pytest.TempPathFactory) -> Path:
    tmp_path = tmp_path_factory.mktemp("kpa5")
    args = [a for p in SHORT for a in ("--param", p)]
    done = subprocess.run([sys.executable, "-m", "bench.cli.main", "run", "acceptance", "--station",
                           "fixtures/stations/sim-kpa5.toml", *args, "--param", "decision_rule=guarded-acceptance",
                           "--operator", "O. Perator", "--out", str(tmp_path / "record"),
                           "--history", str(tmp_path / "history.sqlite")],
                          cwd=ROOT, capture_output=True, text=True, timeout=900,
                          env={**os.environ, "BENCH_SIM_NVM": str(tmp_path / "nvm")})
    assert done.returncode in (0, 1), done.stderr
    if os.environ.get("BENCH_KEEP_AUDIT"):
        Path(os.environ["BENCH_KEEP_AUDIT"]).write_text((tmp_path / "record" / "results.json").read_text())
    return tmp_path / "record"


def _measurement(results: dict, name: str) -> dict:
    return next(m for m in results["measurements"] if m["name"] == name)


def test_a_kpa5_acceptance_report_states_rule_limit_interval_tur_and_risk(record: Path) -> None:
    results = json.loads((record / "results.json").read_text())
    static = _measurement(results, "static max |heading error|")
    budget = results["static_characteristic"]["budget"]
    low, high = static["interval"]
    assert static["acceptance_high"] == pytest.approx(static["high"] - (high - static["value"]))
    assert static["rule"].startswith("guarded acceptance") and static["statement"] in (
        "pass", "conditional pass", "conditional fail", "fail")
    html = (record / "report.html").read_text(encoding="utf-8")
    for text in ("Bench Simulation Laboratory", "SIM-0000", "<th>Operator</th><td>O. Perator</td>",
                 "SIM-TT-0001, due 2027-12-31", "guarded acceptance (ILAC-G8:2019, w = U",
                 "Uncertainty budget of the maximum |heading error|", "Uncertainty budget of σ",
                 "(reduced method)", "2 passes instead of the paper&#39;s 3", "5 runs instead of the paper&#39;s 26"):
        assert text in html, text
    rows = re.findall(r"<tr><td>static max \|heading error\|</td>(.*?)</tr>", html, re.S)
    conformity = [[re.sub(r"<[^>]+>", "", c).strip() for c in re.findall(r"<td[^>]*>(.*?)</td>", r, re.S)]
                  for r in rows]
    [(_result, stated_u, seed, limit, applied, tur, risk, verdict)] = [c for c in conformity if len(c) == 8]
    assert seed == "0.34°" and limit == "0.34°" and tur == f"{0.34 / budget['U']:.1f}:1"
    if budget["k"] is None:   # asymmetric: both ends, no k
        assert "asymmetric" in stated_u and "k =" not in stated_u
    assert applied.startswith(f"{static['acceptance_high']:.3g}"[:4])
    assert re.fullmatch(r"(&lt; 0.01|[0-9.e-]+) % false (accept|reject)", risk)
    assert verdict.startswith(static["verdict"]) and static["statement"] in verdict
    assert "Before this report is signed" not in html  # lab and operator recorded, certificate not yet due


def _check_risk(measurement: dict, outside: float) -> None:
    """The record's specific risk against the auditor's P(true value outside the limit), within 10 %."""
    expected = outside if measurement["verdict"] == "PASS" else 1.0 - outside
    assert measurement["risk"] == pytest.approx(expected, rel=0.1, abs=0.003), measurement["name"]


def test_an_auditor_recomputes_every_risk_and_interval_from_the_record_alone(record: Path) -> None:
    results = json.loads((record / "results.json").read_text())
    runs = results["run_to_run"]
    # σ over n runs: χ² with n − 1 degrees of freedom
    headings = np.asarray(runs["deviations_deg"])
    n, s = headings.size, float(np.std(headings, ddof=1))
    sigma, limit = _measurement(results, "run-to-run sigma of heading"), runs["limit_sigma_deg"]
    _check_risk(sigma, float(chi2.cdf((n - 1) * s ** 2 / limit ** 2, n - 1)))
    ends = s * np.sqrt((n - 1) / chi2.ppf([1 - TAIL, TAIL], n - 1))
    assert sigma["interval"] == pytest.approx(list(ends), rel=0.1)
    assert sigma["acceptance_high"] == pytest.approx(limit * math.sqrt(chi2.ppf(TAIL, n - 1) / (n - 1)), rel=0.1)
    rng = np.random.default_rng(12345)
    # the spread: the range of n normal runs, σ drawn from its χ², placed at the spread measured
    draws = s * np.sqrt((n - 1) / rng.chisquare(n - 1, (100_000, 1))) * rng.standard_normal((100_000, n))
    ranges = np.ptp(draws, axis=1)
    ranges += runs["spread_heading_deg"] - np.median(ranges)
    spread = _measurement(results, "run-to-run spread of heading")
    _check_risk(spread, float(np.mean(ranges > runs["limit_spread_deg"])))
    assert spread["uncertainty"] == pytest.approx(np.std(ranges), rel=0.1)
    _audit_the_maximum(results, rng)


def _audit_the_maximum(results: dict, rng: np.random.Generator) -> None:
    """The maximum's distribution from the position-wise sensitivities: a covariance of the positions' errors
    (common components as outer products, the table's angles and the repeatability on the diagonal), drawn as
    one multivariate normal; sensitivities the auditor's own, from the table's rotations."""
    static = results["static_characteristic"]
    components = static["budget"]["reference_components"]
    passes = np.array([p["heading_passes_deg"] for p in static["positions"]], dtype=float)
    for i, p in enumerate(static["positions"]):  # a tracking pass that had not settled is left out, as stated
        passes[i, [j - 1 for j in p["unsettled_passes"]]] = np.nan
    angles = np.array([[p["outer_deg"], p["middle_deg"], p["inner_deg"]] for p in static["positions"]])
    for c in components:
        assert c["sensitivities"] == pytest.approx(_own_sensitivity(c["name"], angles), abs=1e-4), c["name"]
    level_roll = next(c for c in components if c["name"].startswith("level roll"))["sensitivities"]
    at = {tuple(a): k for k, a in enumerate(angles)}
    assert level_roll[at[(0.0, 60.0, 0.0)]] == pytest.approx(-level_roll[at[(0.0, -60.0, 0.0)]]) != 0.0
    counts = np.isfinite(passes).sum(axis=1)
    means, var = np.nanmean(passes, axis=1), np.nanvar(passes, axis=1, ddof=1)
    pooled = bartlett(*(row[np.isfinite(row)] for row in passes)).pvalue >= 0.01
    pooled_var = np.sum((counts - 1) * var) / np.sum(counts - 1)
    u_rep = np.sqrt(np.full_like(var, pooled_var) if pooled else var) / np.sqrt(counts)
    cov = np.diag(u_rep ** 2)
    for c in components:
        sens = np.asarray(c["sensitivities"])
        cov += c["u"] ** 2 * (np.outer(sens, sens) if c["common"] else np.diag(sens ** 2))
    draws = np.abs(rng.multivariate_normal(means, cov, 100_000)).max(axis=1)
    low, high = np.quantile(draws, [TAIL, 1 - TAIL])
    worst = _measurement(results, "static max |heading error|")
    value = worst["value"]
    assert value == pytest.approx(np.abs(means).max())
    assert (value - worst["interval"][0], worst["interval"][1] - value) == pytest.approx((value - low, high - value),
                                                                                        rel=0.1)
    _check_risk(worst, float(np.mean(draws > static["limit_deg"])))
    assert worst["acceptance_high"] == pytest.approx(static["limit_deg"] - (high - value), rel=0.1)


def _own_sensitivity(name: str, angles: np.ndarray) -> list[float]:
    """∂ heading / ∂ input by a forward difference of 1e-7 rad on body->NED = Rz Ry Rx (installation) ·
    Rz Ry Rx (table) (the station's nominal installation and mount are zero)."""
    def heading(d_install: np.ndarray, d_table: np.ndarray, d_mount: np.ndarray) -> np.ndarray:
        r = (Rotation.from_euler("ZYX", d_install) * Rotation.from_euler("ZYX", np.radians(angles) + d_table)
             * Rotation.from_rotvec(d_mount))
        return r.as_euler("ZYX")[:, 0]
    keys = {"azimuth": (0, 0), "level pitch": (0, 1), "level roll": (0, 2), "outer angle": (1, 0),
            "middle angle": (1, 1), "inner angle": (1, 2), "mount misalignment x": (2, 0),
            "mount misalignment y": (2, 1), "mount misalignment z": (2, 2)}
    group, j = next(v for k, v in keys.items() if name.startswith(k))
    delta = [np.zeros(3), np.zeros(3), np.zeros(3)]
    delta[group][j] = 1e-7
    diff = heading(*delta) - heading(np.zeros(3), np.zeros((1, 3)), np.zeros(3))
    return list(((diff + math.pi) % (2 * math.pi) - math.pi) / 1e-7)
