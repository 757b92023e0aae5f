# SB3's TD3 on any world (nfac-tune agent=td3 env=gym env.id=Pendulum-v1): the settings
# rl-baselines3-zoo's own tuning varies most, in ranges that hold the zoo's values for the
# standard tasks (conf/zoo/td3.yaml). Types: float | int | categorical.
learning_rate: {type: float, low: 1.0e-5, high: 1.0e-2, log: true}
gamma: {type: float, low: 0.9, high: 0.9999}
batch_size: {type: categorical, choices: [64, 100, 128, 256]}
tau: {type: float, low: 0.001, high: 0.05, log: true}
learning_starts: {type: int, low: 0, high: 10000, step: 100}
noise_type: {type: categorical, choices: [normal, ornstein-uhlenbeck]}
noise_std: {type: float, low: 0.05, high: 0.6}
