# Beyond the paper: NFAC and CACLA against Stable-Baselines3's PPO, SAC and TD3 (rl-baselines3-zoo's
# hyperparameters, conf/zoo/) and the random agent on Pendulum-v1, every agent on the same budget
# in environment steps (docs/benchmarks/README.md: budgets, measured costs, projected CPU-hours).
#   nfac-campaign campaign=bench-pendulum                  # -> runs/bench-pendulum/
#   nfac-campaign campaign=bench-pendulum estimate=true    # its cost, from a measured sample
#   nfac-report runs/bench-pendulum runs/bench-mountaincar runs/bench-invertedpendulum
# Pendulum's episodes always last 200 steps: 20000 steps are 100 episodes for every agent. The
# zoo's benchmark.md: SAC -157 and TD3 -152 after 20k steps (PPO's -172 takes 100k: see
# bench-pendulum-100k).
name: bench-pendulum
preset: default
seed: 0
seeds: 10
agents: [nfac, cacla, random, ppo, sac, td3]
worlds: [gym]
steps:
  gym: 20000  # environment steps per seed, every agent (TrainConfig.steps)
episodes:
  gym: 100  # = 20000 / 200: the steps end every run at its 100th episode
chunk_size: 5  # two chunks per agent: both cores busy on the costly SB3 runs
env: {name: gym, id: Pendulum-v1}  # the task (env=gym env.id=Pendulum-v1)
