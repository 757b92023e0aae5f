# Plain `-m` sweeps of nfac-train on a SLURM cluster, one job per sweep point (submitit):
#   nfac-train -m hydra/launcher=slurm hydra.launcher.partition=cpu env=acrobot,cartpole seed=0,16
# Each job trains one population with one torch thread (threads=1), so one CPU is enough.
# Whole campaigns on a cluster: nfac-campaign backend=dask (see the README).
defaults:
  - submitit_slurm

timeout_min: 720
cpus_per_task: 1
mem_gb: 4
tasks_per_node: 1
nodes: 1
partition: null  # your cluster's partition, e.g. hydra.launcher.partition=cpu
array_parallelism: 256  # at most this many jobs at once
setup: null  # shell lines run before the job, e.g. ["source .venv/bin/activate"]
