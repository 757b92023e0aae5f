# Off-policy NFAC on Acrobot with the original code's NFAC switches and per-world values: the lines of
# preset_agent/original/nfac-acrobot.yaml (tests/test_nfac_family.py checks that the two agree).
defaults:
  - original/nfac@_here_
  - _self_
decision_each: 14  # measured: the paper's random curve (median below 500 at ~660) needs 12-15 here;
# at 14 ours drops below 500 at 590 (1.4e-3 goals/episode), and NFAC reached the goal in 7 of 8
# runs within 150 episodes (benchmarks/RESULTS.md)
gamma: 0.9  # per decision: the original's NFAC Acrobot config
lecun: true  # measured at a period of 20: 8 of 8 runs at the goal in 60 episodes, 3 of 8 without
