# nfac-train: one population run. Override anything: nfac-train env=cartpole agent=cacla seed=0
defaults:
  - env: acrobot
  - agent: nfac
  - optional per_world@agent: ${agent}-${env}  # per-world defaults where the worlds differ
  - _self_

seed: 0  # the population trains seeds seed .. seed + population - 1
population: 16
episodes: 300
threads: 1
progress: true
tuned: null  # a YAML file written by nfac-tune: its agent settings replace the defaults

hydra:
  run:
    dir: outputs/train/${env.name}-${agent.name}/${now:%Y-%m-%d_%H-%M-%S_%f}  # to the microsecond: runs never share one
  sweep:
    dir: multirun/train/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.num}-${env.name}-${agent.name}
