# PPO's hyperparameters per task, from rl-baselines3-zoo's hyperparams/ppo.yml (DLR-RM's
# rl-baselines3-zoo). A task missing here trains with SB3's defaults (nfac/config/settings.py,
# PpoConfig.SB3_DEFAULTS); a setting on the command line wins over both. The zoo's
# `normalize: true` is VecNormalize of observations and rewards; policy_kwargs are spelt out as
# net_arch, activation, log_std_init and ortho_init; n_timesteps is its budget, not a setting.
Pendulum-v1:  # zoo: tuned, n_timesteps 1e5
  n_envs: 4
  n_steps: 1024
  gae_lambda: 0.95
  gamma: 0.9
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: 1.0e-3
  clip_range: 0.2
  use_sde: true
  sde_sample_freq: 4
MountainCarContinuous-v0:  # zoo: tuned, n_timesteps 20000
  normalize: true
  n_envs: 1
  batch_size: 256
  n_steps: 8
  gamma: 0.9999
  learning_rate: 7.77e-05
  ent_coef: 0.00429
  clip_range: 0.1
  n_epochs: 10
  gae_lambda: 0.9
  max_grad_norm: 5.0
  vf_coef: 0.19
  use_sde: true
  log_std_init: -3.29
  ortho_init: false
InvertedPendulum-v5: &inverted-pendulum  # the zoo's InvertedPendulum-v3 entry; n_timesteps 1e6
  normalize: true
  n_envs: 1
  batch_size: 64
  n_steps: 32
  gamma: 0.999
  learning_rate: 0.000222425
  ent_coef: 1.37976e-07
  clip_range: 0.4
  n_epochs: 5
  gae_lambda: 0.9
  max_grad_norm: 0.3
  vf_coef: 0.19816
InvertedDoublePendulum-v5:  # the zoo's InvertedDoublePendulum-v3 entry; n_timesteps 1e6
  normalize: true
  n_envs: 1
  batch_size: 512
  n_steps: 128
  gamma: 0.98
  learning_rate: 0.000155454
  ent_coef: 1.05057e-06
  clip_range: 0.4
  n_epochs: 10
  gae_lambda: 0.8
  max_grad_norm: 0.5
  vf_coef: 0.695929
HalfCheetah-v5:  # the zoo's HalfCheetah-v3 entry; n_timesteps 1e6
  normalize: true
  n_envs: 1
  batch_size: 64
  n_steps: 512
  gamma: 0.98
  learning_rate: 2.0633e-05
  ent_coef: 0.000401762
  clip_range: 0.1
  n_epochs: 20
  gae_lambda: 0.92
  max_grad_norm: 0.8
  vf_coef: 0.58096
  log_std_init: -2.0
  ortho_init: false
  activation: relu
  net_arch: [256, 256]
Hopper-v5:  # the zoo's Hopper-v3 entry; n_timesteps 1e6
  normalize: true
  n_envs: 1
  batch_size: 32
  n_steps: 512
  gamma: 0.999
  learning_rate: 9.80828e-05
  ent_coef: 0.00229519
  clip_range: 0.2
  n_epochs: 5
  gae_lambda: 0.99
  max_grad_norm: 0.7
  vf_coef: 0.835671
  log_std_init: -2.0
  ortho_init: false
  activation: relu
  net_arch: [256, 256]
# The paper's worlds are not in the zoo. Cartpole (balance a pole on a cart by a bounded force)
# takes the zoo's InvertedPendulum entry, the same task in MuJoCo; Acrobot (a swing-up by one
# torque) takes Pendulum-v1's.
cartpole: *inverted-pendulum
acrobot:
  n_envs: 4
  n_steps: 1024
  gae_lambda: 0.95
  gamma: 0.9
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: 1.0e-3
  clip_range: 0.2
  use_sde: true
  sde_sample_freq: 4
