# Neural Fitted Actor-Critic (README; docs/fidelity.md relates it to the original code). Unpublished meta-parameters: tune with nfac-tune.
name: nfac
gamma: 0.99
decision_each: 1
actor_hidden: 5
critic_hidden: 25
epsilon: 0.05
sigma: 0.3
actor_on_nonpositive: true
critic_from_scratch: true
fitted_iterations: 30
iteration_tolerance: 1.0e-4
actor_tolerance: 1.0e-6
critic_tolerance: 1.0e-6
actor_epochs: 5000
critic_epochs: 10000
error_function: squared
# Fidelity switches (docs/fidelity.md); preset=original sets them as the original code ran
discount: per_step  # per_step: gamma^k over a k-step repeat | per_decision: gamma (original)
rprop: irprop-  # irprop- | fann: FANN's variant (+step on a sign change, step floor 1e-4)
fann_convergence: false  # FANN's MSE (tanh outputs on halved errors) and its stopping rule
clip_derivative: false  # FANN: tanh derivatives at values clipped to +-0.98
lecun: false  # hidden units sqrt(3) tanh(0.6585 x) and the original's LeCun init
persist_actor_rprop: false  # carry the actor's Rprop state across episodes (FANN)
critic_selection: last  # last iterate | best: lowest-error iterate, <= 10 non-improving
standard_score: false  # inputs z-scored online
time_input: false  # the fraction of the episode elapsed as an extra input
fit_backend: auto  # auto | numba (whole fits compiled) | torch (one batched epoch per call)
