# NFAC on Acrobot: the meta-parameters the paper tuned but did not publish (DESIGN section 5).
# Exploration is epsilon-greedy (epsilon 0.05, not tuned). Types: float | int | categorical;
# ranges take low, high, and optionally log: true or step.
gamma: {type: float, low: 0.9, high: 0.999}
decision_each: {type: int, low: 1, high: 5}  # action repeat
critic_hidden: {type: int, low: 5, high: 50, step: 5}
actor_on_nonpositive: {type: categorical, choices: [true, false]}  # eq. 5's second term
critic_from_scratch: {type: categorical, choices: [true, false]}
fitted_iterations: {type: int, low: 3, high: 30}
actor_epochs: {type: int, low: 100, high: 5000, log: true}
critic_epochs: {type: int, low: 100, high: 10000, log: true}
actor_tolerance: {type: float, low: 1.0e-8, high: 1.0e-4, log: true}
critic_tolerance: {type: float, low: 1.0e-8, high: 1.0e-4, log: true}
iteration_tolerance: {type: float, low: 1.0e-6, high: 1.0e-3, log: true}  # fitted V stops
error_function: {type: categorical, choices: [squared, tanh]}
