"""``scripts/install-system-packages`` waits for another apt or dpkg holding the lock instead of failing at once
(issue 30: `make demo` failed while an updater ran). apt-get and dpkg-query are stand-ins on PATH that record
what they were asked; nothing is installed."""

import os
import subprocess
from pathlib import Path

import pytest

SCRIPT = Path(__file__).parents[2] / "scripts" / "install-system-packages"


@pytest.fixture
def fake_apt(tmp_path):
    bin_dir, calls = tmp_path / "bin", tmp_path / "calls"
    bin_dir.mkdir()
    for name, body in (("dpkg-query", "exit 1"),  # every package missing
                       ("apt-get", f'echo "$*" >> {calls}'), ("sudo", '"$@"'), ("id", "echo 0")):
        (bin_dir / name).write_text(f"#!/bin/sh\n{body}\n")
        (bin_dir / name).chmod(0o755)
    return bin_dir, calls


@pytest.mark.parametrize("wait, expected", [(None, "600"), ("42", "42")])
def test_every_apt_call_waits_for_the_lock(fake_apt, wait, expected):
    bin_dir, calls = fake_apt
    env = {**os.environ, "PATH": f"{bin_dir}:/usr/bin:/bin"}
    env.pop("APT_LOCK_WAIT_S", None)
    if wait is not None:
        env["APT_LOCK_WAIT_S"] = wait
    done = subprocess.run(["bash", str(SCRIPT)], env=env, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    lines = calls.read_text().splitlines()
    assert [line.split()[2] for line in lines] == ["update", "install"]
    assert all(line.startswith(f"-o DPkg::Lock::Timeout={expected} ") for line in lines), lines
    assert f"waiting up to {expected} s" in done.stderr
