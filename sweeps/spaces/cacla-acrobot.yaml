# CACLA on Acrobot: the meta-parameters the paper tuned but did not publish (DESIGN section 5).
# Exploration is epsilon-greedy (epsilon 0.1, not tuned). Types: float | int | categorical;
# ranges take low, high, and optionally log: true or step.
gamma: {type: float, low: 0.9, high: 0.999}
decision_each: {type: int, low: 1, high: 5}  # action repeat
critic_hidden: {type: int, low: 5, high: 50, step: 5}
alpha_actor: {type: float, low: 1.0e-4, high: 0.1, log: true}
alpha_critic: {type: float, low: 1.0e-4, high: 0.1, log: true}
variance: {type: categorical, choices: [false, true]}  # CACLA+Var
