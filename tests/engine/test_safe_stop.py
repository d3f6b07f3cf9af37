"""The safe stop: the step in progress finishes, clean-up runs, no quick stop, no further step."""

import threading

from bench.engine.engine import Engine
from bench.engine.events import State, StateChanged, StepFinished


def gated(entered: threading.Semaphore, release: threading.Semaphore, steps: int):
    def procedure(ctx, params):
        ctx.plan([f"position {i}" for i in range(steps)])

        def inside() -> None:
            entered.release()
            assert release.acquire(timeout=10)
        for i in range(steps):
            ctx.step(f"position {i}", inside)
    return procedure


def test_a_safe_stop_finishes_the_step_cleans_up_and_never_quick_stops():
    entered, release = threading.Semaphore(0), threading.Semaphore(0)
    calls, events = [], []
    engine = Engine(gated(entered, release, 5), {}, quick_stop=lambda: calls.append("quick stop"),
                    cleanup=lambda: calls.append("cleanup"))
    engine.bus.subscribe(events.append)
    engine.start()
    assert entered.acquire(timeout=10)          # inside step 0
    engine.stop()
    assert engine.state is State.STOPPING
    release.release()                           # step 0 runs to its end
    assert engine.wait(10) is State.FAILED
    assert calls == ["cleanup"]
    assert [e.index for e in events if isinstance(e, StepFinished)] == [0]
    changes = [e for e in events if isinstance(e, StateChanged)]
    assert [e.state for e in changes] == [State.RUNNING, State.STOPPING, State.FAILED]
    assert changes[-1].detail == "stopped by the operator"
    assert not entered.acquire(timeout=0.2)     # no step after the stop


def test_a_safe_stop_while_paused_ends_the_run_and_an_abort_overrides_a_stop():
    entered, release = threading.Semaphore(0), threading.Semaphore(0)
    engine = Engine(gated(entered, release, 3), {})
    engine.start()
    assert entered.acquire(timeout=10)
    engine.pause()
    release.release()
    for _ in range(200):
        if engine.state is State.PAUSED:
            break
        threading.Event().wait(0.01)
    engine.stop()
    assert engine.wait(10) is State.FAILED

    calls = []
    engine = Engine(gated(entered, release, 3), {}, quick_stop=lambda: calls.append("quick stop"))
    engine.start()
    assert entered.acquire(timeout=10)
    engine.stop()
    engine.abort()                              # the operator escalates: quick stop at once
    assert calls == ["quick stop"] and engine.state is State.ABORTING
    release.release()
    assert engine.wait(10) is State.FAILED


def test_the_engine_says_why_it_ended():
    entered, release = threading.Semaphore(0), threading.Semaphore(0)
    engine = Engine(gated(entered, release, 3), {})
    engine.start()
    assert entered.acquire(timeout=10)
    engine.stop()
    release.release()
    engine.wait(10)
    assert engine.detail == "stopped by the operator"
    engine = Engine(gated(entered, release, 3), {})
    engine.start()
    assert entered.acquire(timeout=10)
    engine.abort()
    release.release()
    engine.wait(10)
    assert engine.detail == "aborted by the operator"
