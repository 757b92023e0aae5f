# SB3's PPO on any world (nfac-tune agent=ppo env=gym env.id=Pendulum-v1): the settings
# rl-baselines3-zoo's own tuning varies most, in ranges that hold the zoo's values for the
# standard tasks (conf/zoo/ppo.yaml). Types: float | int | categorical.
learning_rate: {type: float, low: 1.0e-5, high: 1.0e-2, log: true}
gamma: {type: float, low: 0.9, high: 0.9999}
n_steps: {type: categorical, choices: [8, 32, 128, 512, 1024, 2048]}
batch_size: {type: categorical, choices: [32, 64, 256, 512]}
gae_lambda: {type: float, low: 0.8, high: 1.0}
clip_range: {type: categorical, choices: [0.1, 0.2, 0.3, 0.4]}
ent_coef: {type: float, low: 1.0e-8, high: 0.1, log: true}
