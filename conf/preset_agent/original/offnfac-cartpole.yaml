# Off-policy NFAC on Cartpole with the original code's NFAC switches and per-world values: the lines of
# preset_agent/original/nfac-cartpole.yaml (tests/test_nfac_family.py checks that the two agree).
defaults:
  - original/nfac@_here_
  - _self_
decision_each: 2
gamma: 0.95  # per decision
sigma: 0.4  # the config's noise: Gaussian exploration
critic_hidden: 20
lecun: true
