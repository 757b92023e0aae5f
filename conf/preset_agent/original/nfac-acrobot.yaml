# NFAC on Acrobot as the original code ran it: the NFAC switches, plus per-world values.
defaults:
  - original/nfac@_here_
  - _self_
decision_each: 20  # not published; the original's configs use 2-35 (docs/fidelity.md)
gamma: 0.9  # per decision: the original's NFAC Acrobot config
lecun: true  # measured: 8 of 8 runs at the goal within 60 episodes, against 3 of 8 without
