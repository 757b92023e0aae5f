# Figure 2 of Zimmer et al. (2016): NFAC, CACLA and random, 150 runs each, on both worlds.
# Meta-parameters: the defaults; a tuned file is used only if named (overrides.<run>.tuned).
name: figure2
preset: original  # the authors' code as it ran (docs/fidelity.md); default: this platform's
seed: 0  # runs use seeds seed .. seed + seeds - 1, the same for every agent and world
seeds: 150
agents: [nfac, cacla, random]
worlds: [acrobot, cartpole]
episodes:  # learning episodes per run, per world (the paper's figure axes)
  acrobot: 1000
  cartpole: 3000
chunk_size: 25  # seeds per population chunk (one worker job); fixed once a campaign starts
overrides: {}  # agent or <agent>-<world>: settings merged over the composed config
