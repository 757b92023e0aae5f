# nfac-train: one population run. Override anything: nfac-train env=cartpole agent=cacla seed=0
defaults:
  - train_schema  # the types of every key (nfac/config/composing.py)
  - env: acrobot
  - agent: nfac
  - optional per_world@agent: ${agent}-${env}  # per-world defaults where the worlds differ
  - preset: default  # or original: the authors' code as it ran (conf/preset/, docs/fidelity.md)
  - optional preset_agent@agent: ${preset}/${agent}-${env}  # the preset's agent settings
  - _self_

seed: 0  # the population trains seeds seed .. seed + population - 1
population: 16
episodes: 300
steps: null  # a budget in environment steps per seed, for every agent (null: episodes alone)
threads: 1
progress: true
tuned: null  # a YAML file written by nfac-tune: its agent settings replace the defaults
tuned_anyway: false  # true: use a tuned file made for another agent, world or preset

hydra:
  job:
    name: nfac-train  # the log file is <run dir>/nfac-train.log
  help:
    app_name: nfac-train
    template: |-
      nfac-train: train a population of seeds of one agent on one world; write results.parquet,
      manifest.json and policy.npz (the final actors, for nfac-video) into the run directory.

        nfac-train                                          NFAC on Acrobot, 16 seeds, 300 episodes
        nfac-train env=cartpole agent=cacla seed=0 population=8 episodes=100
        nfac-train env=gym env.id=Pendulum-v1 agent=sac population=2 agent.steps=20000
        nfac-train agent=cacla agent.alpha_actor=0.05 agent.variance=true
        nfac-train -m env=acrobot,cartpole agent=nfac,cacla hydra/launcher=joblib
        nfac-train -m hydra/launcher=slurm hydra.launcher.partition=cpu seed=0,16,32
        nfac-train --cfg job agent=cacla                   show the composed config, run nothing

      Settings (KEY=VALUE; `--cfg job` shows every agent key with its value):
        env=${nfac.envs:}  the world (conf/env/); env=gym env.id=Pendulum-v1: a Gymnasium task
        agent=${nfac.agents:}   the learner (conf/agent/;
                                  docs/nfac-family.md; ${nfac.agents:sb3}: SB3's, with rl-baselines3-zoo's
                                  settings, conf/zoo/); agent.KEY=VALUE sets one of its keys
        preset=default|original   this platform's defaults, or the authors' code as it ran
        seed=0                    the population trains seeds seed .. seed + population - 1
        population=16             seeds trained together in this process
        episodes=300              learning episodes per seed
        steps=20000               and at most this many environment steps per seed (any agent)
        threads=1                 torch threads of this process
        progress=true             a bar on a terminal; piped or under SLURM, a log line a minute
        env.integrator=euler|rk4  env.exploration=epsilon_greedy|gaussian
        agent.gamma, agent.actor_hidden, agent.critic_hidden, agent.decision_each (action repeat),
        agent.epsilon / agent.sigma (exploration), and the agent's own keys (`--cfg job`)

      Output: outputs/train/<env>-<agent>/<time>/ (a run), multirun/train/<time>/<n>-<env>-<agent>/
      (a -m sweep). Then: nfac-report <dirs>, nfac-video <run dir> -o run.gif.
      Tab completion: eval "$$(nfac-train -sc install=bash)"
      $FLAGS_HELP
  run:
    dir: outputs/train/${env.name}-${agent.name}/${now:%Y-%m-%d_%H-%M-%S_%f}  # to the microsecond: runs never share one
  sweep:
    dir: multirun/train/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.num}-${env.name}-${agent.name}
