# NFAC on Cartpole: per-world defaults (keys land in `agent`; a tuned= file wins over these).
# Cartpole's values reach ~1/(1 - gamma) and the critic is refitted from scratch each iteration,
# so with the original caps (30 iterations, 10000 epochs, tolerance 1e-6) an update cost
# 20,000-100,000 Rprop epochs (measured). These caps bring it to ~4,000-5,000 epochs per update.
fitted_iterations: 10
critic_epochs: 1000
critic_tolerance: 1.0e-5
