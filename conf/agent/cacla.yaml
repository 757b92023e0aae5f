# CACLA (Van Hasselt & Wiering 2007), online. Unpublished meta-parameters: tune with nfac-tune.
name: cacla
gamma: 0.99
decision_each: 1
actor_hidden: 5
critic_hidden: 25
epsilon: 0.1
sigma: 0.3
alpha_actor: 0.01
alpha_critic: 0.01
variance: false
beta: 0.001
# Fidelity switches (docs/fidelity.md); preset=original sets them as the original code ran
discount: per_step  # per_step: gamma^k over a k-step repeat | per_decision: gamma (original)
alpha_per_connection: false  # rates / number of weights, actor error halved (FANN)
clip_derivative: false  # FANN: tanh derivatives at values clipped to +-0.98
lecun: false  # hidden units sqrt(3) tanh(0.6585 x) and the original's LeCun init
standard_score: false  # inputs z-scored online
time_input: false  # the fraction of the episode elapsed as an extra input
