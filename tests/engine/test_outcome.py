"""Verdicts are an enum (bench.outcome.Outcome) and records keep the strings they always had."""

from __future__ import annotations

import json
from dataclasses import asdict

from bench.engine.measurements import Spec
from bench.history.entry import VERDICTS
from bench.outcome import Outcome


def test_a_judged_measurement_carries_an_outcome_and_writes_the_old_string():
    passed = Spec("heading error", "deg", high=0.34).take(0.31, None)
    failed = Spec("heading error", "deg", high=0.34).take(0.40, None)
    unjudged = Spec("temperature", "degC").take(21.0, None)
    assert (passed.verdict, failed.verdict, unjudged.verdict) == (Outcome.PASS, Outcome.FAIL, Outcome.INFO)
    assert all(isinstance(m.verdict, Outcome) for m in (passed, failed, unjudged))
    written = json.loads(json.dumps(asdict(passed)))
    assert written["verdict"] == "PASS" and type(written["verdict"]) is str


def test_a_verdict_read_back_from_an_old_record_is_the_member():
    assert Outcome("PASS") is Outcome.PASS and "UNFINISHED" == Outcome.UNFINISHED
    assert [str(v) for v in VERDICTS] == ["PASS", "FAIL", "UNFINISHED"]


def test_exit_codes_are_decided_in_one_place():
    from bench.campaign.runner import EXIT_FAIL, EXIT_PASS, EXIT_UNFINISHED
    from bench.cli.arguments import fail
    from bench.outcome import EXIT_CODES, ExitCode

    assert [EXIT_CODES[v] for v in VERDICTS] == [EXIT_PASS, EXIT_FAIL, EXIT_UNFINISHED] == [0, 1, 2]
    assert fail("bad input") is ExitCode.UNFINISHED
    assert json.dumps({"exit_code": ExitCode.UNFINISHED}) == '{"exit_code": 2}'
