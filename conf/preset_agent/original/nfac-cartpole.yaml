# NFAC on Cartpole as the original code ran it: the NFAC switches, plus the values of the
# original's NFAC Cartpole config (cp-cacla-off.ini).
defaults:
  - original/nfac@_here_
  - _self_
decision_each: 2
gamma: 0.95  # per decision
sigma: 0.4  # the config's noise: Gaussian exploration
critic_hidden: 20
lecun: true
