# Beyond the paper on InvertedPendulum-v5: NFAC, CACLA, random, and SB3's PPO, SAC and TD3
# (rl-baselines3-zoo's hyperparameters, conf/zoo/; SAC and TD3 have no zoo entry: SB3's
# defaults), every agent on the same budget in environment steps (docs/benchmarks/README.md).
#   nfac-campaign campaign=bench-invertedpendulum [estimate=true]
# An episode ends when the pole falls, or after 1000 steps (return 1000; solved at 950), so the
# episodes a budget holds vary: the steps end every run, `episodes` only caps them.
name: bench-invertedpendulum
preset: default
seed: 0
seeds: 10
agents: [nfac, cacla, random, ppo, sac, td3]
worlds: [gym]
steps:
  gym: 20000  # environment steps per seed, every agent (TrainConfig.steps)
episodes:
  gym: 20000  # a cap the steps reach first (no episode is shorter than a step)
chunk_size: 5
env: {name: gym, id: InvertedPendulum-v5}  # the task (env=gym env.id=InvertedPendulum-v5)
