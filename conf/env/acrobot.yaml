# Acrobot double swing-up (README: the worlds); the paper explores it epsilon-greedily.
name: acrobot
integrator: euler
exploration: epsilon_greedy
