# CACLA on Acrobot: the meta-parameters the paper tuned but did not publish (docs/tuning.md).
# Held at the preset (not here): the fidelity switches the ablation found within noise or only
# harmful when flipped (benchmarks/RESULTS.md, "Ablation"); the actor keeps 5 hidden units.
# Every range holds preset=original's value, so its baseline trial lies inside the space.
# Types: float | int | categorical; ranges take low, high, and optionally log: true or step.
gamma: {type: float, low: 0.8, high: 0.999}  # per step or per decision: see discount
decision_each: {type: int, low: 1, high: 40, log: true}  # control period (physics steps)
discount: {type: categorical, choices: [per_step, per_decision]}  # what gamma is per
critic_hidden: {type: int, low: 5, high: 50, step: 5}
alpha_actor: {type: float, low: 1.0e-3, high: 10.0, log: true}  # / weights if alpha_per_connection
alpha_critic: {type: float, low: 1.0e-3, high: 10.0, log: true}
epsilon: {type: float, low: 0.01, high: 0.5, log: true}  # epsilon-greedy exploration
# the switches that changed results in the ablation
variance: {type: categorical, choices: [false, true]}  # CACLA+Var
standard_score: {type: categorical, choices: [false, true]}  # z-scored inputs
