"""The engine's states, pause at step boundaries, abort with quick stop, clean-up, measurements."""

import threading

import pytest

from bench.checked_toml import ConfigError
from bench.engine.engine import Engine
from bench.engine.events import LogLine, Measurement, Progress, State, StateChanged, StepFinished
from bench.parameters import Parameter, Parameters, parse_assignments


class Gate:
    """Lets a test release a procedure's steps one by one."""

    def __init__(self) -> None:
        self.entered = threading.Semaphore(0)
        self.release = threading.Semaphore(0)

    def inside_step(self) -> None:
        self.entered.release()
        assert self.release.acquire(timeout=10)


def stepping(gate: Gate, steps: int):
    def procedure(ctx, params):
        ctx.plan([f"position {i}" for i in range(steps)])
        for i in range(steps):
            ctx.step(f"position {i}", gate.inside_step)
    return procedure


def recorded(engine: Engine) -> list:
    events = []
    engine.bus.subscribe(events.append)
    return events


def states(events) -> list[State]:
    return [e.state for e in events if isinstance(e, StateChanged)]


def test_a_run_goes_idle_running_finished_and_reports_progress():
    gate = Gate()
    cleaned = []
    engine = Engine(stepping(gate, 3), {}, cleanup=lambda: cleaned.append(True))
    events = recorded(engine)
    assert engine.state is State.IDLE
    engine.start()
    for _ in range(3):
        assert gate.entered.acquire(timeout=10)
        gate.release.release()
    assert engine.wait(10) is State.FINISHED
    assert states(events) == [State.RUNNING, State.FINISHED]
    assert [e.done for e in events if isinstance(e, Progress)] == [0, 1, 2, 3]
    assert cleaned == [True]


def test_pause_waits_for_the_end_of_the_step_and_resume_goes_on():
    gate = Gate()
    engine = Engine(stepping(gate, 3), {})
    events = recorded(engine)
    engine.start()
    assert gate.entered.acquire(timeout=10)     # inside step 0
    engine.pause()
    assert engine.state is State.PAUSING        # the step in progress is not interrupted
    gate.release.release()
    for _ in range(100):
        if engine.state is State.PAUSED:
            break
        threading.Event().wait(0.01)
    assert engine.state is State.PAUSED
    assert [e.index for e in events if isinstance(e, StepFinished)] == [0]
    assert not gate.entered.acquire(timeout=0.2)  # no new step while paused
    engine.resume()
    for _ in range(2):
        assert gate.entered.acquire(timeout=10)
        gate.release.release()
    assert engine.wait(10) is State.FINISHED
    assert states(events) == [State.RUNNING, State.PAUSING, State.PAUSED, State.RUNNING, State.FINISHED]


def test_abort_quick_stops_at_once_and_cleanup_still_runs():
    gate = Gate()
    calls = []
    engine = Engine(stepping(gate, 5), {}, quick_stop=lambda: calls.append("quick stop"),
                    cleanup=lambda: calls.append("cleanup"))
    events = recorded(engine)
    engine.start()
    assert gate.entered.acquire(timeout=10)
    engine.abort()
    assert calls == ["quick stop"]              # before the step even ends
    gate.release.release()
    assert engine.wait(10) is State.FAILED
    assert calls == ["quick stop", "cleanup"]
    assert states(events)[-2:] == [State.ABORTING, State.FAILED]
    assert "aborted" in [e for e in events if isinstance(e, StateChanged)][-1].detail
    assert not gate.entered.acquire(timeout=0.2)  # no step after the abort


def test_a_run_that_sees_the_abort_first_waits_for_the_quick_stop_before_it_cleans_up():
    """The station must not be cleaned up (and closed) under a table still stopping."""
    stopping, calls = threading.Event(), []

    def slow_quick_stop() -> None:
        stopping.set()
        threading.Event().wait(0.3)  # the drives decelerating
        calls.append("quick stop done")

    def procedure(ctx, p) -> None:  # noqa: ANN001
        while True:
            ctx.check()  # sees ABORTING at once, long before the quick stop returns

    engine = Engine(procedure, {}, quick_stop=slow_quick_stop, cleanup=lambda: calls.append("cleanup"))
    engine.start()
    aborter = threading.Thread(target=engine.abort)
    aborter.start()
    assert stopping.wait(10)
    assert engine.wait(10) is State.FAILED
    aborter.join(10)
    assert calls == ["quick stop done", "cleanup"]


def test_abort_while_paused_ends_the_run():
    gate = Gate()
    engine = Engine(stepping(gate, 3), {})
    engine.start()
    assert gate.entered.acquire(timeout=10)
    engine.pause()
    gate.release.release()
    for _ in range(100):
        if engine.state is State.PAUSED:
            break
        threading.Event().wait(0.01)
    engine.abort()
    assert engine.wait(10) is State.FAILED


def test_an_error_in_the_procedure_fails_the_run_with_its_reason_and_cleans_up():
    cleaned = []

    def broken(ctx, params):
        ctx.plan(["first"])
        ctx.step("first", lambda: 1 / 0)

    engine = Engine(broken, {}, cleanup=lambda: cleaned.append(True))
    events = recorded(engine)
    engine.start()
    assert engine.wait(10) is State.FAILED
    assert "ZeroDivisionError" in [e for e in events if isinstance(e, StateChanged)][-1].detail
    assert cleaned == [True]


def test_a_measurement_carries_its_limits_and_verdict():
    def measuring(ctx, params):
        ctx.plan(["static"])
        ctx.step("static", lambda: (ctx.measure("max heading error", 0.31, "deg", high=params["limit"]),
                                    ctx.measure("sigma", 0.06, "deg", high=0.054)) and None)

    engine = Engine(measuring, {"limit": 0.34})
    events = recorded(engine)
    engine.start()
    engine.wait(10)
    verdicts = {e.name: e.verdict for e in events if isinstance(e, Measurement)}
    assert verdicts == {"max heading error": "PASS", "sigma": "FAIL"}
    assert engine.context.verdict == "FAIL"
    recorded_step = engine.context.store.finished["static"]
    assert [m["name"] for m in recorded_step["measurements"]] == ["max heading error", "sigma"]
    assert all(m["step"] == "static" for m in recorded_step["measurements"])


def test_a_failing_subscriber_does_not_stop_the_run():
    engine = Engine(lambda ctx, params: None, {})
    engine.bus.subscribe(lambda event: 1 / 0)
    engine.start()
    assert engine.wait(10) is State.FINISHED


PARAMETERS = Parameters(
    Parameter("runs", int, 26, minimum=2, maximum=100, doc="power-on runs"),
    Parameter("dwell_s", float, 600.0, unit="s", minimum=0.0),
    Parameter("mode", str, "tracking", choices=("tracking", "realign")),
    Parameter("write", bool, False),
)


def test_parameters_validate_and_default():
    values = PARAMETERS.resolve(parse_assignments(["runs=10", "mode=realign", "write=true"]))
    assert dict(values) == {"runs": 10, "dwell_s": 600.0, "mode": "realign", "write": True}
    assert values.runs == 10 and isinstance(values.dwell_s, float) and values.write is True
    with pytest.raises(AttributeError, match="no parameter 'dwel_s'"):
        values.dwel_s


@pytest.mark.parametrize("assignment, key, expected", [
    ("runs=1", "runs", "an integer in [2, 100]"),
    ("runs=ten", "runs", "an integer"),
    ("dwell_s=-5", "dwell_s", ">= 0 s"),
    ("dwell_s=nan", "dwell_s", "a number"),
    ("dwell_s=inf", "dwell_s", "a number"),
    ("dwell_s=-infinity", "dwell_s", "a number"),
    ("mode=fast", "mode", "one of tracking, realign"),
    ("write=perhaps", "write", "true or false"),
    ("speed=2", "speed", "one of runs, dwell_s, mode, write"),
])
def test_bad_parameters_name_the_parameter_and_what_was_expected(assignment, key, expected):
    with pytest.raises(ConfigError) as error:
        PARAMETERS.resolve(parse_assignments([assignment]))
    assert key in str(error.value) and expected in str(error.value)


def test_malformed_assignment():
    with pytest.raises(ConfigError, match="NAME=VALUE"):
        parse_assignments(["runs"])


def test_an_error_is_one_line_for_the_operator_and_its_traceback_for_the_record():
    engine = Engine(lambda ctx, p: 1 / 0, {})
    events = recorded(engine)
    engine.start()
    assert engine.wait(10) is State.FAILED
    lines = [(e.level, e.text) for e in events if isinstance(e, LogLine)]
    assert lines[0] == ("error", "ZeroDivisionError: division by zero")
    assert lines[1][0] == "debug" and lines[1][1].startswith("Traceback")


def test_a_step_cut_short_by_the_abort_is_no_new_cause():
    gate = Gate()

    def procedure(ctx, p):  # a move that the quick stop interrupts raises its own fault
        gate.inside_step()
        raise RuntimeError("turntable bus: aborted by the operator (Ctrl-C)")

    engine = Engine(procedure, {})
    events = recorded(engine)
    engine.start()
    assert gate.entered.acquire(timeout=10)
    engine.abort("aborted by the operator (Ctrl-C)")
    gate.release.release()
    assert engine.wait(10) is State.FAILED and engine.detail == "aborted by the operator (Ctrl-C)"
    assert [e.level for e in events if isinstance(e, LogLine)] == ["warning"]
