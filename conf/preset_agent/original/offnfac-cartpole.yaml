# Off-policy NFAC on Cartpole with the original code's NFAC switches and per-world values
# (preset_agent/original/nfac-cartpole.yaml); its own settings keep their defaults.
defaults:
  - original/nfac-cartpole@_here_
  - _self_
