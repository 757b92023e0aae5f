# NFAC on Acrobot: the meta-parameters the paper tuned but did not publish,
# and the original code's switches (docs/fidelity.md).
# Exploration is epsilon-greedy (epsilon 0.05, not tuned). Types: float | int | categorical;
# ranges take low, high, and optionally log: true or step.
gamma: {type: float, low: 0.8, high: 0.999}  # per step or per decision: see discount
decision_each: {type: int, low: 1, high: 40, log: true}  # control period (physics steps)
discount: {type: categorical, choices: [per_step, per_decision]}  # what gamma is per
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
rprop: {type: categorical, choices: [irprop-, fann]}
fann_convergence: {type: categorical, choices: [false, true]}
persist_actor_rprop: {type: categorical, choices: [false, true]}
critic_selection: {type: categorical, choices: [last, best]}
clip_derivative: {type: categorical, choices: [false, true]}
lecun: {type: categorical, choices: [false, true]}
