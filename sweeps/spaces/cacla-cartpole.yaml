# CACLA on Cartpole: the meta-parameters the paper tuned but did not publish,
# and the original code's switches (docs/fidelity.md).
# Exploration is Gaussian; its sigma is tuned. Types: float | int | categorical;
# ranges take low, high, and optionally log: true or step.
gamma: {type: float, low: 0.8, high: 0.999}  # per step or per decision: see discount
decision_each: {type: int, low: 1, high: 40, log: true}  # control period (physics steps)
discount: {type: categorical, choices: [per_step, per_decision]}  # what gamma is per
critic_hidden: {type: int, low: 5, high: 50, step: 5}
alpha_actor: {type: float, low: 1.0e-4, high: 1.0, log: true}  # / weights if alpha_per_connection
alpha_critic: {type: float, low: 1.0e-4, high: 1.0, log: true}
variance: {type: categorical, choices: [false, true]}  # CACLA+Var
sigma: {type: float, low: 0.05, high: 1.0, log: true}  # Gaussian exploration, truncated to [-1, 1]
standard_score: {type: categorical, choices: [false, true]}
time_input: {type: categorical, choices: [false, true]}
