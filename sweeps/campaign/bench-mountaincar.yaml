# Beyond the paper on MountainCarContinuous-v0: NFAC, CACLA, random, and SB3's PPO, SAC and TD3
# (rl-baselines3-zoo's hyperparameters, conf/zoo/), every agent on the same budget in
# environment steps (docs/benchmarks/README.md: budgets, measured costs, projected CPU-hours).
#   nfac-campaign campaign=bench-mountaincar [estimate=true]   # -> runs/bench-mountaincar/
# An episode ends at the flag (return about 90 and more) or after 999 steps, so the episodes a
# budget holds vary: the steps end every run, `episodes` only caps them. The zoo's
# benchmark.md: PPO 88 after 20k steps, SAC 95 after 50k (the report's curves against steps
# show every agent at 20k too).
name: bench-mountaincar
preset: default
seed: 0
seeds: 10
agents: [nfac, cacla, random, ppo, sac, td3]
worlds: [gym]
steps:
  gym: 50000  # environment steps per seed, every agent (TrainConfig.steps)
episodes:
  gym: 50000  # a cap the steps reach first (no episode is shorter than a step)
chunk_size: 5
env: {name: gym, id: MountainCarContinuous-v0}  # the task (env=gym env.id=MountainCarContinuous-v0)
