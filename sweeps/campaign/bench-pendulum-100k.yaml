# bench-pendulum at PPO's budget: rl-baselines3-zoo's benchmark.md has PPO at -172 on Pendulum-v1
# after 100k steps. NFAC, CACLA, random and PPO on 100000 steps each (SAC and TD3 reach their
# references at 20k, bench-pendulum; at 100k they would add about 13 CPU-hours, see
# docs/benchmarks/README.md). A report of this campaign beside bench-pendulum shows each agent's
# two budgets as two variants (nfac-report runs/bench-pendulum runs/bench-pendulum-100k).
#   nfac-campaign campaign=bench-pendulum-100k [estimate=true]
name: bench-pendulum-100k
preset: default
seed: 0
seeds: 10
agents: [nfac, cacla, random, ppo]
worlds: [gym]
steps:
  gym: 100000  # environment steps per seed, every agent (TrainConfig.steps)
episodes:
  gym: 500  # = 100000 / 200: the steps end every run at its 500th episode
chunk_size: 5
env: {name: gym, id: Pendulum-v1}  # the task (env=gym env.id=Pendulum-v1)
