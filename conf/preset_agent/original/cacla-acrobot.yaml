# CACLA on Acrobot as the original code ran it: the CACLA switches, plus the values of the
# original's CACLA Acrobot config (base-cacla-on.ini), except the control period, which every
# agent of a world shares (NFAC's; the config's 1 is the old 100 Hz default).
defaults:
  - original/cacla@_here_
  - _self_
decision_each: 14  # measured: the paper's random curve (median below 500 at ~660) needs 12-15 here;
# at 14 ours drops below 500 at 590 (1.4e-3 goals/episode), and NFAC reached the goal in 7 of 8
# runs within 150 episodes (benchmarks/RESULTS.md)
gamma: 0.99  # per decision
alpha_actor: 0.05  # divided by the number of weights (alpha_per_connection)
alpha_critic: 0.05
critic_hidden: 20
standard_score: true
time_input: true
lecun: true  # measured at a period of 20: 5 of 8 runs at the goal in 100 episodes, 0 of 8 without
