# nfac-tune: an Optuna study of one agent's meta-parameters on one world (README: tuning).
#   nfac-tune env=cartpole agent=nfac trials=12 population=4 episodes=40
#   nfac-tune ... workers=2 storage=journal           # local worker processes share the study
#   nfac-tune ... storage=postgresql://user:pw@host/db # several machines share it
# Rerun the same command to resume: the study name and storage identify it.
# An agent setting given on the command line (agent.actor_epochs=300) is held fixed for the study.
defaults:
  - tune_schema  # the types of every key (nfac/cli/tune.py)
  - env: acrobot
  - agent: nfac
  - optional per_world@agent: ${agent}-${env}
  - preset: default  # or original: the authors' code as it ran (conf/preset/, docs/fidelity.md)
  - optional preset_agent@agent: ${preset}/${agent}-${env}  # the preset's agent settings  # the same defaults nfac-train starts from
  - _self_

study: ${agent.name}-${env.name}  # the study's name in its storage
space: ${agent.name}-${env.name}  # sweeps/spaces/<space>.yaml, or a path to a .yaml file
out: runs/tune/${study}  # plots/, tuning_summary.json, the tuned config; the SQLite/journal file
storage: sqlite  # sqlite: <out>/study.db, one process | journal: <out>/journal.log, local workers
                 # | a journal file path ending in .log | an RDB URL (postgresql://..., several machines)
trials: 12  # the study's budget: all its trials, earlier sessions and other workers included
workers: 1  # local worker processes (needs storage=journal or an RDB URL)
timeout: null  # seconds: this session's workers start no trial after them (then rerun to resume)

# The objective: every trial trains the same tuning seeds (common random numbers).
seed: 0
population: 4  # tuning seeds seed .. seed + population - 1
episodes: 40
report_every: 10  # the pruner sees the score every so many episodes (0: only at the end)
threads: 1

sampler:
  startup_trials: 5  # random trials before TPE models the results
  seed: null  # an integer makes a one-worker study repeatable
pruner:
  name: median  # median | none
  startup_trials: 3  # completed trials before any pruning
  warmup_episodes: 10  # no pruning before this episode
reevaluate:
  top: 3  # the best trials are re-run on fresh seeds; the best of them is exported
  seed: 1000  # fresh seeds seed .. seed + population - 1, disjoint from the tuning seeds
  population: 8
baseline: true  # the first trial of a new study runs the agent's defaults (the yardstick)
export: out  # out: <out>/<agent>-<world>.yaml (nfac-train tuned=<file> uses it); a .yaml path; null: none
storage_timeout: 30  # seconds for an RDB server to connect and to answer each statement
progress: true
estimate: false  # true: print the study's projected cost (its finished trials, or a sample) and exit
estimate_budget: 30  # CPU-seconds of that sample, for a study without finished trials

hydra:
  job:
    name: nfac-tune  # the log file is <out>/hydra/<time>/nfac-tune.log
  help:
    app_name: nfac-tune
    template: |-
      nfac-tune: an Optuna study of one agent's meta-parameters on one world.

        nfac-tune env=cartpole agent=nfac trials=12 population=4 episodes=40
        nfac-tune env=cartpole agent=cacla workers=2 storage=journal    local workers share a study
        nfac-tune ... storage=postgresql://user:pw@host/db               several machines share it
        nfac-tune ... agent.actor_epochs=300                  held fixed: not tuned in this study
        nfac-tune ... preset=original                         the baseline is the original code
        nfac-tune ... export=null                             write no tuned file
        nfac-tune ... estimate=true                           its cost (finished trials, or a sample)

      Rerun the same command to resume: the study name and storage identify it.
      Settings (KEY=VALUE):
        env=${nfac.envs:} (env.id=<task>), agent=${nfac.agents:learners}   what is tuned
        study=<agent>-<world>      the study's name in its storage
        space=<agent>-<world>      sweeps/spaces/<space>.yaml, or a path to a .yaml search space
        out=runs/tune/<study>      plots/, tuning_summary.json, the study file
        storage=sqlite             sqlite: <out>/study.db (one process) | journal: <out>/journal.log
                                   (local workers) | a path ending in .log | an RDB URL
        trials=12                  the study's budget, earlier sessions and other workers included
        workers=1                  local worker processes (needs storage=journal or an RDB URL)
        timeout=null               seconds after which this session starts no new trial
        preset=default|original    the agent's defaults: this platform's, or the original code's
        seed=0, population=4       every trial trains seeds seed .. seed + population - 1
        episodes=40                learning episodes per trial
        report_every=10            the pruner sees the score every so many episodes
        sampler.startup_trials=5   random trials before TPE; sampler.seed=null (int: repeatable)
        pruner.name=median|none    pruner.startup_trials=3, pruner.warmup_episodes=10
        reevaluate.top=3           the best trials rerun on fresh seeds (reevaluate.seed,
                                   reevaluate.population); the best of them is exported
        baseline=true              the first trial runs the agent's defaults (the yardstick)
        estimate=false             true: print the projected cost and exit, writing nothing
                                   (estimate_budget=30: CPU-seconds of a new study's sample)
        export=out                 out: <out>/<agent>-<world>.yaml (nfac-train tuned=<file>) | a .yaml path | null
        threads=1, progress=true

      Tab completion: eval "$$(nfac-tune -sc install=bash)"
      $FLAGS_HELP
  run:
    dir: ${out}/hydra/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/tune/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.num}-${study}
