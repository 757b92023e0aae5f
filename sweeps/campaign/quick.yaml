# A quick look at Figure 2: NFAC, CACLA and random on both worlds, run as the original code ran
# them (preset=original, docs/fidelity.md), with 16 runs each instead of 150 and 300 Acrobot
# and 500 Cartpole episodes instead of 1000 and 3000. One deviation from the preset, for cost: NFAC's
# Cartpole fits are capped (the original: 5000 actor and 10000 critic epochs, 31 fitted
# iterations, which measured over 2 CPU-s per agent-episode here). It shows the early part of
# the curves; its numbers are not the paper's. Measured (benchmarks/RESULTS.md): 1 min 39 s on
# this 2-core machine, 189 CPU-s, with the compiled kernels.
name: quick
preset: original
seed: 0
seeds: 16
agents: [nfac, cacla, random]
worlds: [acrobot, cartpole]
episodes:
  acrobot: 300
  cartpole: 500
chunk_size: 8  # two chunks per (agent, world): both cores work on NFAC's runs
overrides:
  nfac-cartpole:  # Cartpole's large values make each fit long: NFAC's cost is here
    agent: {actor_epochs: 300, critic_epochs: 300, fitted_iterations: 5}
