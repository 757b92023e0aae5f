# NFAC platform. `make help` lists the targets. Every target sets up .venv first if needed.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed

.DEFAULT_GOAL := help

help:  ## list the targets
	@grep -E '^[a-zA-Z_-]+:.*?## ' $(MAKEFILE_LIST) | awk 'BEGIN {FS = ":.*?## "}; {printf "  make %-12s %s\n", $$1, $$2}'

$(STAMP): pyproject.toml constraints.txt
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -c constraints.txt -e '.[test]'
	touch $(STAMP)

setup: $(STAMP)  ## create .venv and install the platform with pinned versions

run: $(STAMP)  ## the main job: the quick Figure 2 campaign (runs/quick/), then its report
	$(BIN)/nfac-campaign campaign=quick
	$(BIN)/nfac-report runs/quick

test: $(STAMP)  ## lint and the fast test suite
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/pytest

test-slow: $(STAMP)  ## the slow tests (learning evidence)
	$(BIN)/pytest -m slow

bench: $(STAMP)  ## the benchmarks (print ratios; not timed tests)
	$(BIN)/python benchmarks/bench_envs.py
	$(BIN)/python benchmarks/bench_train.py
	$(BIN)/python benchmarks/bench_campaign.py

SAMPLE ?= 24
SEED   ?= 0
TESTS  ?= HEAD
$(VENV)/.mutation: $(STAMP)
	$(BIN)/pip install -q -c constraints.txt -e '.[test,mutation]'
	touch $@

mutation: $(VENV)/.mutation  ## sampled mutation testing (cosmic-ray): SAMPLE=24 SEED=0 TESTS=<rev>
	$(BIN)/python mutation/run.py --sample $(SAMPLE) --seed $(SEED) --tests $(TESTS)

format: $(STAMP)  ## format and autofix with ruff
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

lock:  ## regenerate constraints.txt from the current .venv
	$(BIN)/pip freeze --exclude-editable | grep -v '^-e' > constraints.txt

.PHONY: help setup run test test-slow bench mutation format lock
