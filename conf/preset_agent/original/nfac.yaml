# NFAC as the original code ran it (both worlds; docs/fidelity.md gives the evidence per line).
discount: per_decision  # the stored reward sums the repeat; the bootstrap uses gamma
actor_on_nonpositive: false  # eq. 5's delta <= 0 term: off in every original config
critic_from_scratch: true
fitted_iterations: 31  # Converger::min_stochastic(..., 30, ...) runs iterations 0..30
iteration_tolerance: 1.0e-4
critic_selection: best  # min_stochastic: the lowest-error iterate, <= 10 non-improving
actor_tolerance: 1.0e-4  # every fit: learn(data, max_epoch, 0, 1e-4)
critic_tolerance: 1.0e-4
actor_epochs: 5000
critic_epochs: 10000
fann_convergence: true  # FANN's MSE (halved tanh errors) and Converger::determinist
error_function: tanh  # FANN_ERRORFUNC_TANH in every Rprop fit
rprop: fann  # fann_update_weights_irpropm
clip_derivative: true  # fann_activation_derived clips tanh values to +-0.98
persist_actor_rprop: true  # learn() never resets the actor's Rprop state
epsilon: 0.05  # hard-coded for NFAC
