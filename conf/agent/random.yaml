# Uniform random actions: the baseline curve.
name: random
