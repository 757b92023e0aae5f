# A quick look at Figure 2: NFAC, CACLA and random on both worlds, run as the original code ran
# them (preset=original, docs/fidelity.md), with 8 runs each instead of 150 and 200 Acrobot and
# 300 Cartpole episodes instead of 1000 and 3000. One deviation from the preset, for cost: NFAC's
# Cartpole fits are capped (the original: 5000 actor and 10000 critic epochs, 31 fitted
# iterations, which measured over 2 CPU-s per agent-episode here). It shows the early part of
# the curves; its numbers are not the paper's. Tuned configs are used where they exist; the
# overrides below win over them.
name: quick
preset: original
seed: 0
seeds: 8
agents: [nfac, cacla, random]
worlds: [acrobot, cartpole]
episodes:
  acrobot: 200
  cartpole: 300
chunk_size: 4  # two chunks per (agent, world): both cores work on NFAC's runs
overrides:
  nfac-cartpole:  # Cartpole's large values make each fit long: NFAC's cost is here
    agent: {actor_epochs: 300, critic_epochs: 300, fitted_iterations: 5}
