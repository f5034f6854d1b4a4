# curveguard: every target creates the virtual environment and installs what it needs first.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test test-all bench lint format clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

demo: $(STAMP)  ## the main job on the embedded default
	$(BIN)/curveguard demo --out out/demo

test: $(STAMP)  ## the whole default test suite (fast)
	$(BIN)/python -m pytest -q -m "not slow"

test-all: $(STAMP)  ## default suite plus the slow checks
	$(BIN)/python -m pytest -q

bench: $(STAMP)  ## benchmarks; results in benchmarks/results/ (see BENCHMARKS.md)
	$(BIN)/python -m pip install --quiet -e '.[dev,bench]'
	$(BIN)/python benchmarks/bench_planner.py
	$(BIN)/python benchmarks/studies.py
	$(BIN)/python benchmarks/bench_roads.py
	$(BIN)/python benchmarks/bench_matching.py
	$(BIN)/python benchmarks/bench_render.py
	$(BIN)/python benchmarks/bench_perception.py
	$(BIN)/python benchmarks/bench_pipeline.py
	$(BIN)/python benchmarks/bench_warnings.py

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/ruff format --check src tests benchmarks
	$(BIN)/mypy
	$(BIN)/lint-imports

format: $(STAMP)
	$(BIN)/ruff format src tests benchmarks
	$(BIN)/ruff check --fix src tests benchmarks

clean:
	rm -rf $(VENV) out .pytest_cache .mypy_cache .ruff_cache
