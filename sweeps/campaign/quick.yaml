# A quick look at Figure 2: the same agents and worlds with 8 runs each instead of 150, 200
# Acrobot and 300 Cartpole episodes instead of 1000 and 3000, and NFAC's Rprop fits capped (the
# paper: 5000 actor and 10000 critic epochs, 30 fitted iterations; conf/per_world/ may set
# others). Measured: 18 CPU-minutes in all (NFAC on Cartpole is half of it), so about 10
# minutes on 2 idle cores, 26 minutes on 2 cores shared with other jobs. It shows the early part
# of the curves (best-so-far of NFAC and CACLA pulling away from random on Cartpole; with the
# default meta-parameters no Acrobot run reaches the goal this early); its numbers are not the
# paper's.
# Tuned configs are used where they exist; the caps below win over them.
name: quick
seed: 0
seeds: 8
agents: [nfac, cacla, random]
worlds: [acrobot, cartpole]
episodes:
  acrobot: 200
  cartpole: 300
chunk_size: 4  # two chunks per (agent, world): both cores work on NFAC's runs
overrides:
  nfac-acrobot:
    agent: {actor_epochs: 500, critic_epochs: 500, fitted_iterations: 10}
  nfac-cartpole:  # Cartpole's large values make each fit long: NFAC's cost is here
    agent: {actor_epochs: 300, critic_epochs: 300, fitted_iterations: 5}
