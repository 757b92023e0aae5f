# CACLA on a Gymnasium task (nfac-tune agent=cacla env=gym env.id=Pendulum-v1): the settings of
# sweeps/spaces/cacla-cartpole.yaml that fit any task (Gaussian exploration, its noise sigma).
# Types: float | int | categorical; ranges take low, high, and optionally log: true or step.
gamma: {type: float, low: 0.8, high: 0.999}
decision_each: {type: int, low: 1, high: 10}
critic_hidden: {type: int, low: 5, high: 50, step: 5}
alpha_actor: {type: float, low: 1.0e-3, high: 1.0, log: true}
alpha_critic: {type: float, low: 1.0e-3, high: 1.0, log: true}
sigma: {type: float, low: 0.05, high: 1.0, log: true}
variance: {type: categorical, choices: [false, true]}
standard_score: {type: categorical, choices: [false, true]}
