# Cartpole balance (README: the worlds); the paper explores it with a truncated Gaussian.
name: cartpole
integrator: euler
exploration: gaussian
