# nfac-train: one population run. Override anything: nfac-train env=cartpole agent=cacla seed=0
defaults:
  - env: acrobot
  - agent: nfac
  - optional per_world@agent: ${agent}-${env}  # per-world defaults where the worlds differ
  - preset: default  # or original: the authors' code as it ran (conf/preset/, docs/fidelity.md)
  - optional preset_agent@agent: ${preset}/${agent}-${env}  # the preset's agent settings
  - optional tuned@agent: ${agent}-${env}  # written by nfac-tune; wins over the defaults
  - _self_

seed: 0  # the population trains seeds seed .. seed + population - 1
population: 16
episodes: 300
threads: 1
progress: true

hydra:
  run:
    dir: outputs/train/${env.name}-${agent.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/train/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.num}-${env.name}-${agent.name}
