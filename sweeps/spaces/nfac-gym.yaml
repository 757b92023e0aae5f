# NFAC on a Gymnasium task (nfac-tune agent=nfac env=gym env.id=Pendulum-v1): the settings of
# sweeps/spaces/nfac-cartpole.yaml that fit any task (Gaussian exploration, its noise sigma).
# Types: float | int | categorical; ranges take low, high, and optionally log: true or step.
gamma: {type: float, low: 0.8, high: 0.999}
decision_each: {type: int, low: 1, high: 10}
critic_hidden: {type: int, low: 5, high: 50, step: 5}
sigma: {type: float, low: 0.05, high: 1.0, log: true}
fitted_iterations: {type: int, low: 3, high: 40}
actor_epochs: {type: int, low: 50, high: 5000, log: true}
critic_epochs: {type: int, low: 50, high: 10000, log: true}
standard_score: {type: categorical, choices: [false, true]}
