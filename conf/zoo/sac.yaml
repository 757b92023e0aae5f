# SAC's hyperparameters per task, from rl-baselines3-zoo's hyperparams/sac.yml (DLR-RM's
# rl-baselines3-zoo, the values SB3's published benchmarks trained with). A task missing here
# trains with SB3's defaults (nfac/config/settings.py, SacConfig.SB3_DEFAULTS); a setting on the
# command line (agent.learning_rate=...) wins over both. policy_kwargs are spelt out as net_arch
# and log_std_init; the zoo's n_timesteps is its budget, not a setting: give steps= or episodes=.
Pendulum-v1:  # zoo: n_timesteps 20000
  learning_rate: 1.0e-3
MountainCarContinuous-v0:  # zoo: tuned, n_timesteps 50000
  learning_rate: 3.0e-4
  buffer_size: 50000
  batch_size: 512
  ent_coef: "0.1"
  train_freq: 32
  gradient_steps: 32
  gamma: 0.9999
  tau: 0.01
  learning_starts: 0
  use_sde: true
  log_std_init: -3.67
  net_arch: [64, 64]
# the zoo's MuJoCo defaults (written for the -v3 tasks; Gymnasium's -v5 are the same tasks)
HalfCheetah-v5: {learning_starts: 10000}
Ant-v5: {learning_starts: 10000}
Hopper-v5: {learning_starts: 10000}
Walker2d-v5: {learning_starts: 10000}
Humanoid-v5: {learning_starts: 10000}
Swimmer-v5: {learning_starts: 10000, gamma: 0.9999}
# The paper's worlds are not in the zoo. The closest entry for both is Pendulum-v1 (one
# bounded torque or force, dense control from rest): its values are used for each.
acrobot:
  learning_rate: 1.0e-3
cartpole:
  learning_rate: 1.0e-3
