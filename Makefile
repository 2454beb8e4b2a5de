# Two entry points for a fresh machine: `make demo` (main job) and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test install lint schemas bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e ".[dev]"
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/skillspec run skills/runs/bt_object_a.yaml --out runs/demo

test: $(STAMP)
	$(BIN)/python -m pytest -n 2 -q

lint: $(STAMP)
	$(BIN)/ruff check skillspec tests benchmarks

schemas: $(STAMP)
	$(BIN)/skillspec schema --all --out schemas

bench: $(STAMP)
	$(BIN)/python benchmarks/bt_tick.py
	$(BIN)/python benchmarks/sim_loop.py
	$(BIN)/python benchmarks/episode_loop.py

clean:
	rm -rf $(VENV) runs .pytest_cache
