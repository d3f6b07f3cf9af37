"""The command line in a real terminal (tmux): what a person sees after typing a command, prompt and all."""

import shutil
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[2]
BENCH = Path(sys.executable).parent / "bench"

pytestmark = pytest.mark.skipif(shutil.which("tmux") is None or not BENCH.exists(),
                                reason="tmux (scripts/install-system-packages) and the venv's bench are needed")


class Terminal:
    """A detached tmux session of 160x50 running bash in the repository."""

    def __init__(self) -> None:
        self.name = f"bench-test-{uuid.uuid4().hex[:8]}"
        subprocess.run(["tmux", "new-session", "-d", "-s", self.name, "-x", "160", "-y", "50", "-c", str(ROOT),
                        "bash --norc --noprofile"], check=True)

    def type(self, line: str) -> None:
        subprocess.run(["tmux", "send-keys", "-t", self.name, line, "Enter"], check=True)

    def screen(self) -> str:
        return subprocess.run(["tmux", "capture-pane", "-p", "-J", "-t", self.name], capture_output=True, text=True,
                              check=True).stdout

    def wait_for(self, start: str, timeout: float = 180.0) -> str:
        """The screen once a line begins with ``start`` (not the echo of the command typed)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            screen = self.screen()
            if any(line.startswith(start) for line in screen.splitlines()):
                return screen
            time.sleep(0.2)
        raise AssertionError(f"no line began with {start!r}:\n{self.screen()}")

    def close(self) -> None:
        subprocess.run(["tmux", "kill-session", "-t", self.name], check=False)


@pytest.fixture
def terminal():
    term = Terminal()
    yield term
    term.close()


def test_a_bad_number_in_a_terminal_is_one_error_line_and_the_prompt_comes_back(terminal):
    terminal.type(f"{BENCH} simulate --unit fixtures/units/sim-paper.toml --heading nan; echo exit=$?")
    screen = terminal.wait_for("exit=")
    assert "exit=2" in screen and "Traceback" not in screen
    assert [line for line in screen.splitlines() if line.startswith("bench: error:")] == \
        ["bench: error: simulate: argument --heading: expected a finite number in [-360, 360] deg, got 'nan'"]


def test_unit_stream_in_a_terminal_shows_attitude_and_raw_rates_and_a_summary(terminal):
    terminal.type(f"{BENCH} unit stream --station fixtures/stations/sim.toml --seconds 3 --raw-rate 10; "
                  "echo exit=$?")
    screen = terminal.wait_for("exit=")
    assert "exit=0" in screen, screen
    assert "heading" in screen and "gyro" in screen and "accel" in screen      # attitude kept on with --raw-rate
    assert "messages (" in screen and " attitude, " in screen
    summary = next(line for line in screen.splitlines() if "messages (" in line)
    attitude = int(summary.split("(")[1].split()[0])
    assert attitude > 0
