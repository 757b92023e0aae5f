# The NFAC family side by side (docs/nfac-family/): NFAC, PeNFAC and CACLA here; off-policy NFAC's
# fifteen variants (buffer_episodes 1, 5, 20 x each trace coefficient) are this definition with
# campaign.agents=[offnfac] and its two overrides, one campaign directory each
# (benchmarks/family.py runs them all into benchmarks/results/family/<world>/<variant>/).
# Same seeds and budgets for every agent: the quick campaign's episodes and its caps on NFAC's
# Cartpole fits (sweeps/campaign/quick.yaml says why), which off-policy NFAC shares.
name: family
preset: original
seed: 0
seeds: 8
agents: [nfac, penfac, cacla]
worlds: [acrobot, cartpole]
episodes:
  acrobot: 300
  cartpole: 500
chunk_size: 4  # two chunks per run: both cores work on it
overrides:
  offnfac: {agent: {buffer_episodes: 5, trace: retrace}}
  nfac-cartpole:
    agent: {actor_epochs: 300, critic_epochs: 300, fitted_iterations: 5}
  offnfac-cartpole:
    agent: {actor_epochs: 300, critic_epochs: 300, fitted_iterations: 5}
