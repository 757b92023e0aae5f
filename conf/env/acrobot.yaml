# Acrobot double swing-up (DESIGN section 4); the paper explores it epsilon-greedily.
name: acrobot
integrator: euler
exploration: epsilon_greedy
