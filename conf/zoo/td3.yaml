# TD3's hyperparameters per task, from rl-baselines3-zoo's hyperparams/td3.yml (DLR-RM's
# rl-baselines3-zoo). A task missing here trains with SB3's defaults (nfac/config/settings.py,
# Td3Config.SB3_DEFAULTS); a setting on the command line wins over both. The zoo's noise_type and
# noise_std are TD3's action noise here too; its n_timesteps is its budget, not a setting.
Pendulum-v1:  # the zoo's Pendulum-v0 entry (the same task before Gymnasium's v1); n_timesteps 1e5
  noise_type: normal
  noise_std: 0.1
  learning_starts: 1000
MountainCarContinuous-v0:  # zoo: n_timesteps 300000
  noise_type: ornstein-uhlenbeck
  noise_std: 0.5
HalfCheetah-v5:  # the zoo's HalfCheetah-v2 entry, without its TimeFeatureWrapper; n_timesteps 1e6
  gamma: 0.99
  buffer_size: 1000000
  noise_type: normal
  noise_std: 0.1
  learning_starts: 10000
  batch_size: 100
  learning_rate: 1.0e-3
  train_freq: 1000
  gradient_steps: 1000
  net_arch: [400, 300]
# The paper's worlds are not in the zoo; the closest entry for both is Pendulum's (one bounded
# torque or force, dense control from rest): its values are used for each.
acrobot:
  noise_type: normal
  noise_std: 0.1
  learning_starts: 1000
cartpole:
  noise_type: normal
  noise_std: 0.1
  learning_starts: 1000
