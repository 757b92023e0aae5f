# offnfac on a Gymnasium task (nfac-tune agent=offnfac env=gym env.id=Pendulum-v1): the same space as
# sweeps/spaces/offnfac-cartpole.yaml, whose Gaussian exploration is a task's too.
# NFAC's space (sweeps/spaces/nfac-cartpole.yaml) plus the off-policy settings (docs/nfac-family.md).
# Types: float | int | categorical; ranges take low, high, and optionally log: true or step.
gamma: {type: float, low: 0.8, high: 0.999}  # per step or per decision: see discount
decision_each: {type: int, low: 1, high: 40, log: true}  # control period (physics steps)
discount: {type: categorical, choices: [per_step, per_decision]}  # what gamma is per
critic_hidden: {type: int, low: 5, high: 50, step: 5}
sigma: {type: float, low: 0.05, high: 1.0, log: true}  # Gaussian exploration, truncated to [-1, 1]
# the fits' budgets: caps are meta-parameters like any other (31 is the original's)
fitted_iterations: {type: int, low: 3, high: 40}
actor_epochs: {type: int, low: 100, high: 5000, log: true}
critic_epochs: {type: int, low: 100, high: 10000, log: true}
actor_tolerance: {type: float, low: 1.0e-8, high: 1.0e-4, log: true}
critic_tolerance: {type: float, low: 1.0e-8, high: 1.0e-4, log: true}
# the switches that changed results in the ablation
actor_on_nonpositive: {type: categorical, choices: [true, false]}  # eq. 5's second term
critic_from_scratch: {type: categorical, choices: [true, false]}
lecun: {type: categorical, choices: [false, true]}
# the off-policy settings
buffer_episodes: {type: int, low: 1, high: 20, log: true}  # K whole episodes kept
lam: {type: float, low: 0.0, high: 1.0}
trace: {type: categorical, choices: [retrace, one, is, distance, distance_min]}
actor_data: {type: categorical, choices: [last, buffer]}
