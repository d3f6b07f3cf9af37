"""Every test gets its own simulated-unit memory: coefficients one test writes never reach another."""

import pytest

from bench.sim.station import NVM_DIRECTORY_ENV


@pytest.fixture(autouse=True)
def private_unit_memory(tmp_path_factory, monkeypatch):
    monkeypatch.setenv(NVM_DIRECTORY_ENV, str(tmp_path_factory.mktemp("sim-nvm")))
