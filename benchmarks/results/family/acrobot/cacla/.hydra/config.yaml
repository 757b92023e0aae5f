campaign:
  name: family
  preset: original
  seed: 0
  seeds: 8
  agents:
  - cacla
  worlds:
  - acrobot
  episodes:
    acrobot: 300
    cartpole: 500
  chunk_size: 4
  overrides:
    offnfac:
      agent:
        buffer_episodes: 5
        trace: retrace
    nfac-cartpole:
      agent:
        actor_epochs: 300
        critic_epochs: 300
        fitted_iterations: 5
    offnfac-cartpole:
      agent:
        actor_epochs: 300
        critic_epochs: 300
        fitted_iterations: 5
preset: null
env: null
out: /work/main/benchmarks/results/family/acrobot/cacla
checkpoint_every: 50
fresh: false
backend: loky
workers: 2
dask:
  scheduler_address: null
progress: false
estimate: false
estimate_budget: 60.0
