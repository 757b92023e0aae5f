# CACLA on Cartpole: the meta-parameters the paper tuned but did not publish (DESIGN section 5).
# Exploration is Gaussian; its sigma is tuned. Types: float | int | categorical;
# ranges take low, high, and optionally log: true or step.
gamma: {type: float, low: 0.9, high: 0.999}
decision_each: {type: int, low: 1, high: 5}  # action repeat
critic_hidden: {type: int, low: 5, high: 50, step: 5}
alpha_actor: {type: float, low: 1.0e-4, high: 0.1, log: true}
alpha_critic: {type: float, low: 1.0e-4, high: 0.1, log: true}
variance: {type: categorical, choices: [false, true]}  # CACLA+Var
sigma: {type: float, low: 0.05, high: 1.0, log: true}  # Gaussian exploration, truncated to [-1, 1]
