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
	$(BIN)/python benchmarks/bench_fann.py

# The Figure 2 recreation's four studies (issue: Figure 2 at the paper's scale; docs/tuning.md).
# Each study's journal is committed under studies/, so a rerun on any fresh clone resumes it;
# the winner, re-evaluated on 16 fresh seeds, goes to sweeps/tuned/<agent>-<world>.yaml.
# Tuning seeds 10000-10007 and fresh seeds 20000-20015 are disjoint from the campaigns' (0-149).
STUDY   := $(BIN)/nfac-tune preset=original seed=10000 population=8 reevaluate.seed=20000 \
           reevaluate.population=16 reevaluate.top=3 sampler.seed=0 sampler.startup_trials=10 \
           pruner.startup_trials=5 progress=false
STUDY_TIMEOUT ?= null
study = $(STUDY) agent=$(1) env=$(2) storage=studies/$(1)-$(2).log out=runs/tune/$(1)-$(2) \
        export=sweeps/tuned/$(1)-$(2).yaml timeout=$(STUDY_TIMEOUT)

study-nfac-cartpole: $(STAMP)  ## the NFAC Cartpole study (60 trials x 8 seeds x 1000 episodes)
	$(call study,nfac,cartpole) trials=60 episodes=1000 report_every=100 pruner.warmup_episodes=400
study-cacla-cartpole: $(STAMP)  ## the CACLA Cartpole study (80 trials x 8 seeds x 2000 episodes)
	$(call study,cacla,cartpole) trials=80 episodes=2000 report_every=200 pruner.warmup_episodes=800
study-cacla-acrobot: $(STAMP)  ## the CACLA Acrobot study (80 trials x 8 seeds x 1000 episodes)
	$(call study,cacla,acrobot) trials=80 episodes=1000 report_every=100 pruner.warmup_episodes=400
# NFAC Acrobot prunes the settings no campaign could afford (docs/tuning.md: the cost cap)
study-nfac-acrobot: $(STAMP)  ## the NFAC Acrobot study (30 trials x 8 seeds x 500 episodes)
	$(call study,nfac,acrobot) trials=30 episodes=500 report_every=50 pruner.warmup_episodes=200 \
	    pruner.max_cpu_per_episode=0.5

studies-status: $(STAMP)  ## where the four studies stand, from their journals (docs/tuning.md's table)
	$(BIN)/python benchmarks/studies.py --write docs/tuning.md

studies: study-cacla-cartpole study-cacla-acrobot study-nfac-acrobot study-nfac-cartpole  ## all four (resumes)

# The recreation's campaign on the studies' winners (sweeps/campaign/figure2-tuned.yaml). Its
# results folder is tracked: commit each finished chunk (chunks/, policies/, manifest.json) and a
# rerun on any fresh clone resumes where the last stopped. FIGURE2_SEEDS=50 starts smaller; a
# later run with 150 grows it, keeping the finished chunks.
FIGURE2       := benchmarks/results/figure2-tuned
FIGURE2_SEEDS ?= 150
figure2: $(STAMP)  ## the tuned Figure 2 campaign (resumes from committed chunks), then docs/figure2/
	$(BIN)/nfac-campaign campaign=figure2-tuned campaign.seeds=$(FIGURE2_SEEDS) out=$(FIGURE2)
	$(BIN)/nfac-report $(FIGURE2) -o docs/figure2 --title "Figure 2 on tuned settings"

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

.PHONY: help setup run test test-slow bench mutation format lock studies study-nfac-cartpole \
	study-cacla-cartpole study-cacla-acrobot study-nfac-acrobot
