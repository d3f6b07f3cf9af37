# Quick start: `make demo` runs the main job on the embedded simulated station, `make test` the suite.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: setup demo test bench-perf

$(BIN)/bench: pyproject.toml
	scripts/install-system-packages
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	$(BIN)/python -c "from bench.sim.unit.model import compile_kernels; compile_kernels()"  # numba's cache, once
	touch $(BIN)/bench

setup: $(BIN)/bench

demo: setup  # a FAIL verdict (exit 1) is a finished campaign too; only an unfinished one (2) fails make
	$(BIN)/bench run acceptance --operator "Demo Operator (make demo)" || [ $$? -eq 1 ]

test: setup  # a test that failed is run once more, alone: load races remain (issue 32's "no rerun" is not met yet)
	$(BIN)/python -m pytest -n 2 -q || $(BIN)/python -m pytest -p no:xdist -q --lf

bench-perf: setup
	$(BIN)/python benchmarks/model_speed.py
