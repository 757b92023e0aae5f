# nfac-campaign: a campaign from sweeps/campaign/ (agents x worlds x seeds) on joblib workers.
#   nfac-campaign                                  # the quick campaign, all cores, runs/quick/
#   nfac-campaign campaign=figure2 workers=2       # the paper's Figure 2 campaign
#   nfac-campaign backend=dask dask.scheduler_address=tcp://head:8786   # a Dask cluster
# Rerunning the same command resumes; a changed config is refused unless fresh=true.
defaults:
  - campaign_schema  # the types of every key (nfac/cli/campaign.py)
  - _self_
  - campaign: quick
  # preset=default|original (conf/preset/) wins over the campaign's own preset; none: the campaign's
  - optional preset: null
  # env=<world> (conf/env/), e.g. env=gym env.id=Pendulum-v1: the campaign's worlds become that one
  - optional env: null

preset: null
env: null
out: runs/${campaign.name}  # the campaign directory: manifest.json, chunks/*.parquet
                           # (under -m: each sweep point's own directory, see hydra.sweep)
checkpoint_every: 50  # episodes between checkpoints of a running chunk
fresh: false  # true: delete the directory's results and start the campaign again
backend: loky  # loky (local processes) | dask | ray | sequential (in this process)
workers: null  # loky processes or LocalCluster workers; null = one per core
dask:
  scheduler_address: null  # e.g. tcp://10.0.0.1:8786; null = start a LocalCluster on loopback
progress: true  # the overall bar (runs, agent-episodes/s, ETA)
estimate: false  # true: print the campaign's projected cost, measured on a sample, and exit
estimate_budget: 60  # CPU-seconds of that sample (also run, and logged, when a campaign starts;
                     # 0: not when it starts)

hydra:
  searchpath:
    - pkg://sweeps  # campaign definitions live in sweeps/campaign/
  job:
    name: nfac-campaign  # the log file: <out>/nfac-campaign.log
    config:
      override_dirname:  # settings that do not change the results do not name a sweep point
        exclude_keys: [workers, backend, progress, checkpoint_every, dask.scheduler_address]
        # under -m, nfac-campaign names a point by the swept keys only (nfac.cli.campaign)
  run:
    dir: ${out}  # Hydra's record (.hydra/) and the log (nfac-campaign.log) beside the results
  sweep:  # nfac-campaign -m campaign.seeds=8,16: one campaign directory per point, unless out=
    dir: multirun/campaign/${campaign.name}/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.num}-${hydra:job.override_dirname}
  help:
    app_name: nfac-campaign
    template: |-
      nfac-campaign: run a campaign (agents x worlds x seeds) on joblib workers.

        nfac-campaign                                  the quick campaign -> runs/quick/
        nfac-campaign campaign=figure2 workers=2       the paper's Figure 2 campaign
        nfac-campaign backend=dask dask.scheduler_address=tcp://head:8786
        nfac-campaign campaign.seeds=30 campaign.worlds=[cartpole] out=runs/mine
        nfac-campaign -m campaign.seeds=8,16       a sweep: one campaign directory per point
        nfac-campaign campaign=figure2 estimate=true   its cost, from a measured sample
        nfac-campaign campaign.overrides.cacla-cartpole.tuned=FILE   a run's tuned file
        nfac-campaign out=runs/mine                resume runs/mine as it was defined

      Campaigns (campaign=NAME): figure2, figure2-tuned, quick, gym, family (docs/nfac-family.md),
      bench-pendulum, bench-mountaincar, bench-invertedpendulum, bench-pendulum-100k
      (docs/benchmarks/README.md), defined in sweeps/campaign/NAME.yaml.
      Rerun the same command to resume; a campaign grows by more seeds (campaign.seeds=16 after
      8: the new seeds' chunks are added, the old ones kept); any other change is refused unless
      fresh=true. Piped or under SLURM, progress is a log line a minute (no bar frames).
      Tab completion: eval "$$(nfac-campaign -sc install=bash)"

      == Config ==
      $CONFIG
      $FLAGS_HELP
