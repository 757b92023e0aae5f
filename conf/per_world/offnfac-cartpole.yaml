# Off-policy NFAC on Cartpole: NFAC's per-world caps (conf/per_world/nfac-cartpole.yaml says why),
# so that at buffer_episodes=1, trace=one, lam=0 it composes to NFAC's run.
fitted_iterations: 10
critic_epochs: 1000
critic_tolerance: 1.0e-5
