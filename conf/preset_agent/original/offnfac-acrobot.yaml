# Off-policy NFAC on Acrobot with the original code's NFAC switches and per-world values
# (preset_agent/original/nfac-acrobot.yaml); its own settings keep their defaults.
defaults:
  - original/nfac-acrobot@_here_
  - _self_
