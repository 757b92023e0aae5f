# Cartpole balance (DESIGN section 4); the paper explores it with a truncated Gaussian.
name: cartpole
integrator: euler
exploration: gaussian
